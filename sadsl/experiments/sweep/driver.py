"""The paper's experiments: a sweep of tasks x methods x seeds over an executor, resumable.

The driver plans the runs (:mod:`.plan`), writes ``OUT/sweep.json`` before the first run
starts, submits every unfinished run to a backend (:mod:`.executors`: the local process
pool by default, or Dask, :mod:`.cluster`) and writes each returned record itself to
``OUT/runs/TASK__METHOD__SEED/``: the folder is built under a temporary name and renamed
into place, so it is complete or absent.  A run whose worker is lost is retried (at most
``retries`` times); each run is written once.  Ctrl-C cancels outstanding work and keeps
the finished runs; ``resume=True`` runs only the unfinished ones (:mod:`.resume`).
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ...errors import SweepError
from ...rl.tasks import Task, TrainConfig
from ...support.outputs import atomic_write_text, make_directory
from .executors import Backend, LocalPool
from .plan import Job, Plan, plan_jobs, read_plan, task_fingerprint, write_plan
from .resume import check_fresh, check_resume, expected_fingerprint, run_state
from .work import RunWork, run_work

__all__ = ["Job", "SweepResult", "load_plan", "plan_jobs", "plan_work", "run_sweep"]

ProgressFn = Callable[[int, int, str], None]  # (work done, total work, last finished job)


@dataclass
class SweepResult:
    out_dir: Path
    jobs: list[Job]
    skipped: list[Job]
    wall_seconds: float
    interrupted: bool = False
    redone: list[Job] = field(default_factory=list)  # damaged or stale folders run again


def plan_work(jobs: Sequence[Job], tasks: Mapping[str, Task] | None = None) -> dict[str, RunWork]:
    """Each job's work (:mod:`sadsl.experiments.sweep.work`), by job name; each task is loaded
    (unless given) and its product built once."""
    from ...rl.product import build_product

    sizes: dict[tuple[str, str], tuple[TrainConfig, int, int]] = {}
    products: dict[str, tuple[int, int]] = {}
    out: dict[str, RunWork] = {}
    for job in jobs:
        key = (job.task, job.configuration)
        if key not in sizes:
            task = (tasks or {}).get(job.task) or job.load()
            if job.task not in products:
                product = build_product(task)
                products[job.task] = (product.horizon, product.n_states)
            cfg = task.configured(job.configuration).train if job.configuration else task.train
            sizes[key] = (cfg, *products[job.task])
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


def load_plan(out_dir: str | Path) -> list[Job]:
    """The jobs recorded in ``OUT/sweep.json`` (S001 if there is none or it is unreadable)."""
    return read_plan(out_dir).jobs


def _load_tasks(jobs: Sequence[Job]) -> dict[str, Task]:

    out: dict[str, Task] = {}
    for job in jobs:
        if job.task not in out:
            out[job.task] = job.load()
    return out


def _shippable(task: Task) -> Task | None:
    """The task itself when it pickles (workers then need no file), else None (the
    worker loads it from its path)."""
    try:
        pickle.dumps(task)
    except Exception:
        return None
    return task


def write_record(job: Job, result: Mapping[str, Any], fingerprint: Mapping[str, Any]) -> Path:
    """Write a worker's record to ``job.run_dir``: built under a temporary name next to
    it and renamed into place, so the folder is complete or absent."""
    final = job.run_dir
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{job.name}.", suffix=".tmp", dir=final.parent))
    old: Path | None = None
    try:
        atomic_write_text(tmp / "curve.csv", str(result["curve"]))
        summary = {**result["summary"], "fingerprint": dict(fingerprint)}
        atomic_write_text(tmp / "run.json", json.dumps(summary, indent=2) + "\n")
        if final.exists():
            old = final.with_name(f".{job.name}.{os.getpid()}.old")
            final.rename(old)
        tmp.rename(final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and not final.exists():
            old.rename(final)
            old = None
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return final


def _clean_temporaries(out_dir: Path) -> None:
    runs = out_dir / "runs"
    if runs.is_dir():
        for p in runs.glob(".*__*__*.*"):
            if p.is_dir() and p.suffix in (".tmp", ".old"):
                shutil.rmtree(p, ignore_errors=True)


def run_sweep(
    jobs: Sequence[Job],
    *,
    n_jobs: int = 2,
    resume: bool = False,
    progress: ProgressFn | None = None,
    backend: Backend | None = None,
    tasks: Mapping[str, Task] | None = None,
    retries: int = 2,
) -> SweepResult:
    """Run the jobs on ``backend`` (default: a local pool of ``n_jobs`` processes); with
    ``resume``, continue the sweep recorded in ``OUT/sweep.json`` (S001-S003 when that is
    not possible).  ``progress`` is told the work done (:mod:`.work`) as runs advance.
    A run whose worker is lost is retried at most ``retries`` times; runs still lost after
    that end the sweep with S004, once every other run is finished."""
    if not jobs:
        raise ValueError("nothing to run")
    out_dir = Path(jobs[0].out_dir)
    loaded = dict(tasks) if tasks is not None else _load_tasks(jobs)
    prints = {name: task_fingerprint(t) for name, t in loaded.items()}
    if resume:
        plan = read_plan(out_dir)
        check_resume(plan, jobs, prints)
        plan.jobs, plan.tasks = list(jobs), prints
    else:
        check_fresh(out_dir, jobs)
        plan = Plan(list(jobs), prints)
    make_directory(out_dir)
    _clean_temporaries(out_dir)
    fingerprints = {j.name: expected_fingerprint(j, prints) for j in jobs}
    states = {j.name: run_state(j, fingerprints[j.name]) if resume else "absent" for j in jobs}
    skipped = [j for j in jobs if states[j.name] == "finished"]
    redone = [j for j in jobs if states[j.name] in ("damaged", "stale")]
    todo = [j for j in jobs if states[j.name] != "finished"]
    write_plan(out_dir, plan)  # before the first run starts
    work = plan_work(jobs, loaded)
    # the largest runs first, so that the last ones to finish are small: no idle tail
    todo.sort(key=lambda j: -work[j.name].total)
    done_eps = {j.name: (j.episodes if states[j.name] == "finished" else 0) for j in jobs}
    t0 = time.perf_counter()

    def tick(last: str) -> None:
        if progress is not None:
            done = sum(work[name].done(e) for name, e in done_eps.items())
            progress(done, sum(w.total for w in work.values()), last)

    tick("")
    if not todo:
        return SweepResult(out_dir, list(jobs), skipped, 0.0, redone=redone)
    own = backend is None
    pool: Backend = LocalPool(n_jobs) if backend is None else backend
    interrupted = False
    try:
        failed = _drive(pool, todo, loaded, fingerprints, done_eps, tick, retries)
    except KeyboardInterrupt:
        interrupted = True
        pool.abort()
        raise
    except BaseException:
        pool.abort()
        raise
    else:
        if own:
            pool.close()
    finally:
        seconds = time.perf_counter() - t0
        plan.sessions.append(
            {
                "wall_seconds": round(seconds, 3),
                "jobs": n_jobs,
                "backend": pool.description,
                "interrupted": interrupted,
                "cpu_count": os.cpu_count(),
            }
        )
        write_plan(out_dir, plan)
    if failed:
        names = ", ".join(j.name for j in failed[:5]) + (", ..." if len(failed) > 5 else "")
        raise SweepError.single(
            "S004",
            f"{len(failed)} run(s) lost their worker {retries + 1} times and were not "
            f"finished: {names}",
            None,
            f"the other runs are kept; finish with 'sadsl experiment --resume --out {out_dir}'",
        )
    return SweepResult(out_dir, list(jobs), skipped, seconds, redone=redone)


def _drive(
    pool: Backend,
    todo: Sequence[Job],
    tasks: Mapping[str, Task],
    fingerprints: Mapping[str, Any],
    done_eps: dict[str, int],
    tick: Callable[[str], None],
    retries: int,
) -> list[Job]:
    """Submit, collect, write, retry; returns the runs whose retries ran out."""
    payload = {name: _shippable(t) for name, t in tasks.items()}
    futures: dict[Future[dict[str, Any]], Job] = {}
    attempts = {j.name: 0 for j in todo}
    written: set[str] = set()
    failed: list[Job] = []

    def submit(job: Job) -> None:
        done_eps[job.name] = 0
        futures[pool.submit(job, payload[job.task])] = job

    for job in todo:
        submit(job)
    while futures:
        finished, _ = wait(list(futures), timeout=0.2, return_when=FIRST_COMPLETED)
        for name, eps in pool.heartbeats():
            if name in done_eps and name not in written:
                done_eps[name] = max(done_eps[name], eps)
        lost: list[Job] = []
        for f in sorted(finished, key=lambda f: futures[f].name):
            job = futures.pop(f)
            try:
                result = f.result()
            except Exception as exc:
                if not pool.is_lost(exc):
                    raise
                lost.append(job)
                continue
            if job.name in written:
                continue  # a duplicate of a retried run: the first record stands
            if "skipped" not in result:
                write_record(job, result, fingerprints[job.name])
            written.add(job.name)
            done_eps[job.name] = job.episodes
            tick(job.name)
        if lost:
            dropped = pool.restart()
            for job in lost:
                attempts[job.name] += 1
                if attempts[job.name] > retries:
                    failed.append(job)
                else:
                    submit(job)
            if dropped:  # the work in flight went with the old pool: run it again
                for f, job in sorted(futures.items(), key=lambda fj: fj[1].name):
                    if job not in lost:
                        del futures[f]
                        submit(job)
        if not finished:
            tick("")
    return failed
