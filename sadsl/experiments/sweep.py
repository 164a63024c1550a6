"""The paper's experiments: a sweep of tasks x methods x seeds, in parallel, resumable.

Each run is written to ``OUT/runs/TASK__METHOD__SEED/`` (``run.json`` last, atomically),
so an interrupted sweep keeps every finished run and ``resume=True`` skips them.  The
report (combined CSV, plots, ``summary.md``) is built from the run files alone.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing as mp
import os
import queue
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..api import load_task
from ..errors import NotApplicableError
from ..rl.methods import get_method
from ..rl.tasks import PAPER_TASKS, Task, TrainConfig, find_task
from .run import run_dir_name
from .work import RunWork, run_work

__all__ = ["Job", "SweepResult", "load_plan", "plan_jobs", "plan_work", "run_sweep"]

ProgressFn = Callable[[int, int, str], None]  # (work done, total work, last finished job)


@dataclass(frozen=True)
class Job:
    """One training run of the sweep."""

    task_path: str
    task: str
    method: str
    seed: int
    episodes: int
    engine: str
    out_dir: str
    configuration: str = ""  # "": the task's [train] configuration

    @property
    def name(self) -> str:
        return run_dir_name(self.task, self.method, self.seed, self.configuration)

    @property
    def run_dir(self) -> Path:
        return Path(self.out_dir) / "runs" / self.name

    @property
    def done(self) -> bool:
        """Finished with this very configuration (a run of another budget does not count)."""
        path = self.run_dir / "run.json"
        if not path.is_file():
            return False
        try:
            run = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return False
        recorded = (run.get("task"), run.get("method"), run.get("seed"), run.get("episodes"))
        if recorded != (self.task, self.method, self.seed, self.episodes):
            return False
        return not self.configuration or run.get("configuration") == self.configuration


@dataclass
class SweepResult:
    out_dir: Path
    jobs: list[Job]
    skipped: list[Job]
    wall_seconds: float
    interrupted: bool = False


def _portable(path: Path) -> str:
    """The task path relative to the working directory when it lies below it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _scaled(episodes: int, scale: float) -> int:
    return max(1, round(episodes * scale))


def plan_jobs(
    tasks: Sequence[str] = PAPER_TASKS,
    *,
    methods: Sequence[str] | None = None,
    seeds: Sequence[int] | None = None,
    configurations: Sequence[str] | None = None,
    max_seeds: int | None = None,
    episodes_scale: float = 1.0,
    engine: str = "numba",
    out_dir: str | Path,
) -> tuple[list[Job], dict[str, Task]]:
    """The runs of a sweep: every task x configuration (its ``[train]`` and each
    ``[configurations.NAME]``, or the requested ones it has) x (requested and applicable)
    method x seed (each task's first ``max_seeds`` seeds, when given)."""
    jobs: list[Job] = []
    loaded: dict[str, Task] = {}
    for ref in tasks:
        path = find_task(ref)
        task = load_task(path)
        loaded[task.name] = task
        wanted = [m for m in (methods or task.train.methods) if m in task.train.methods]
        for method in wanted:
            get_method(method)  # an unknown name is a TaskError naming the methods
        for i, cfg in enumerate(task.configurations):
            if configurations is not None and cfg.name not in configurations:
                continue
            for method in wanted:
                if i and not _applies(method, task.configured(cfg.name)):
                    continue  # e.g. the tau-MDP has no bootstrapped time-out
                chosen = seeds if seeds is not None else task.train.seeds[:max_seeds]
                for seed in chosen:
                    jobs.append(
                        Job(
                            _portable(path),
                            task.name,
                            method,
                            int(seed),
                            _scaled(cfg.episodes, episodes_scale),
                            engine,
                            str(out_dir),
                            cfg.name if i else "",
                        )
                    )
    return jobs, loaded


def _applies(method: str, task: Task) -> bool:
    """Whether ``method`` runs under the task's configuration (its own check)."""
    check = get_method(method).check
    if check is None:
        return True
    try:
        check(task)
    except NotApplicableError:
        return False
    return True


def plan_work(jobs: Sequence[Job]) -> dict[str, RunWork]:
    """Each job's work (:mod:`sadsl.experiments.work`), by job name; each task is loaded
    and its product built once."""
    from ..rl.product import build_product

    sizes: dict[tuple[str, str], tuple[TrainConfig, int, int]] = {}
    out: dict[str, RunWork] = {}
    for job in jobs:
        key = (job.task_path, job.configuration)
        if key not in sizes:
            task = load_task(job.task_path)
            product = build_product(task)
            cfg = task.configured(job.configuration).train if job.configuration else task.train
            sizes[key] = (cfg, product.horizon, product.n_states)
        cfg, horizon, states = sizes[key]
        out[job.name] = run_work(
            episodes=job.episodes,
            every=cfg.eval_every,
            episode_steps=horizon,
            horizon=horizon,
            rollouts=cfg.eval_rollouts,
            product_states=states,
        )
    return out


def load_plan(out_dir: str | Path) -> list[Job] | None:
    """The jobs recorded in ``OUT/sweep.json`` by an earlier (perhaps interrupted) sweep."""
    path = Path(out_dir) / "sweep.json"
    if not path.is_file():
        return None
    try:
        runs = json.loads(path.read_text())["runs"]
        return [Job(**{**r, "out_dir": str(out_dir)}) for r in runs]
    except (OSError, json.JSONDecodeError, KeyError, TypeError):
        return None


# -- workers ----------------------------------------------------------------------------------

_QUEUE: Any = None


def _init_worker(q: Any) -> None:
    global _QUEUE
    _QUEUE = q
    # Keep each worker on one core: the sweep parallelises over processes.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def _run_job(job: Job) -> dict[str, Any]:
    from .run import train, write_run

    task = load_task(job.task_path)
    if job.configuration:
        task = task.configured(job.configuration)

    def report(done: int, total: int, exact: float) -> None:
        if _QUEUE is not None:
            _QUEUE.put((job.name, done))

    t0 = time.perf_counter()
    try:
        record = train(
            task,
            job.method,
            job.seed,
            episodes=job.episodes,
            engine=job.engine,
            progress=report,
            keep_q=False,  # Q tables are large; curves are the result
        )
    except NotApplicableError as exc:
        return {"job": job.name, "skipped": str(exc)}
    record.extra["wall_seconds"] = round(time.perf_counter() - t0, 3)
    write_run(record, job.run_dir)
    return {"job": job.name, "final_exact": record.final_exact}


def run_sweep(
    jobs: Sequence[Job],
    *,
    n_jobs: int = 2,
    resume: bool = False,
    progress: ProgressFn | None = None,
) -> SweepResult:
    """Run the jobs over ``n_jobs`` processes; finished runs are skipped when resuming.
    ``progress`` is told the work done (:mod:`sadsl.experiments.work`) as runs advance."""
    if not jobs:
        raise ValueError("nothing to run")
    out_dir = Path(jobs[0].out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    todo = [j for j in jobs if not (resume and j.done)]
    skipped = [j for j in jobs if resume and j.done]
    work = plan_work(jobs) if progress is not None else {}
    done_eps = {j.name: (j.episodes if j in skipped else 0) for j in jobs}
    t0 = time.perf_counter()

    def tick(last: str) -> None:
        if progress is not None:
            done = sum(work[name].done(e) for name, e in done_eps.items())
            progress(done, sum(w.total for w in work.values()), last)

    tick("")
    if not todo:
        return SweepResult(out_dir, list(jobs), skipped, 0.0)
    ctx = mp.get_context("spawn")
    manager_queue: Any = ctx.Queue()
    interrupted = False
    pool = ProcessPoolExecutor(
        max_workers=max(1, n_jobs),
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(manager_queue,),
    )
    futures: dict[Future[dict[str, Any]], Job] = {}
    try:
        futures = {pool.submit(_run_job, j): j for j in todo}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _drain(manager_queue, done_eps)
            for f in finished:
                job = futures[f]
                f.result()  # re-raise worker errors here
                done_eps[job.name] = job.episodes
                tick(job.name)
            if not finished:
                tick("")
    except KeyboardInterrupt:
        interrupted = True
        workers = list((getattr(pool, "_processes", None) or {}).values())
        for f in futures:
            f.cancel()
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in workers:
            proc.terminate()
        raise
    finally:
        if not interrupted:
            pool.shutdown(wait=True)
        _record_sweep(out_dir, jobs, time.perf_counter() - t0, n_jobs, interrupted)
    return SweepResult(out_dir, list(jobs), skipped, time.perf_counter() - t0)


def _drain(q: Any, done_eps: dict[str, int]) -> None:
    while True:
        try:
            name, done = q.get_nowait()
        except queue.Empty:
            return
        except (OSError, EOFError):  # pragma: no cover - the queue went away
            return
        done_eps[name] = max(done_eps.get(name, 0), int(done))


def _record_sweep(
    out_dir: Path, jobs: Sequence[Job], seconds: float, n_jobs: int, interrupted: bool
) -> None:
    from ..support.outputs import atomic_write_text

    path = out_dir / "sweep.json"
    previous: dict[str, Any] = {}
    if path.is_file():
        try:
            previous = json.loads(path.read_text())
        except json.JSONDecodeError:
            previous = {}
    sessions = list(previous.get("sessions", []))
    sessions.append(
        {
            "wall_seconds": round(seconds, 3),
            "jobs": n_jobs,
            "interrupted": interrupted,
            "cpu_count": os.cpu_count(),
        }
    )
    data = {
        "runs": [dataclasses.asdict(j) for j in jobs],
        "sessions": sessions,
        "wall_seconds": round(sum(s["wall_seconds"] for s in sessions), 3),
    }
    atomic_write_text(path, json.dumps(data, indent=2) + "\n")
