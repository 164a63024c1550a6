"""``sadsl experiment``: the paper's four experiments, in parallel, with plots and a summary."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .common import EXIT_OK, UsageError, err, task_path

__all__ = ["QUICK_SEEDS", "add_parser", "run"]

QUICK_SEEDS = 5  # --quick runs each task's first seeds only


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("experiment", help="run the paper's experiments (default: all four tasks)")
    p.add_argument(
        "tasks",
        nargs="*",
        metavar="TASK",
        help="task files or names (reach, recurrence, sequential, branching)",
    )
    from ..rl.methods import method_names

    p.add_argument("--methods", help="comma-separated subset of " + ",".join(method_names()))
    p.add_argument(
        "--seeds",
        help="comma-separated seeds (default: each task's seeds, 30 for the bundled tasks)",
    )
    p.add_argument(
        "--configurations",
        metavar="NAMES",
        help="comma-separated configurations to run (default: every configuration of each "
        "task: its [train] table and each [configurations.NAME])",
    )
    p.add_argument(
        "--episodes-scale",
        type=float,
        default=1.0,
        metavar="F",
        help="scale every episode budget by F (default 1.0)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke test: --episodes-scale 0.1 and each task's first 5 seeds",
    )
    p.add_argument("--out", metavar="DIR", help="output directory (default runs/experiment-TIME)")
    p.add_argument(
        "--jobs",
        type=int,
        default=None,
        metavar="N",
        help="parallel processes (default: the number of CPUs)",
    )
    p.add_argument("--engine", choices=["numba", "python"], default="numba")
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip finished runs (in --out, default the latest runs/experiment-*)",
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG/SVG plots")
    p.add_argument(
        "--claims",
        metavar="FILE",
        help="the claims to decide (TOML; default: the paper's, sadsl/experiments/claims.toml)",
    )
    p.set_defaults(func=run)


def _csv_list(text: str | None, kind: type) -> list:  # type: ignore[type-arg]
    if text is None:
        return []
    try:
        return [kind(x.strip()) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"sadsl: cannot read {text!r} as a comma-separated list") from None


def run(args: argparse.Namespace) -> int:
    import os

    from ..experiments.progress import Progress
    from ..experiments.sweep import load_plan, plan_jobs, run_sweep
    from ..rl.tasks import PAPER_TASKS

    if args.quick and args.episodes_scale != 1.0:
        raise UsageError("sadsl: --quick is --episodes-scale 0.1; give one of them")
    scale = 0.1 if args.quick else args.episodes_scale
    if scale <= 0:
        raise UsageError("sadsl: --episodes-scale must be positive")
    if args.jobs is not None and args.jobs < 1:
        raise UsageError("sadsl: --jobs must be at least 1")
    methods = _csv_list(args.methods, str) or None
    seeds = _csv_list(args.seeds, int) or None
    configurations = _csv_list(args.configurations, str) or None
    if seeds is not None and any(s < 0 for s in seeds):
        raise UsageError("sadsl: seeds must be non-negative integers")
    out = args.out
    if out is None and args.resume:
        previous = sorted(Path("runs").glob("experiment-*"))
        if not previous:
            raise UsageError("sadsl: --resume found no runs/experiment-* directory; pass --out")
        out = str(previous[-1])
    if out is None:
        out = f"runs/experiment-{time.strftime('%Y%m%d-%H%M%S')}"
    # Resuming without a new plan continues exactly the sweep recorded in OUT/sweep.json.
    fresh_plan = bool(args.tasks or methods or seeds or configurations or scale != 1.0)
    recorded = load_plan(out) if args.resume and not fresh_plan else None
    jobs = (
        recorded
        if recorded
        else plan_jobs(
            [str(task_path(t)) for t in args.tasks or PAPER_TASKS],
            methods=methods,
            seeds=seeds,
            configurations=configurations,
            max_seeds=QUICK_SEEDS if args.quick else None,
            episodes_scale=scale,
            engine=args.engine,
            out_dir=out,
        )[0]
    )
    if not jobs:
        raise UsageError("sadsl: no runs: the requested methods apply to none of the tasks")
    if args.claims is not None:  # a bad claims file is reported before the sweep runs
        from ..experiments.claims import load_claims
        from ..rl.methods import method_names

        load_claims(args.claims, methods=frozenset(method_names()))
    n_jobs = args.jobs or os.cpu_count() or 1
    episodes = sum(j.episodes for j in jobs)
    print(
        f"sadsl experiment: {len(jobs)} runs ({episodes:,} episodes) on {n_jobs} processes "
        f"-> {out}",
        file=sys.stderr,
    )
    bar = Progress(1, "experiment", unit="steps", parts=20)
    t0 = time.perf_counter()
    try:
        result = run_sweep(
            jobs,
            n_jobs=n_jobs,
            resume=args.resume,
            progress=lambda done, total, _last: bar.update(done, total=total),
        )
    except KeyboardInterrupt:
        bar.close()
        err(
            f"sadsl: interrupted; finished runs are kept in {out}; continue with "
            f"'sadsl experiment --resume --out {out}'"
        )
        return 130
    bar.close()
    wall = time.perf_counter() - t0
    if result.skipped:
        print(f"resumed: skipped {len(result.skipped)} finished run(s)", file=sys.stderr)
    paths = write_report(out, plots=not args.no_plots, claims=args.claims)
    print(f"done in {wall:.1f} s; wrote " + ", ".join(str(p) for p in paths))
    return EXIT_OK


def write_report(
    out: str | Path, *, plots: bool = True, claims: str | Path | None = None
) -> list[Path]:
    """The report of the runs in ``out`` (:func:`sadsl.experiments.results.write_results`)."""
    from ..experiments.results import write_results

    return write_results(out, plots=plots, claims=claims, note=err)
