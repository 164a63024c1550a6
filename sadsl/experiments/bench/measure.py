"""Whole runs measured from outside: one training run and the whole default sweep, each in
a fresh process, with their time split (from the run records) and peak memory (the
operating system's accounting of the finished process and of what it waited for)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["one_run", "whole_sweep"]


def _run(args: list[str]) -> tuple[float, float, float]:
    """Run ``sadsl ARGS`` in a fresh Python: (wall seconds, cpu seconds, peak RSS in MB of
    the largest process among it and the processes it waited for).

    The peak is read inside the child (``VmHWM``, and ``ru_maxrss`` of its children),
    because the kernel's ``ru_maxrss`` of a child counts the parent's memory at the fork.
    """
    with tempfile.NamedTemporaryFile(prefix="sadsl-peak-", suffix=".json") as peak_file:
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "sadsl.experiments.bench.measure", peak_file.name, *args],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        assert proc.stderr is not None
        err = proc.stderr.read()
        _pid, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"sadsl {' '.join(args)} failed:\n{err.decode(errors='replace')}")
        peak = json.loads(Path(peak_file.name).read_text())
    return wall, usage.ru_utime + usage.ru_stime, max(peak["self_kb"], peak["children_kb"]) / 1024


def _high_water_kb() -> int:
    """This process's peak resident memory (``VmHWM``), in kB; 0 where /proc has none."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def _measured_main(argv: list[str]) -> int:
    """``python -m sadsl.experiments.bench.measure PEAK_FILE ARGS...``: run ``sadsl ARGS`` here,
    then write this process's and its children's peak memory to PEAK_FILE."""
    import resource
    import runpy

    out, args = argv[0], argv[1:]
    sys.argv = ["sadsl", *args]
    code = 0
    try:  # exactly what ``python -m sadsl ARGS`` runs
        runpy.run_module("sadsl", run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    Path(out).write_text(json.dumps({"self_kb": _high_water_kb(), "children_kb": children}))
    return code


def _split(runs: list[dict[str, Any]]) -> dict[str, float]:
    keys = ("train_seconds", "sampled_seconds", "exact_seconds")
    return {k: round(sum(float(r.get(k, 0.0)) for r in runs), 3) for k in keys}


def one_run(task: str | Path = "sequential", method: str = "symbolic") -> dict[str, Any]:
    """One default run of ``task`` (``sadsl train``), and then a 1-episode reach run for the
    memory every run pays before its own tables (Python, numpy, numba and its kernels).

    The floor is measured second, so that both runs find numba's kernels compiled on disk
    where the first one had to compile them (compiling takes more memory than running)."""
    with tempfile.TemporaryDirectory(prefix="sadsl-bench-") as tmp:
        wall, cpu, peak = _run(["train", str(task), "--method", method, "--quiet", "--out", tmp])
        record = json.loads(next(Path(tmp).glob(f"*__{method}__0/run.json")).read_text())
        floor = _run(["train", "reach", "--episodes", "1", "--quiet", "--out", f"{tmp}/floor"])[2]
    return {
        "task": record["task"],
        "method": method,
        "wall_seconds": round(wall, 3),
        "cpu_seconds": round(cpu, 3),
        "peak_mb": round(peak, 1),
        "runtime_mb": round(floor, 1),
        "steps": record["steps"],
        "checkpoints": record["checkpoints"],
        "exact_reused": record.get("exact_reused", 0),
        **_split([record]),
    }


def whole_sweep(*, quick: bool = False, jobs: int | None = None) -> dict[str, Any]:
    """The default ``sadsl experiment`` (``--quick``: a tenth of the episodes), without
    plots: wall time, CPU time, the split summed over the runs, and peak memory."""
    with tempfile.TemporaryDirectory(prefix="sadsl-bench-") as tmp:
        args = ["experiment", "--out", tmp, "--no-plots"]
        args += ["--quick"] if quick else []
        args += ["--jobs", str(jobs)] if jobs else []
        wall, cpu, peak = _run(args)
        runs = [json.loads(p.read_text()) for p in Path(tmp).glob("runs/*/run.json")]
    return {
        "quick": quick,
        "runs": len(runs),
        "wall_seconds": round(wall, 3),
        "cpu_seconds": round(cpu, 3),
        "peak_mb": round(peak, 1),
        **_split(runs),
    }


if __name__ == "__main__":  # pragma: no cover - run by _run in a child process
    sys.exit(_measured_main(sys.argv[1:]))
