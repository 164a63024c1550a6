"""Progress for long runs: a bar on a terminal (tqdm when installed), plain lines otherwise.

The count is whatever the caller measures work in: episodes for one run, or the steps of
work of :mod:`sadsl.experiments.sweep.work` for a sweep, so that the estimated time left is
honest across runs of very different cost.

Progress never costs the work it reports on: when its stream fails (``2>&1 | head -2``
closes the pipe, a full disk), it stops printing and the run goes on.
"""

from __future__ import annotations

import contextlib
import sys
import time
from typing import Any, TextIO

__all__ = ["Progress", "count", "duration"]


def count(n: float) -> str:
    """A count for people: ``950``, ``12.5k``, ``3.4M``, ``1.2G``."""
    for scale, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(n) >= scale:
            return f"{n / scale:.1f}{suffix}"
    return f"{n:.0f}"


def duration(seconds: float) -> str:
    """``42s``, ``3m05s``, ``1h02m``."""
    s = max(0, round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{(s % 3600) // 60:02d}m"


class Progress:
    """``update(done, **status)`` with an absolute count; ``close()`` at the end.

    On a terminal it draws a progress bar (tqdm if available); otherwise it prints a plain
    line each time another ``1/parts`` of the total is done (or every ``every`` units),
    with the time so far and the estimated time left, so logs stay short.
    ``update(done, total=...)`` changes the total (a sweep learns it once planned).
    """

    def __init__(
        self,
        total: int,
        desc: str,
        *,
        unit: str = "ep",
        every: int | None = None,
        parts: int = 10,
        stream: TextIO | None = None,
        enabled: bool = True,
    ) -> None:
        self.desc = desc
        self.unit = unit
        self.stream = stream if stream is not None else sys.stderr
        self._every = every
        self._parts = max(int(parts), 1)
        self.enabled = enabled
        self.done = 0
        self._start = time.perf_counter()
        self._bar: Any = None
        self._set_total(total)
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from tqdm import tqdm

                self._bar = tqdm(
                    total=self.total,
                    desc=desc,
                    unit=unit,
                    unit_scale=True,
                    file=self.stream,
                    leave=True,
                    dynamic_ncols=True,
                )
            except ImportError:  # pragma: no cover - tqdm is in the rl extra
                self._bar = None

    def _set_total(self, total: int) -> None:
        self.total = max(int(total), 1)
        self.every = self._every if self._every else max(self.total // self._parts, 1)
        self._next_line = (self.done // self.every + 1) * self.every

    def update(self, done: int, *, total: int | None = None, **status: float | str) -> None:
        if not self.enabled:
            return
        try:
            self._update(done, total, status)
        except (OSError, ValueError):  # a closed pipe or stream: stop showing, keep working
            self._silence()

    def _silence(self) -> None:
        self.enabled = False
        self._bar = None

    def _update(self, done: int, total: int | None, status: dict[str, float | str]) -> None:
        if total is not None and max(int(total), 1) != self.total:
            self._set_total(total)
            if self._bar is not None:
                self._bar.total = self.total
        done = min(int(done), self.total)
        if self._bar is not None:
            self._bar.update(done - self.done)
            if status:
                self._bar.set_postfix({k: _fmt(v) for k, v in status.items()}, refresh=False)
            self.done = done
            return
        self.done = done
        if done >= self._next_line or done == self.total:
            while self._next_line <= done:
                self._next_line += self.every
            print(self.line(**status), file=self.stream, flush=True)

    def line(self, **status: float | str) -> str:
        """The plain progress line: count, share, time so far and the estimated time left."""
        elapsed = time.perf_counter() - self._start
        done, total = self.done, self.total
        left = ""
        if 0 < done < total:
            left = f", about {duration(elapsed * (total - done) / done)} left"
        extra = " ".join(f"{k}={_fmt(v)}" for k, v in status.items())
        text = (
            f"{self.desc}: {count(done)}/{count(total)} {self.unit} ({100.0 * done / total:.0f}%)"
            f" {duration(elapsed)}{left} {extra}"
        )
        return text.rstrip()

    def close(self) -> None:
        if self._bar is not None:
            with contextlib.suppress(OSError, ValueError):
                self._bar.close()
            self._bar = None


def _fmt(v: float | str) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)
