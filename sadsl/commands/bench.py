"""``sadsl bench``: training steps/s per engine, table-build and value-iteration times."""

from __future__ import annotations

import argparse
import json

from .common import EXIT_OK

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("bench", help="benchmark the RL backend (steps/s, table and VI times)")
    p.add_argument(
        "--task",
        default="sequential",
        metavar="TASK",
        help="a task file or a bundled task's name (default: sequential)",
    )
    p.add_argument("--repeat", type=int, default=3, help="best of N for numba (default 3)")
    p.add_argument("--episodes", type=int, help="training episodes per measurement")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..experiments.bench import bench, format_bench

    result = bench(args.task, episodes=args.episodes, repeat=max(args.repeat, 1))
    print(json.dumps(result, indent=2) if args.json else format_bench(result))
    return EXIT_OK
