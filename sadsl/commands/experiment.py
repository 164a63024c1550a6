"""``sadsl experiment``: run the paper's experiments (default: all four tasks)

Run a sweep (tasks x methods x seeds x configurations) in parallel, then aggregate it:
summary tables, curves, plots and the claims' verdicts (docs/experiments.md). --resume
continues an interrupted sweep.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from . import common

__all__ = ["QUICK_SEEDS", "add_arguments", "run"]

QUICK_SEEDS = 5  # --quick runs each task's first seeds only


def add_arguments(p: argparse.ArgumentParser) -> None:
    tasks = "task files or names (reach, recurrence, sequential, branching)"
    p.add_argument("tasks", nargs="*", metavar="TASK", help=tasks)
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
    common.add_option(p, "engine", default=None, help="the learning engine (default numba)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip finished runs (in --out, default the latest runs/experiment-*)",
    )
    p.add_argument("--no-plots", action="store_true", help="skip the PNG/SVG plots")
    common.add_overrides(p)  # --set: every task of the sweep
    where = p.add_argument_group("where runs execute (docs/cluster.md; needs sadsl[cluster])")
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on a Dask scheduler, e.g. tcp://host:8786"
    )
    where.add_argument(
        "--cluster",
        choices=["local", "slurm", "pbs", "sge", "lsf"],
        help="start a Dask cluster: local (--jobs workers) or jobs of a batch system",
    )
    where.add_argument(
        "--cluster-config",
        metavar="FILE.toml",
        help="the [cluster] table of a batch-system cluster (cores, memory, walltime, ...)",
    )
    where.add_argument(
        "--dry-run",
        action="store_true",
        help="print the job script --cluster would submit, and stop",
    )
    where.add_argument(
        "--retries",
        type=int,
        default=2,
        metavar="N",
        help="times a run is retried when its worker is lost (default 2)",
    )
    p.add_argument(
        "--claims",
        metavar="FILE",
        help="the claims to decide (TOML; default: the paper's, experiments/analysis/claims.toml)",
    )


def _csv_list(text: str | None, kind: type) -> list:  # type: ignore[type-arg]
    if text is None:
        return []
    try:
        return [kind(x.strip()) for x in text.split(",") if x.strip()]
    except ValueError:
        raise common.UsageError(f"sadsl: cannot read {text!r} as a comma-separated list") from None


def _check_backend_flags(args: argparse.Namespace) -> None:
    if args.scheduler and args.cluster:
        raise common.UsageError("sadsl: give one of --scheduler and --cluster")
    batch = args.cluster not in (None, "local")
    if batch and not args.cluster_config:
        raise common.UsageError(f"sadsl: --cluster {args.cluster} needs --cluster-config FILE.toml")
    if args.cluster_config and not batch:
        raise common.UsageError("sadsl: --cluster-config goes with --cluster slurm|pbs|sge|lsf")
    if args.dry_run and not batch:
        raise common.UsageError("sadsl: --dry-run goes with --cluster slurm|pbs|sge|lsf")
    if args.retries < 0:
        raise common.UsageError("sadsl: --retries must be at least 0")


def _scale(args: argparse.Namespace) -> float:
    import math

    if args.quick and args.episodes_scale != 1.0:
        raise common.UsageError("sadsl: --quick is --episodes-scale 0.1; give one of them")
    scale = 0.1 if args.quick else float(args.episodes_scale)
    if not math.isfinite(scale) or scale <= 0:
        raise common.UsageError(
            f"sadsl: --episodes-scale must be a finite positive number, got {args.episodes_scale}"
        )
    return scale


def run(args: argparse.Namespace) -> int:
    import os

    from ..errors import SweepError
    from ..experiments.progress import Progress
    from ..experiments.sweep.driver import run_sweep
    from ..experiments.sweep.plan import plan_jobs, read_plan
    from ..rl.tasks import PAPER_TASKS

    scale = _scale(args)
    if args.jobs is not None and args.jobs < 1:
        raise common.UsageError("sadsl: --jobs must be at least 1")
    _check_backend_flags(args)
    methods = _csv_list(args.methods, str) or None
    seeds = _csv_list(args.seeds, int) or None
    configurations = _csv_list(args.configurations, str) or None
    overrides = common.check_once([common.parse_override(t) for t in args.overrides])
    if seeds is not None and any(s < 0 for s in seeds):
        raise common.UsageError("sadsl: seeds must be non-negative integers")
    if args.dry_run:
        return _dry_run(args)
    out = args.out
    if out is None and args.resume:
        previous = sorted(Path("runs").glob("experiment-*"))
        if not previous:
            raise common.UsageError(
                "sadsl: --resume found no runs/experiment-* directory; pass --out"
            )
        out = str(previous[-1])
    if out is None:
        out = f"runs/experiment-{time.strftime('%Y%m%d-%H%M%S')}"
    n_jobs = args.jobs or os.cpu_count() or 1
    try:
        # Resuming without a new plan continues exactly the sweep recorded in OUT/sweep.json.
        fresh_plan = bool(
            args.tasks
            or methods
            or seeds
            or configurations
            or overrides
            or scale != 1.0
            or args.engine
        )
        if args.resume and not fresh_plan:
            jobs = read_plan(out).jobs
        else:
            jobs, loaded = plan_jobs(
                [str(common.task_path(t)) for t in args.tasks or PAPER_TASKS],
                methods=methods,
                seeds=seeds,
                configurations=configurations,
                max_seeds=QUICK_SEEDS if args.quick else None,
                episodes_scale=scale,
                engine=args.engine or "numba",
                out_dir=out,
                overrides=overrides,
            )
            for task in loaded.values():  # configurations that --set makes invalid
                for name, why in task.refused.items():
                    reason = why[0].message if why else "the overrides do not apply"
                    common.err(f"note: {task.name}: configuration {name!r} left out: {reason}")
        if not jobs:
            raise common.UsageError(
                "sadsl: no runs: the requested methods apply to none of the tasks"
            )
        if args.claims is not None:  # a bad claims file is reported before the sweep runs
            from ..experiments.analysis.claims import load_claims
            from ..rl.methods import method_names

            load_claims(args.claims, methods=frozenset(method_names()))
        backend = _backend(args, n_jobs)
        where = backend.description if backend is not None else processes(n_jobs)
        episodes = sum(j.episodes for j in jobs)
        common.err(
            f"sadsl experiment: {len(jobs)} runs ({episodes:,} episodes) on {where} -> {out}"
        )
        bar = Progress(1, "experiment", unit="work", parts=20)  # sadsl.experiments.sweep.work
        t0 = time.perf_counter()
        try:
            result = run_sweep(
                jobs,
                n_jobs=n_jobs,
                resume=args.resume,
                progress=lambda done, total, _last: bar.update(done, total=total),
                backend=backend,
                retries=args.retries,
            )
        finally:
            bar.close()
            if backend is not None:
                backend.close()
    except KeyboardInterrupt:
        if (Path(out) / "sweep.json").is_file():
            common.err(
                f"sadsl: interrupted; finished runs are kept in {out}; continue with "
                f"'sadsl experiment --resume --out {out}'"
            )
        else:
            common.err("sadsl: interrupted before the sweep began; nothing was run")
        return 130
    except SweepError as exc:
        common.err(str(exc))
        code = exc.diagnostics[0].code
        return (
            common.EXIT_TOOL
            if code == "S010"
            else common.EXIT_ERRORS
            if code == "S004"
            else common.EXIT_USAGE
        )
    wall = time.perf_counter() - t0
    if result.skipped:
        common.err(f"resumed: skipped {len(result.skipped)} finished run(s)")
    if result.redone:
        names = ", ".join(j.name for j in result.redone[:5])
        common.err(
            f"note: {len(result.redone)} run folder(s) were incomplete, unreadable or made "
            f"under another configuration, and were run again: {names}"
            + (", ..." if len(result.redone) > 5 else "")
        )
    try:
        paths = write_report(out, plots=not args.no_plots, claims=args.claims)
    except KeyboardInterrupt:
        common.err(
            f"sadsl: interrupted while writing the report; every run is kept in {out}; "
            f"write it with 'sadsl experiment --resume --out {out}'"
        )
        return 130
    print(f"done in {wall:.1f} s; wrote " + ", ".join(str(p) for p in paths))
    return common.EXIT_OK


def processes(n: int) -> str:
    """``1 process``, ``2 processes``."""
    return f"{n} process" if n == 1 else f"{n} processes"


def _backend(args: argparse.Namespace, n_jobs: int) -> Any:
    """The Dask backend the flags ask for, or None for the local process pool."""
    if not (args.scheduler or args.cluster):
        return None
    from ..experiments.sweep.cluster import dask_backend, read_cluster_config

    config = read_cluster_config(args.cluster_config, args.cluster) if args.cluster_config else None
    return dask_backend(
        scheduler=args.scheduler, cluster=args.cluster, config=config, n_workers=n_jobs
    )


def _dry_run(args: argparse.Namespace) -> int:
    from ..errors import SweepError
    from ..experiments.sweep.cluster import job_script, read_cluster_config

    try:
        config = read_cluster_config(args.cluster_config, args.cluster)
        script = job_script(args.cluster, config)
    except SweepError as exc:
        common.err(str(exc))
        return common.EXIT_TOOL if exc.diagnostics[0].code == "S010" else common.EXIT_USAGE
    print(script, end="" if script.endswith("\n") else "\n")
    common.err(
        f"sadsl: --dry-run: the sweep would submit up to {config.max_jobs} such job(s); "
        "the scheduler's address is filled in when it starts"
    )
    return common.EXIT_OK


def write_report(
    out: str | Path, *, plots: bool = True, claims: str | Path | None = None
) -> list[Path]:
    """The report of the runs in ``out`` (``experiments.analysis.results.write_results``)."""
    from ..experiments.analysis.results import write_results

    return write_results(out, plots=plots, claims=claims, note=common.err)
