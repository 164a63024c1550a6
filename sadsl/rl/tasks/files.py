"""Task files (TOML): a spec, an environment and a protocol, validated with positions.

Every problem is reported with the file, the line of the offending key and a hint, as a
:class:`~sadsl.errors.TaskError`; nothing is half-loaded.  The spec file is read by a
``load_spec`` function the caller passes (the public :func:`sadsl.load_task` passes
:func:`sadsl.load`), so this layer never parses spec text itself.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ...errors import Diagnostic, InputError, SadslError, Span, TaskError
from ...ir import Spec
from ...support.inputs import read_input
from ...support.tomls import loads as toml_loads
from ...support.values import HORIZON, collect
from ..envs import env_types
from ..envs.mdp import FiniteMDP
from .config import Methods
from .configurations import load_configurations
from .located import Errors, Located, Override, SectionProblems
from .task import Task, label_problems, start_problems
from .train_table import load_train, train_keys

__all__ = ["Override", "SpecLoader", "parse_task", "read_task"]

SpecLoader = Callable[[Path], Spec]
_TASK_KEYS = frozenset({"name", "spec", "metric", "region_distance"})
_ENV_COMMON = frozenset({"type", "horizon"})


def _schema(methods: Methods) -> dict[str, frozenset[str]]:
    env_keys = frozenset().union(*(t.keys for t in env_types().values())) | _ENV_COMMON
    return {
        "task": _TASK_KEYS,
        "env": env_keys,
        "train": train_keys(methods),
        "configurations": frozenset(),  # tables of [train] keys: load_configurations
    }


def read_task(
    path: str | Path,
    load_spec: SpecLoader,
    overrides: tuple[Override, ...] = (),
    *,
    methods: Methods,
) -> Task:
    """Load and validate a task file (with ``overrides`` of its keys applied); raises
    :class:`TaskError` listing every problem."""
    p = Path(path)
    try:
        data = read_input(p)
    except InputError:
        raise
    except OSError as exc:
        raise TaskError.single(
            "T001", f"cannot read task file {path}: {exc.strerror or exc}"
        ) from None
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark is allowed, as in .sa files
    except UnicodeDecodeError:
        raise TaskError.single("T001", f"task file {path} is not UTF-8 text") from None
    return parse_task(
        text, str(path), base=p.parent, load_spec=load_spec, methods=methods, overrides=overrides
    )


def parse_task(
    text: str,
    filename: str = "<task>",
    *,
    base: Path | None = None,
    load_spec: SpecLoader,
    methods: Methods,
    overrides: tuple[Override, ...] = (),
) -> Task:
    """Validate task TOML text; the spec path is relative to ``base``.  ``overrides``
    replace keys of the file before validation (and are validated the same way).
    ``methods`` are the methods the task may run, with their constants (the registry,
    :func:`sadsl.rl.methods.methods`)."""
    where = Located(filename, text)
    errs = Errors(where, overrides)
    data = _toml(text, where)
    for o in overrides:
        section = data.setdefault(o.section, {})
        if isinstance(section, dict):
            section[o.key] = o.value
    set_here = {(o.section, o.key) for o in overrides}
    if ("train", "episodes") in set_here and ("train", "method_episodes") not in set_here:
        train_section = data.get("train")
        if isinstance(train_section, dict):  # a new budget is every method's budget
            train_section.pop("method_episodes", None)
    schema = _schema(methods)
    _unknown_keys(data, schema, errs)
    task_t, env_t, train_t = (_table(data, k) for k in ("task", "env", "train"))
    name = task_t.get("name", Path(filename).stem)
    if (
        not isinstance(name, str)
        or not re.fullmatch(r"[A-Za-z0-9_.-]{1,100}", name)
        or name in (".", "..")
    ):
        shown = (
            repr(name)
            if len(repr(name)) <= 60
            else f"{repr(name)[:40]}... ({len(name)} characters)"
        )
        errs.add(
            "T004",
            "task",
            "name",
            f"must be a name of at most 100 letters, digits, '_', '.', '-', got {shown}",
            "the name becomes part of file names under runs/",
        )
        name = Path(filename).stem
    metric = _choice(task_t, "metric", ("l1", "linf"), errs)
    distance = _choice(task_t, "region_distance", ("set", "hausdorff"), errs)
    spec, spec_path = _load_spec(task_t, base, errs, load_spec)
    mdp = _load_env(env_t, errs)
    horizon = _horizon(env_t, errs)
    train = load_train(train_t, errs, methods)
    forced = {o.key: o.value for o in overrides if o.section == "train"}
    variants, refused = load_configurations(
        data.get("configurations"), train_t, train, errs, methods, forced
    )
    task = None
    if spec is not None and mdp is not None and horizon is not None and not errs.diags:
        start_key = next((k for k in ("start", "map", "id") if k in env_t), "type")
        for code, message, hint in start_problems(mdp):
            errs.warn(code, "env", start_key, message, hint)
        task = Task(
            str(name),
            spec,
            mdp,
            horizon,
            train,
            metric,  # type: ignore[arg-type]
            distance,
            Path(filename) if filename != "<task>" else None,
            spec_path,
            dict(env_t),
            overrides,
            variants,
            warnings=tuple(errs.warnings),
            refused=refused,
        )
        try:
            problems = label_problems(task.compiled, mdp)
        except SadslError as exc:  # e.g. E601: Hausdorff on real variables
            for d in exc.diagnostics:
                errs.add(d.code, "task", "region_distance", d.message, d.hint)
            problems = []
        env_key = next((k for k in ("size", "map", "id") if k in env_t), "type")
        for code, message, hint in problems:
            section, key = ("task", "spec") if code == "T008" else ("env", env_key)
            errs.add(code, section, key, message, hint)
    if errs.diags:
        raise TaskError(
            sorted(errs.diags, key=lambda d: (d.span.line, d.span.column) if d.span else (0, 0))
        )
    assert task is not None
    return task


def _toml(text: str, where: Located) -> dict[str, Any]:
    try:
        return toml_loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+), column (\d+)", str(exc))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (1, 1)
        raise TaskError(
            [
                Diagnostic(
                    "error",
                    "T001",
                    f"invalid TOML: {str(exc).split(' (at')[0]}",
                    Span(line, col, line, col + 1, where.source),
                    "see https://toml.io",
                )
            ]
        ) from None


def _unknown_keys(
    data: Mapping[str, Any], schema: Mapping[str, frozenset[str]], errs: Errors
) -> None:
    for section, body in data.items():
        if section not in schema:
            sections = "sections are [task], [env], [train], [configurations.NAME]"
            _unknown(errs, section, None, list(schema), "[{}]", sections)
            continue
        if not isinstance(body, dict):
            errs.add("T004", section, None, "must be a table")
            continue
        if section == "configurations":
            continue  # each [configurations.NAME] is checked as [train] is
        known = schema[section]
        if section == "env" and isinstance(body.get("type", "gridworld"), str):
            kind = env_types().get(body.get("type", "gridworld"))
            known = (kind.keys | _ENV_COMMON) if kind is not None else known
        for key in body:
            if key not in known:
                listed = "known keys: " + ", ".join(sorted(known))
                _unknown(errs, section, key, sorted(known), "'{}'", listed)


def _unknown(
    errs: Errors, section: str, key: str | None, known: list[str], form: str, listed: str
) -> None:
    """T002 for an unknown section (``key`` None) or key, with the closest known name."""
    close = difflib.get_close_matches(section if key is None else key, known, n=1)
    hint = f"did you mean {form.format(close[0])}?" if close else listed
    errs.add("T002", section, key, "unknown section" if key is None else "unknown key", hint)


def _table(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key, {})
    return value if isinstance(value, dict) else {}


def _choice(table: Mapping[str, Any], key: str, allowed: tuple[str, ...], errs: Errors) -> str:
    value = table.get(key, allowed[0])
    if value not in allowed:
        shown = " or ".join(f'"{a}"' for a in allowed)
        errs.add("T005", "task", key, f"must be {shown}, got {value!r}")
        return allowed[0]
    return str(value)


def _load_env(env_t: Mapping[str, Any], errs: Errors) -> FiniteMDP | None:
    kind = env_t.get("type", "gridworld")
    types = env_types()
    if kind not in types:
        close = difflib.get_close_matches(str(kind), list(types), n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        errs.add(
            "T013",
            "env",
            "type",
            f"unknown environment type {kind!r}",
            hint + "the types are " + ", ".join(f"'{t}'" for t in types),
        )
        return None
    return types[kind].read(env_t, SectionProblems(errs, "env"))


def _horizon(env_t: Mapping[str, Any], errs: Errors) -> int | None:
    horizon = env_t.get("horizon")
    if horizon is None:
        errs.add("T003", "env", None, "missing key 'horizon'", "horizon = N (actions per episode)")
        return None
    checked: int | None = collect(SectionProblems(errs, "env"), "horizon", horizon, HORIZON)
    return checked


def _load_spec(
    task_t: Mapping[str, Any], base: Path | None, errs: Errors, load_spec: SpecLoader
) -> tuple[Spec | None, Path | None]:
    ref = task_t.get("spec")
    if ref is None:
        errs.add(
            "T003",
            "task",
            None,
            "missing key 'spec'",
            'add spec = "NAME.sa" (relative to this file)',
        )
        return None, None
    if not isinstance(ref, str):
        errs.add("T004", "task", "spec", "must be a string (a path to a .sa file)")
        return None, None
    path = (base or Path(".")) / ref
    problem = _not_a_spec_file(path)
    if problem is not None:
        errs.add("T006", "task", "spec", problem, "the path is relative to the task file")
        return None, None
    try:
        return load_spec(path), path
    except SadslError as exc:
        errs.add(
            "T007",
            "task",
            "spec",
            f"the spec {path} has errors:\n" + str(exc),
            f"run 'sadsl check {path}'",
        )
    except OSError as exc:
        errs.add("T006", "task", "spec", f"cannot read the spec {path}: {exc.strerror or exc}")
    return None, None


def _not_a_spec_file(path: Path) -> str | None:
    """Why ``path`` cannot be a spec file, without reading anything that is not one."""
    if not path.exists():
        return f"spec file {path} does not exist"
    if path.is_dir():
        return f"spec {path} is a directory, not a .sa file"
    if not path.is_file():
        return f"spec {path} is not a regular file"
    if path.suffix != ".sa":
        return f"spec {path} is not a .sa file"
    return None
