"""What the worker computes for the page: diagnostics, the automaton view, Phi, fmt, exports.

Each job takes the page's JSON payload (the spec text, and the task file's text when a task
is open) and returns plain JSON.  The exports call the functions the CLI calls, with the
CLI's defaults, so a download is byte-identical to ``sadsl compile``, ``sadsl viz`` and
``sadsl export``.  Training lives in :mod:`sadsl.serve.training`.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import SadslError
from .codes import problem
from .inputs import build_task, dicts, has_task, parse_spec, spec_diagnostics

if TYPE_CHECKING:
    from ..compile import CompiledSpec
    from ..ir import Spec
    from ..rl.tasks import Task

__all__ = ["JOBS"]

JSON = dict[str, Any]
Job = Callable[[JSON, Callable[[JSON], None]], JSON]
EXPORTS = {"json": ".json", "dot": ".dot", "svg": ".svg", "hoa": ".hoa"}
_TABLE_ROWS = 400


def check(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """Every diagnostic of the spec and (once the spec passes) of the task file."""
    spec, diags = spec_diagnostics(payload)
    out: JSON = {"ok": spec is not None, "diagnostics": dicts(diags), "task_diagnostics": []}
    if spec is not None and has_task(payload):
        try:
            task = build_task(payload, spec)
            out["task_diagnostics"] = dicts(task.warnings)
        except SadslError as exc:
            out["task_diagnostics"] = dicts(exc.diagnostics)
            out["ok"] = False
    return out


def _compiled(payload: JSON, spec: Spec) -> tuple[CompiledSpec, Task | None]:
    from ..compile import compile_spec

    if has_task(payload):
        task = build_task(payload, spec)
        return task.compiled, task
    return compile_spec(spec), None


def view(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """The automaton as ``sadsl viz --annotate eta,phi_sym`` draws it (SVG), its locations
    with eta, and for a task p* and the training choices."""
    from ..render import draw

    spec = parse_spec(payload)
    compiled, task = _compiled(payload, spec)
    with tempfile.TemporaryDirectory(prefix="sadsl-serve-") as tmp:
        path = draw(compiled, Path(tmp) / "automaton.svg", annotate=("eta", "phi_sym"))
        svg = path.read_text(encoding="utf-8")
    out: JSON = {
        "ok": True,
        "svg": svg,
        "locations": list(compiled.locations),
        "eta": [float(e) for e in compiled.eta],
        "accepting": compiled.locations[compiled.accepting],
        "task": None,
    }
    if task is not None:
        out["task"] = _task_info(task)
    return out


def _task_info(task: Task) -> JSON:
    import time

    from ..rl.methods import method_names
    from ..rl.product import build_product
    from ..rl.solving import solve

    t0 = time.perf_counter()
    solution = solve(task)
    return {
        "name": task.name,
        "p_star": solution.p_star,
        "horizon": task.horizon,
        "product_states": build_product(task).n_states,
        "solve_ms": round((time.perf_counter() - t0) * 1000, 1),
        "configurations": [c.name for c in task.configurations],
        "episodes": task.train.episodes,
        "methods": list(method_names()),
    }


def phi(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """Phi(s, q) of one location: a grid over two int variables (the task's walls and
    start marked), or a table of valuations."""
    from .heat import potential_view

    spec = parse_spec(payload)
    compiled, task = _compiled(payload, spec)
    name = payload["location"]
    if name not in compiled.locations:
        raise SadslError([problem("P002", f"the spec has no location {name!r}")])
    return {"ok": True, **potential_view(compiled, task, name, _TABLE_ROWS)}


def fmt(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """The canonical form of the spec text (``sadsl fmt``), comments kept."""
    from ..syntax import format_source

    return {"ok": True, "text": format_source(payload["spec"], payload["spec_name"])}


def export(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """One download, made by the CLI's own calls with its defaults: ``sadsl compile -o
    F.json``, ``sadsl viz -o F.dot`` / ``F.svg``, ``sadsl export -o F.hoa``."""
    from ..compile import compile_spec
    from ..interop import to_hoa
    from ..render import draw

    fmt_ = payload["format"]
    if fmt_ not in EXPORTS:
        raise SadslError([problem("P002", f"unknown export format {fmt_!r}")])
    spec = parse_spec(payload)
    stem = Path(payload["spec_name"]).stem or "spec"
    with tempfile.TemporaryDirectory(prefix="sadsl-serve-") as tmp:
        target = Path(tmp) / f"{stem}{EXPORTS[fmt_]}"
        if fmt_ == "json":
            compile_spec(spec).save(target)
        elif fmt_ == "hoa":
            target.write_text(to_hoa(compile_spec(spec, dense=False)), encoding="utf-8")
        else:
            draw(compile_spec(spec), target)
        data = target.read_bytes()
    return {"ok": True, "filename": target.name, "data": data}


def _train(payload: JSON, emit: Callable[[JSON], None]) -> JSON:
    from .training import train_job

    return train_job(payload, emit)


def _sleep(payload: JSON, _emit: Callable[[JSON], None]) -> JSON:
    """Tests only: a job that takes ``seconds`` (the time limit), or allocates ``bytes``
    (the memory limit)."""
    import time

    if payload.get("bytes"):
        _ = bytearray(int(payload["bytes"]))
    time.sleep(float(payload.get("seconds", 0)))
    return {"ok": True}


JOBS: dict[str, Job] = {
    "check": check,
    "view": view,
    "phi": phi,
    "fmt": fmt,
    "export": export,
    "train": _train,
    "sleep": _sleep,
}
