"""Jobs in a worker process with a time and a memory limit, so no spec can hang the server.

Each job runs in a fresh process forked from a fork server that has sadsl imported and its
parser built (:mod:`sadsl.serve.preload`), so a job starts in a few milliseconds.  The child
caps its address space (``RLIMIT_AS``) before it reads the payload; the parent waits at most
the time limit, then kills it.  A job sends messages over a pipe: any number of
``("event", data)`` (a training curve's points) and one final ``("result", data)``.
"""

from __future__ import annotations

import multiprocessing
import sys
import threading
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any

from .codes import problem

__all__ = ["Limits", "Running", "run_job", "start_job", "warm_up"]

JSON = dict[str, Any]
Emit = Callable[[JSON], None]

_LOCK = threading.Lock()
_CONTEXT: list[Any] = []


@dataclass(frozen=True)
class Limits:
    """``seconds``: wall-clock time a job may take; ``memory``: its address space, bytes."""

    seconds: float = 20.0
    memory: int = 2 << 30
    train_seconds: float = 600.0


def _context() -> Any:
    with _LOCK:
        if not _CONTEXT:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(["sadsl.serve.preload"])
            _CONTEXT.append(ctx)
        return _CONTEXT[0]


def _failure(code: str, message: str) -> JSON:
    return {"ok": False, "diagnostics": [problem(code, message).to_dict()]}


def _child(conn: Connection, kind: str, payload: JSON, memory: int) -> None:
    """The worker: limit the address space, run the job, send its messages."""
    import resource

    from ..errors import SadslError

    try:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    except (ValueError, OSError) as exc:  # a platform that will not cap it (macOS)
        print(f"sadsl serve: the memory limit is not enforced here: {exc}", file=sys.stderr)
    try:
        from .jobs import JOBS

        def emit(data: JSON) -> None:
            conn.send(("event", data))

        result = JOBS[kind](payload, emit)
    except MemoryError:
        result = _failure("P006", "the job ran out of memory (it needs more than the limit)")
    except SadslError as exc:
        result = {"ok": False, "diagnostics": [d.to_dict() for d in exc.diagnostics]}
    except Exception:  # an internal error: the console gets the traceback, the page a code
        traceback.print_exc(file=sys.stderr)
        result = _failure("P009", f"internal error in the {kind} job")
    try:
        conn.send(("result", result))
    except MemoryError:
        conn.send(("result", _failure("P006", "the job's result is larger than the limit")))


class Running:
    """A started job: iterate over its messages; :meth:`stop` kills it."""

    def __init__(self, kind: str, payload: JSON, limits: Limits, seconds: float) -> None:
        ctx = _context()
        self._kind, self._seconds = kind, seconds
        self._conn, child = ctx.Pipe(duplex=False)
        self._process = ctx.Process(
            target=_child, args=(child, kind, payload, limits.memory), daemon=True
        )
        self._process.start()
        child.close()

    def messages(self, tick: float | None = None) -> Iterator[tuple[str, JSON]]:
        """The job's events, then its result (a P005/P006/P007 failure if it did not
        finish); with ``tick``, a ``("tick", {})`` after each ``tick`` seconds without a
        message (a stream's keep-alive).  The process is gone when the iteration ends."""
        import time

        deadline = time.monotonic() + self._seconds
        try:
            while True:
                left = deadline - time.monotonic()
                if left > 0 and not self._conn.poll(left if tick is None else min(left, tick)):
                    if time.monotonic() < deadline:
                        yield "tick", {}
                        continue
                    left = 0
                if left <= 0:
                    yield (
                        "result",
                        _failure(
                            "P005", f"the {self._kind} job took longer than {self._seconds:g} s"
                        ),
                    )
                    return
                try:
                    kind, data = self._conn.recv()
                except (EOFError, OSError):
                    yield "result", self._died()
                    return
                yield kind, data
                if kind == "result":
                    return
        finally:
            self.stop()

    def _died(self) -> JSON:
        self._process.join(5)
        code = self._process.exitcode
        if code is not None and code < 0 and -code == 9:
            why = "was killed (out of memory?)"
        else:
            why = f"stopped with exit status {code}"
        return _failure("P007", f"the {self._kind} worker {why}")

    def stop(self) -> None:
        """Kill the worker (if it still runs) and reap it."""
        if self._process.is_alive():
            self._process.kill()
        self._process.join()
        self._conn.close()


def start_job(kind: str, payload: JSON, limits: Limits, *, seconds: float | None = None) -> Running:
    """Start job ``kind`` (a key of :data:`sadsl.serve.jobs.JOBS`) on ``payload``."""
    return Running(kind, payload, limits, limits.seconds if seconds is None else seconds)


def run_job(kind: str, payload: JSON, limits: Limits) -> JSON:
    """Run a job that sends no events and return its result."""
    result: JSON = {}
    for kind_, data in start_job(kind, payload, limits).messages():
        if kind_ == "result":
            result = data
    return result


def warm_up(limits: Limits | None = None) -> None:
    """Start the fork server (it imports sadsl and builds the parser) with a job that does
    nothing, so the first real job is answered warm."""
    run_job("sleep", {}, limits or Limits(seconds=60.0))
