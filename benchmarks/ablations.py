"""Ablations of the learning setup on the paper's tasks; prints a markdown table.

Configurations (every method, the first 5 seeds, the paper's budgets):

* ``default``:        states (t, s, q), gamma = 1, time-out potential 0 (sadsl's default)
* ``timeless``:       states (s, q), gamma = 1, time-out potential 0 (SEMANTICS.md 5.3)
* ``timeless-disc``:  states (s, q), gamma = 0.99, failure potential Phi_rej
* ``timeless-boot``:  states (s, q), gamma = 1, the time-out bootstrapped (the authors' code)
* ``timeless-reject``: states (s, q), gamma = 1, failure potential Phi_rej
* ``reject``:         the default, with failure potential Phi_rej
* ``hausdorff``:      the default, with the Hausdorff region distance in Phi_sym (symbolic)
* ``double``, ``visits``, ``stable``: the default with Double Q-learning, with
                      alpha = n(x,a)^-0.8 and GLIE epsilon = 1/n(x), with both
* ``optimistic``, ``double-optimistic``: the default with Q0 = c max Phi, and with
                      Double Q-learning too
* ``paper``:          the paper's configuration (SEMANTICS.md 5.3): states (s, q), the
                      time-out a truncation (bootstrapped), gamma = 1, Q0 = 0
* ``paper-optimistic``: ``paper`` with Q0 = c max Phi (``q_init = "optimistic"``)
* ``paper-double``:   ``paper-optimistic`` with Double Q-learning
* ``paper-visits``:   ``paper-optimistic`` with alpha = n(x,a)^-0.8 and GLIE epsilon = 1/n(x)
* ``paper-stable``:   ``paper-optimistic`` with Double Q-learning, visits and GLIE
* ``discounted``:     NOT the paper (an earlier sadsl called it so): ``paper`` with
                      gamma = 0.99 and shaping R + Phi(x) - gamma Phi(x') (SEMANTICS.md 5.3)
* ``discounted-optimistic``, ``discounted-double``, ``discounted-visits``,
  ``discounted-stable``: the ``paper-*`` stabilisers on ``discounted``

Run: python benchmarks/ablations.py [TASK ...] [--jobs N] [--configs a,b] [--methods m,n]
(default: sequential branching; all configurations)
"""

from __future__ import annotations

import dataclasses
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import sadsl
from sadsl import load_task
from sadsl.experiments.run import train
from sadsl.rl import build_product
from sadsl.rl.tasks import EpsilonSchedule, LearningRate, find_task

_PAPER: dict[str, Any] = {"time_in_state": False, "timeout": "bootstrap", "discount": 1.0}
_DISCOUNTED: dict[str, Any] = {**_PAPER, "discount": 0.99}
_VISITS: dict[str, Any] = {
    "learning_rate": LearningRate("visits", 1.0, 0.0, 0.8),
    "epsilon": EpsilonSchedule(1.0, 0.0, 0.0, "glie", 1.0),
}
CONFIGS: dict[str, dict[str, Any]] = {
    "default": {},
    "timeless": {"time_in_state": False},
    "timeless-disc": {"time_in_state": False, "discount": 0.99, "failure_potential": "reject"},
    "timeless-boot": {"time_in_state": False, "timeout": "bootstrap"},
    "timeless-reject": {"time_in_state": False, "failure_potential": "reject"},
    "reject": {"failure_potential": "reject"},
    "hausdorff": {"region_distance": "hausdorff"},
    "double": {"learner": "double"},
    "visits": dict(_VISITS),
    "stable": {"learner": "double", **_VISITS},
    "optimistic": {"q_init": "optimistic"},
    "double-optimistic": {"learner": "double", "q_init": "optimistic"},
    "paper": dict(_PAPER),
    "paper-optimistic": {**_PAPER, "q_init": "optimistic"},
    "paper-double": {**_PAPER, "q_init": "optimistic", "learner": "double"},
    "paper-visits": {**_PAPER, "q_init": "optimistic", **_VISITS},
    "paper-stable": {**_PAPER, "q_init": "optimistic", "learner": "double", **_VISITS},
    "discounted": dict(_DISCOUNTED),
    "discounted-optimistic": {**_DISCOUNTED, "q_init": "optimistic"},
    "discounted-double": {**_DISCOUNTED, "q_init": "optimistic", "learner": "double"},
    "discounted-visits": {**_DISCOUNTED, "q_init": "optimistic", **_VISITS},
    "discounted-stable": {**_DISCOUNTED, "q_init": "optimistic", "learner": "double", **_VISITS},
}


def run_one(args: tuple[str, str, str, int]) -> tuple[str, str, str, int, int | None, float]:
    config, task_name, method, seed = args
    task = load_task(find_task(task_name))
    options = dict(CONFIGS[config])
    distance = options.pop("region_distance", "set")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, **options))
    product = build_product(task, sadsl.compile_spec(task.spec, region_distance=distance))
    r = train(task, method, seed, product=product)
    ex = r.curve["exact_acceptance"]
    first = next(
        (int(e) for e, v in zip(r.curve["episode"], ex, strict=True) if v >= 0.9 * r.p_star), None
    )
    return config, task_name, method, seed, first, ex[-1]


def main() -> None:
    argv = sys.argv[1:]
    jobs = 2
    if "--jobs" in argv:
        i = argv.index("--jobs")
        jobs = int(argv[i + 1])
        del argv[i : i + 2]
    configs = list(CONFIGS)
    if "--configs" in argv:
        i = argv.index("--configs")
        configs = argv[i + 1].split(",")
        del argv[i : i + 2]
    only: list[str] | None = None
    if "--methods" in argv:
        i = argv.index("--methods")
        only = argv[i + 1].split(",")
        del argv[i : i + 2]
    tasks = argv or ["sequential", "branching"]
    work = []
    for config in configs:
        methods = ["symbolic"] if config == "hausdorff" else ["symbolic", "sparse", "lavaei"]
        methods = [m for m in methods if only is None or m in only]
        for task in tasks:
            seeds = load_task(find_task(task)).train.seeds[:5]  # the first 5
            work += [(config, task, m, s) for m in methods for s in seeds]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(run_one, work))
    print(
        "| configuration | task | method | to 0.9 p* (median, min-max) "
        "| final exact (mean, min-max) |"
    )
    print("|---|---|---|---|---|")
    groups: dict[tuple[str, str, str], list[tuple[int | None, float]]] = {}
    for config, task, method, _seed, first, final in results:
        groups.setdefault((config, task, method), []).append((first, final))
    for (config, task, method), rows in groups.items():
        hits = sorted(f for f, _ in rows if f is not None)
        if len(hits) * 2 > len(rows):
            med = statistics.median([f if f is not None else 10**9 for f, _ in rows])
            reach = f"{med:.0f} ({hits[0]}-{hits[-1]})" + (
                f", {len(rows) - len(hits)} never" if len(hits) < len(rows) else ""
            )
        else:
            reach = "never" if not hits else f"never ({len(hits)}/{len(rows)} seeds)"
        finals = [f for _, f in rows]
        print(
            f"| {config} | {task} | {method} | {reach} | "
            f"{statistics.fmean(finals):.3f} ({min(finals):.3f}-{max(finals):.3f}) |"
        )


if __name__ == "__main__":
    main()
