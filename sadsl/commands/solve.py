"""``sadsl solve TASK``: the optimal acceptance probability p* of a task

Solve a task's product MDP exactly (finite-horizon value iteration): the best probability p*
that any policy is accepted within the horizon, and the optimal first actions.
"""

from __future__ import annotations

import argparse
import json

from .common import EXIT_OK, add_option, add_overrides, load_task_args

__all__ = ["add_arguments", "run"]

#: A solve shows its progress (on stderr) once it has run this long: short ones print
#: only their result.
QUIET_SECONDS = 2.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_option(p, "task")
    p.add_argument(
        "--horizon",
        metavar="N",
        help="override the task's horizon (the same as --set env.horizon=N)",
    )
    add_overrides(p)
    add_option(p, "json")
    add_option(p, "quiet", help="no progress display on long solves")


def run(args: argparse.Namespace) -> int:
    import time

    from ..experiments.progress import Progress
    from ..rl import build_product, solve_product

    task = load_task_args(args, {"horizon": ("--horizon", "env.horizon")})
    product = build_product(task)
    t0 = time.perf_counter()
    shown: list[Progress] = []

    def report(done: int, total: int) -> None:
        if not shown and not args.quiet and time.perf_counter() - t0 >= QUIET_SECONDS:
            shown.append(Progress(total, f"{task.name}: value iteration", unit="steps"))
        if shown:
            shown[0].update(done)

    try:
        sol = solve_product(product, progress=report)
    finally:
        if shown:
            shown[0].close()
    seconds = time.perf_counter() - t0
    out = {
        "task": task.name,
        "horizon": task.horizon,
        "p_star": sol.p_star,
        "first_actions": list(sol.first_action_names),
        "product_states": product.n_states,
        "seconds": round(seconds, 6),
    }
    if task.overrides:
        out["overrides"] = {f"{o.section}.{o.key}": o.value for o in task.overrides}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        if not sol.first_actions:
            first = "several start states"
        elif sol.all_actions_tie:
            first = "every first action is optimal"
        else:
            first = "optimal first actions: " + ", ".join(sol.first_action_names)
        print(
            f"{task.name}: p* = {sol.p_star:.6f} within {task.horizon} steps "
            f"({product.n_states} product states, {seconds * 1000:.1f} ms); {first}"
        )
    return EXIT_OK
