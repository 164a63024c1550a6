"""The tau-MDP against the task's window length (issue 14): the paper says that
"increasing the task horizon" makes the tau-MDP perform poorly.  On the recurrence task
``G[0,10] (F[0,k] A & F[0,k] B)`` for k = 1..5 (the paper's task is k = 5; k = 0 asks
to be in A and B at once, and ``sadsl check`` rejects it: E403), print per k:
tau = k + 1, the (history, t) states the tau-MDP learns on, the distinct histories, p*,
and the final exact acceptance of the tau-MDP and of the symbolic method (mean and range
over the task's first 5 seeds, the task's budget).

Run: python benchmarks/tau_windows.py [--ks 1,2,3,4,5] [--jobs N] [--episodes N]
"""

from __future__ import annotations

import dataclasses
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import sadsl
from sadsl import load_task
from sadsl.experiments.run import train
from sadsl.rl import Task, build_product, solve_product
from sadsl.rl.learners.taumdp import TauLearner

SPEC = """spec recurrence_k{k}
var x : int [0, 3]
var y : int [0, 3]
region A = x == 2 & y == 2
region B = x == 1 & y == 3
formula G[0,10] (F[0,{k}] A & F[0,{k}] B)
"""


def window_task(k: int) -> Task:
    """The bundled recurrence task with ``F[0,k]`` windows (same grid, horizon, protocol)."""
    task = load_task("recurrence")
    spec = sadsl.parse(SPEC.format(k=k), f"recurrence_k{k}.sa")
    return dataclasses.replace(task, name=f"recurrence_k{k}", spec=spec)


def run_one(args: tuple[int, str, int, int | None]) -> tuple[int, str, int, float]:
    k, method, seed, episodes = args
    r = train(window_task(k), method, seed, episodes=episodes)
    return k, method, seed, r.final_exact


def sizes(k: int) -> tuple[int, int, int, float]:
    task = window_task(k)
    product = build_product(task)
    learner = TauLearner(task, product, task.train, 1)
    hist = learner.histories
    states = sum(len(h) for h in hist) if hist is not None else -1
    distinct = len(np.unique(np.concatenate(hist))) if hist is not None else -1
    return learner.mdp.tau, states, distinct, solve_product(product).p_star


def main() -> None:
    argv = sys.argv[1:]

    def option(name: str, default: str | None) -> str | None:
        if name in argv:
            i = argv.index(name)
            value = argv[i + 1]
            del argv[i : i + 2]
            return value
        return default

    ks = [int(x) for x in (option("--ks", "1,2,3,4,5") or "").split(",")]
    jobs = int(option("--jobs", "2") or 2)
    budget = option("--episodes", None)
    episodes = int(budget) if budget is not None else None
    seeds = load_task("recurrence").train.seeds[:5]  # the first 5
    work = [(k, m, s, episodes) for k in ks for m in ("taumdp", "symbolic") for s in seeds]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(run_one, work))
    finals: dict[tuple[int, str], list[float]] = {}
    for k, method, _seed, final in results:
        finals.setdefault((k, method), []).append(final)

    def shown(values: list[float]) -> str:
        return f"{statistics.fmean(values):.3f} ({min(values):.3f}-{max(values):.3f})"

    print("| k | tau | (history, t) states | distinct histories | p* | tau-MDP final exact "
          "| symbolic final exact |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for k in ks:
        tau, states, distinct, p_star = sizes(k)
        print(
            f"| {k} | {tau} | {states:,} | {distinct:,} | {p_star:.6f} | "
            f"{shown(finals[(k, 'taumdp')])} | {shown(finals[(k, 'symbolic')])} |"
        )


if __name__ == "__main__":
    main()
