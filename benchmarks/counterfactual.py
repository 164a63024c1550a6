"""Counterfactual updates (CRM, Toro Icarte et al. 2022) against plain Q-learning, per task.

For each bundled paper task and method, in the task's ``[train]`` configuration (exact:
(t, s, q), gamma = 1): the median over seeds of the episodes to 0.9 p* and 0.99 p* (the
first checkpoint whose exact acceptance gets there; "never" counts as infinitely many), the
median final exact acceptance, and the training speed (real steps per second of the
training kernel, numba engine, evaluation excluded), with and without counterfactuals::

    python benchmarks/counterfactual.py                 # 5 seeds, the tasks' budgets
    python benchmarks/counterfactual.py --seeds 3 --tasks sequential branching
    python benchmarks/counterfactual.py --configuration paper --methods sparse

Prints a Markdown table (docs/counterfactual.md).
"""

from __future__ import annotations

import argparse
import math
import statistics

import sadsl
from sadsl.experiments.run import train

TASKS = ("reach", "recurrence", "sequential", "branching")


def first_reach(curve: dict[str, list[float]], level: float) -> float:
    for e, v in zip(curve["episode"], curve["exact_acceptance"], strict=True):
        if not math.isnan(v) and v >= level - 1e-12:
            return float(e)
    return math.inf


def shown(x: float) -> str:
    return "never" if math.isinf(x) else f"{x:,.0f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--tasks", nargs="*", default=list(TASKS))
    ap.add_argument("--methods", nargs="*", default=["symbolic", "sparse", "lavaei"])
    ap.add_argument("--episodes", type=int, default=None)
    ap.add_argument("--configuration", default=None, help="a configuration of the tasks")
    args = ap.parse_args()
    print(
        "| task | method | CF | to 0.9 p* | to 0.99 p* | seeds at 0.99 p* | final | "
        "steps/s (train) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in args.tasks:
        for method in args.methods:
            for cf in (False, True):
                task = sadsl.load_task(name, {"train.counterfactual": cf})
                if args.configuration:
                    task = task.configured(args.configuration)
                seeds = task.train.seeds[: args.seeds]
                train(task, method, 0, episodes=2, keep_q=False)  # compile outside the timing
                r90, r99, final, steps, secs = [], [], [], 0, 0.0
                for seed in seeds:
                    r = train(task, method, seed, episodes=args.episodes, keep_q=False)
                    p = r.p_star
                    r90.append(first_reach(r.curve, 0.9 * p))
                    r99.append(first_reach(r.curve, 0.99 * p))
                    final.append(r.curve["exact_acceptance"][-1] / p if p else math.nan)
                    steps += r.steps
                    secs += r.train_seconds
                print(
                    f"| {name} | {method} | {'yes' if cf else 'no'} | "
                    f"{shown(statistics.median(r90))} | {shown(statistics.median(r99))} | "
                    f"{sum(not math.isinf(x) for x in r99)}/{len(seeds)} | "
                    f"{statistics.median(final):.3f} p* | {steps / secs / 1e6:.2f}M |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
