"""The playground's endpoints: what each request may carry and which worker job answers it.

A :class:`Playground` holds what the server was started with (the readable files, the
limits) and answers each API request with JSON, or (``/api/train``) with a stream of
server-sent events.  Requests are validated here; the work happens in
:mod:`sadsl.serve.worker`.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from .codes import Problem
from .files import MAX_FILE, FileSet
from .worker import Limits, run_job, start_job

__all__ = ["POST_ROUTES", "Playground", "TrainStream"]

JSON = dict[str, Any]
_TICK = 1.0  # seconds between keep-alive comments of an idle stream
_MAX_EPISODES = 1_000_000


@dataclass
class Playground:
    """The server's state: the files it may read, the limits, the jobs running."""

    files: FileSet
    limits: Limits = field(default_factory=Limits)
    max_body: int = 2 * MAX_FILE
    jobs: int = 4
    trainings: int = 2
    _slots: threading.BoundedSemaphore = field(init=False, repr=False)
    _train_slots: threading.BoundedSemaphore = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._slots = threading.BoundedSemaphore(self.jobs)
        self._train_slots = threading.BoundedSemaphore(self.trainings)

    # -- reading files -------------------------------------------------------------------

    def listing(self) -> JSON:
        from ..rl.methods import method_names

        return {"ok": True, "files": self.files.listing(), "methods": list(method_names())}

    def open_file(self, body: JSON) -> JSON:
        opened = self.files.open(body.get("key"))
        out: JSON = {"ok": True, "key": opened.key, "kind": opened.kind, "text": opened.text}
        if opened.kind == "task":
            spec = self.files.open(opened.spec_key) if opened.spec_key else None
            out["spec"] = {"key": spec.key, "text": spec.text} if spec else None
        return out

    # -- jobs ----------------------------------------------------------------------------

    def _payload(self, body: JSON) -> JSON:
        """The job payload of a request: the spec text, and the task file's text with the
        folder its spec path is relative to (from the served file, never from the page)."""
        spec = _text(body, "spec")
        name = body.get("spec_name") or "<playground>"
        if not isinstance(name, str) or len(name) > 200:
            raise Problem("P002", "'spec_name' must be a short string")
        payload: JSON = {"spec": spec, "spec_name": name}
        if body.get("task") is not None:
            key = body.get("task_key")
            path = self.files.path(key)
            if path.suffix != ".toml":
                raise Problem("P002", f"{key!r} is not a task file")
            payload.update(task=_text(body, "task"), task_name=key, task_base=str(path.parent))
        return payload

    def job(self, kind: str, body: JSON) -> JSON:
        payload = self._payload(body)
        if kind == "phi":
            payload["location"] = _text(body, "location")
        elif kind == "export":
            payload["format"] = _text(body, "format")
        if not self._slots.acquire(timeout=self.limits.seconds):
            raise Problem("P010", "the server is busy with other jobs")
        try:
            return run_job(kind, payload, self.limits)
        finally:
            self._slots.release()

    def train(self, body: JSON) -> TrainStream:
        """Start the training run a request asks for (the caller must close it)."""
        payload = self._payload(body)
        if "task" not in payload:
            raise Problem("P002", "training needs a task file: open one of the .toml files")
        method = _text(body, "method")
        episodes, seed = body.get("episodes"), body.get("seed", 0)
        for key, value, hi in (("episodes", episodes, _MAX_EPISODES), ("seed", seed, 2**32)):
            if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < hi:
                raise Problem("P002", f"'{key}' must be a whole number in [0, {hi})")
        engine = body.get("engine", "numba")
        if engine not in ("numba", "python"):
            raise Problem("P002", "'engine' must be 'numba' or 'python'")
        configuration = body.get("configuration")
        if configuration is not None and not isinstance(configuration, str):
            raise Problem("P002", "'configuration' must be a string")
        payload.update(
            method=method,
            episodes=episodes,
            seed=seed,
            engine=engine,
            configuration=configuration,
        )
        if not self._train_slots.acquire(blocking=False):
            raise Problem("P010", f"{self.trainings} trainings are running already")
        try:
            return TrainStream(payload, self.limits, self._train_slots)
        except BaseException:
            self._train_slots.release()
            raise


class TrainStream:
    """A training run for one request: :meth:`events`, then :meth:`close` (always)."""

    def __init__(self, payload: JSON, limits: Limits, slot: threading.BoundedSemaphore) -> None:
        self._running = start_job("train", payload, limits, seconds=limits.train_seconds)
        self._slot: threading.BoundedSemaphore | None = slot

    def events(self) -> Iterator[tuple[str, JSON]]:
        """The run's ``event`` messages (curve points) and its ``result``, with a
        ``tick`` each second without news (the keep-alive that notices a closed page)."""
        return self._running.messages(tick=_TICK)

    def close(self) -> None:
        """Kill the worker if it still runs and free the training slot."""
        self._running.stop()
        if self._slot is not None:
            self._slot.release()
            self._slot = None


def _text(body: JSON, key: str) -> str:
    value = body.get(key)
    if not isinstance(value, str):
        raise Problem("P002", f"the request has no string field {key!r}")
    return value


POST_ROUTES = {
    "/api/file": "open",
    "/api/check": "check",
    "/api/view": "view",
    "/api/phi": "phi",
    "/api/fmt": "fmt",
    "/api/export": "export",
    "/api/train": "train",
}
