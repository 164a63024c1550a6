"""``sadsl train TASK --method M``: train one tabular Q-learner on a task

Train one tabular Q-learner on a task with one reward method and seed, evaluating its greedy
policy exactly at every checkpoint; writes curve.csv, run.json and q.npy under --out.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .common import EXIT_OK, add_option, add_overrides, bounded, load_task_args

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_option(p, "task")
    from ..rl.methods import method_names

    p.add_argument(
        "--method",
        default="symbolic",
        choices=method_names(),
        help="the reward method (default: symbolic)",
    )
    from ..support.values import SEED

    p.add_argument(
        "--seed", type=bounded(SEED), default=0, help="the run's seed (a non-negative integer)"
    )
    p.add_argument(
        "--configuration",
        metavar="NAME",
        help="train under the task's configuration NAME (default: its [train] table)",
    )
    p.add_argument(
        "--episodes",
        metavar="N",
        help="override the task's episode budget (the same as --set train.episodes=N; "
        "with --configuration, the configuration's budget too)",
    )
    p.add_argument(
        "--counterfactual",
        action="store_const",
        const="true",
        help="every automaton location learns from each step (CRM; the same as "
        "--set train.counterfactual=true; docs/counterfactual.md)",
    )
    add_overrides(p)
    add_option(p, "engine")
    p.add_argument(
        "--out",
        default="runs",
        metavar="DIR",
        help="write under DIR/TASK__METHOD__SEED/ (default: runs)",
    )
    add_option(p, "quiet")


def run(args: argparse.Namespace) -> int:

    from ..experiments.progress import Progress
    from ..experiments.run import run_dir_name, train, write_run
    from ..rl.product import build_product

    task = load_task_args(
        args,
        {
            "episodes": ("--episodes", "train.episodes"),
            "counterfactual": ("--counterfactual", "train.counterfactual"),
        },
    )
    base = task.train.name
    if args.configuration is not None:  # overrides (--set, --episodes) apply on top of it
        task = task.configured(args.configuration)
    episodes = task.train.episodes_of(args.method)
    product = build_product(task)
    # one unit, the episode, in the bar and the summary (not the sweep's work units)
    progress = Progress(
        episodes,
        f"{task.name}/{args.method}/seed {args.seed}",
        unit="episodes",
        enabled=not args.quiet,
    )

    def report(done: int, _total: int, exact: float) -> None:
        progress.update(done, exact=exact)

    try:
        record = train(
            task,
            args.method,
            args.seed,
            episodes=episodes,
            engine=args.engine,
            product=product,
            progress=report,
        )
    finally:
        progress.close()
    conf = "" if task.train.name == base else task.train.name
    out = write_run(record, Path(args.out) / run_dir_name(task.name, args.method, args.seed, conf))
    s = record.summary()
    lines = [
        f"{task.name} / {args.method} / seed {args.seed}: final exact acceptance "
        f"{s['final_exact_acceptance']:.4f} (p* = {record.p_star:.6f})",
        f"  {record.episodes} episodes, {s['steps']} steps in {s['train_seconds']:.2f} s "
        f"({s['steps_per_second']:,.0f} steps/s, {record.engine} engine); "
        f"evaluation {s['eval_seconds']:.2f} s",
        f"  evaluation split: rollouts {s['sampled_seconds']:.2f} s, "
        f"exact {s['exact_seconds']:.2f} s "
        f"({s['exact_reused']} of {s['checkpoints']} exact values reused)",
    ]
    for key, value in record.extra.items():
        if key == "protocol":  # every key of the protocol: in run.json
            continue
        if key != "overrides" or args.overrides:  # shown when --set was given
            lines.append(f"  {key}: {value}")
    files = "curve.csv, run.json" + (", q.npy" if record.q is not None else "")
    lines.append(f"  wrote {out}/{files}")
    print("\n".join(lines))
    sys.stdout.flush()
    return EXIT_OK
