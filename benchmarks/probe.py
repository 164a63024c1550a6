"""One measurement of a sadsl checkout, printed as JSON: run by ``bench_vs.py`` in two
checkouts in turn (``PYTHONPATH=CHECKOUT python benchmarks/probe.py WHAT``).

It uses only what every version since the first has: ``sadsl.load_task``, ``train`` and
the run record's ``steps``, ``train_seconds``, ``eval_seconds`` and ``curve``.

    python benchmarks/probe.py train ENGINE LAYOUT EPISODES   # steps/s of one long block
    python benchmarks/probe.py run TASK METHOD                # one default run: its split
"""

from __future__ import annotations

import dataclasses
import json
import sys
from typing import Any

import sadsl

try:  # the layout since the RL backend's rewrite, then the first version's
    from sadsl.experiments.run import train
except ImportError:  # pragma: no cover - older checkouts
    from sadsl.rl.train import train  # type: ignore[no-redef]


def _peak_mb() -> float:
    with open("/proc/self/status") as fh:
        status = fh.read()
    for line in status.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def train_speed(engine: str, layout: str, episodes: int) -> dict[str, Any]:
    """Training steps/s on the sequential task, symbolic reward, one checkpoint at the
    end (so nearly all the time is training), best of three for numba."""
    task = sadsl.load_task("specs/sequential.toml")  # run from the checkout's root
    cfg = dataclasses.replace(task.train, time_in_state=layout == "tsq", eval_every=episodes)
    task = dataclasses.replace(task, train=cfg)
    train(task, "symbolic", 0, episodes=2, engine=engine)  # numba loads its cache here
    best = 0.0
    for _ in range(3 if engine == "numba" else 1):
        r = train(task, "symbolic", 0, episodes=episodes, engine=engine)
        best = max(best, r.steps / r.train_seconds)
    return {"steps_per_second": best}


def one_run(task_name: str, method: str) -> dict[str, Any]:
    """One run with the task's own configuration: training and evaluation seconds."""
    task = sadsl.load_task(f"specs/{task_name}.toml")
    train(task, method, 0, episodes=2)  # warm-up
    r = train(task, method, 0)
    checkpoints = len(r.curve["episode"])
    return {
        "train_seconds": r.train_seconds,
        "eval_seconds": r.eval_seconds,
        "eval_ms_per_checkpoint": 1e3 * r.eval_seconds / checkpoints,
        "steps": r.steps,
        "final_exact": float(r.curve["exact_acceptance"][-1]),
        "peak_mb": _peak_mb(),
    }


def main(argv: list[str]) -> None:
    what = argv[0]
    if what == "train":
        out = train_speed(argv[1], argv[2], int(argv[3]))
    elif what == "run":
        out = one_run(argv[1], argv[2])
    else:
        raise SystemExit(f"unknown probe {what!r}")
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
