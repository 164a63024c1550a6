"""Where a sweep's runs execute: the seam between the sweep driver and an executor.

A :class:`Backend` submits one job at a time and returns a
:class:`concurrent.futures.Future` of the worker's record (:mod:`.worker`).  The local
process pool (:class:`LocalPool`, the default) also streams per-run heartbeats for the
progress bar, and is restarted when a worker process dies; :class:`ExecutorBackend` wraps
any ``concurrent.futures.Executor`` (Dask's ``Client.get_executor()`` is one, see
:mod:`.cluster`).  ``is_lost`` tells the driver which failures are a lost worker (the run is
retried) rather than an error of the run itself (the sweep stops with it).
"""

from __future__ import annotations

import multiprocessing as mp
import queue
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from ...rl.tasks import Task
from .plan import Job
from .worker import execute, init_worker

__all__ = ["Backend", "ExecutorBackend", "LocalPool"]


class Backend(Protocol):
    """What the sweep driver needs from an executor."""

    description: str  # for messages: "2 processes", "Dask scheduler tcp://..."

    def submit(self, job: Job, task: Task | None) -> Future[dict[str, Any]]: ...

    def heartbeats(self) -> list[tuple[str, int]]:
        """(job name, episodes done) reported since the last call (may be empty)."""
        ...

    def is_lost(self, exc: BaseException) -> bool:
        """Whether the failure means the worker was lost (not the run's own error)."""
        ...

    def restart(self) -> bool:
        """Make the backend usable again after a lost worker (before resubmitting); true
        when the work in flight was dropped with it (and must be submitted again)."""
        ...

    def abort(self) -> None:
        """Ctrl-C: cancel outstanding work and stop the workers this backend started."""
        ...

    def close(self) -> None: ...


class ExecutorBackend:
    """Any ``concurrent.futures.Executor``; a failure is a lost worker when its type is
    one of ``lost`` (e.g. Dask's ``KilledWorker``)."""

    def __init__(
        self,
        executor: Executor,
        description: str = "an executor",
        *,
        lost: tuple[type[BaseException], ...] = (),
    ) -> None:
        self.executor = executor
        self.description = description
        self._lost = lost

    def submit(self, job: Job, task: Task | None) -> Future[dict[str, Any]]:
        return self.executor.submit(execute, job, task)

    def heartbeats(self) -> list[tuple[str, int]]:
        return []

    def is_lost(self, exc: BaseException) -> bool:
        return isinstance(exc, self._lost)

    def restart(self) -> bool:
        return False

    def abort(self) -> None:
        self.executor.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        self.executor.shutdown(wait=True)


class LocalPool:
    """This machine's spawn-mode process pool, ``n_jobs`` workers (the default backend)."""

    def __init__(self, n_jobs: int) -> None:
        self.n_jobs = max(1, int(n_jobs))
        self.description = f"{self.n_jobs} process" + ("es" if self.n_jobs != 1 else "")
        self._ctx = mp.get_context("spawn")
        self._queue: Any = self._ctx.Queue()
        self._pids: set[int] = set()
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=self.n_jobs,
            mp_context=self._ctx,
            initializer=init_worker,
            initargs=(self._queue,),
        )

    def submit(self, job: Job, task: Task | None) -> Future[dict[str, Any]]:
        return self._pool.submit(execute, job, task)

    def heartbeats(self) -> list[tuple[str, int]]:
        out: list[tuple[str, int]] = []
        while True:
            try:
                name, done = self._queue.get_nowait()
            except queue.Empty:
                return out
            except (OSError, EOFError, ValueError):  # pragma: no cover - the queue went away
                return out
            if name:
                out.append((str(name), int(done)))
            else:
                self._pids.add(int(done))

    def is_lost(self, exc: BaseException) -> bool:
        return isinstance(exc, BrokenProcessPool)

    def restart(self) -> bool:
        self.heartbeats()
        self._pool.shutdown(wait=False, cancel_futures=True)  # a broken pool ends its workers
        self._stop_workers()
        self._pool = self._new_pool()
        return True

    def _stop_workers(self) -> None:
        """Terminate the live workers of this pool: the processes that announced their pid
        and are still children of this process."""
        for child in mp.active_children():
            if child.pid in self._pids:
                child.terminate()
        self._pids.clear()

    def abort(self) -> None:
        self.heartbeats()
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._stop_workers()

    def close(self) -> None:
        self._pool.shutdown(wait=True)
        self._queue.close()
