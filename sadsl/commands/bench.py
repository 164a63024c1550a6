"""``sadsl bench``: benchmark the RL backend (steps/s, evaluation, runs, the sweep)

Measure the RL backend on a task: training steps per second of both engines, the cost of
exact and sampled evaluation, and optionally a whole run or the default sweep.
"""

from __future__ import annotations

import argparse
import json

from .common import EXIT_OK, add_option

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    task = "a task file or a bundled task's name (default: sequential)"
    add_option(p, "task", "--task", default="sequential", help=task)
    p.add_argument("--repeat", type=int, default=3, help="best of N for numba (default 3)")
    p.add_argument("--episodes", type=int, help="training episodes per measurement")
    p.add_argument(
        "--run", action="store_true", help="also time one whole symbolic run of the task"
    )
    p.add_argument(
        "--sweep",
        choices=("quick", "full"),
        help="also time the default 'sadsl experiment' (full: about a minute or two)",
    )
    add_option(p, "json")


def run(args: argparse.Namespace) -> int:
    from ..experiments.bench.suite import bench, format_bench

    result = bench(
        args.task,
        episodes=args.episodes,
        repeat=max(args.repeat, 1),
        run=args.run,
        sweep=args.sweep,
    )
    print(json.dumps(result, indent=2) if args.json else format_bench(result))
    return EXIT_OK
