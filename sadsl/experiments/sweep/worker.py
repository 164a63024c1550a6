"""What a sweep worker runs: one job, returned as a plain record (no files written).

Workers need no shared file system: the driver sends the loaded task (or, when it cannot be
pickled, its path) and writes the returned record itself.  The record holds the run's
``run.json`` summary and its ``curve.csv`` text, both made here with the same code on
every backend, so outputs are byte-identical wherever a run executes.
"""

from __future__ import annotations

import os
import time
from typing import Any

from ...errors import NotApplicableError
from ...rl.tasks import Task
from .plan import Job

__all__ = ["THREAD_VARS", "execute", "init_worker", "setup_worker"]

# Keep each worker on one core: a sweep parallelises over runs.
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")

_QUEUE: Any = None  # the local pool's heartbeat queue (set in each worker process)


def setup_worker(numba_cache_dir: str | None = None) -> None:
    """Environment of a worker process, before numba loads: one thread per worker and,
    when given, numba's compile cache directory (``NUMBA_CACHE_DIR``)."""
    for var in THREAD_VARS:
        os.environ.setdefault(var, "1")
    if numba_cache_dir:
        os.environ.setdefault("NUMBA_CACHE_DIR", numba_cache_dir)


def init_worker(q: Any) -> None:
    """The local pool's initializer: the heartbeat queue; the worker announces its pid
    (so that the driver can stop the workers it started on Ctrl-C)."""
    global _QUEUE
    _QUEUE = q
    setup_worker()
    q.put(("", os.getpid()))


def execute(job: Job, task: Task | None, numba_cache_dir: str | None = None) -> dict[str, Any]:
    """Train ``job`` and return ``{"job", "summary", "curve"}`` (or ``{"job", "skipped"}``
    when the method does not apply).  ``numba_cache_dir`` is set as ``NUMBA_CACHE_DIR``
    unless the worker has one (numba is not loaded before the first run's training)."""
    if numba_cache_dir:
        setup_worker(numba_cache_dir)
    from ..run import curve_csv, train

    if task is None:
        task = job.load()
    if job.configuration:
        task = task.configured(job.configuration)
    queue = _QUEUE

    def report(done: int, total: int, exact: float) -> None:
        if queue is not None:
            queue.put((job.name, done))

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
    return {"job": job.name, "summary": record.summary(), "curve": curve_csv(record)}
