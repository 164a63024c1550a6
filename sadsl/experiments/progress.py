"""Progress for long runs: a bar on a terminal (tqdm when installed), plain lines otherwise."""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["Progress"]


class Progress:
    """``update(done, **status)`` with an absolute count; ``close()`` at the end.

    On a terminal it draws a progress bar (tqdm if available); otherwise it prints one
    plain line every ``every`` units (default: a tenth of the total), so logs stay short.
    """

    def __init__(
        self,
        total: int,
        desc: str,
        *,
        unit: str = "ep",
        every: int | None = None,
        stream: TextIO | None = None,
        enabled: bool = True,
    ) -> None:
        self.total = max(int(total), 1)
        self.desc = desc
        self.unit = unit
        self.stream = stream if stream is not None else sys.stderr
        self.every = every if every else max(self.total // 10, 1)
        self.enabled = enabled
        self.done = 0
        self._next_line = self.every
        self._start = time.perf_counter()
        self._bar: Any = None
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            try:
                from tqdm import tqdm

                self._bar = tqdm(
                    total=self.total,
                    desc=desc,
                    unit=unit,
                    file=self.stream,
                    leave=True,
                    dynamic_ncols=True,
                )
            except ImportError:  # pragma: no cover - tqdm is in the rl extra
                self._bar = None

    def update(self, done: int, **status: float | str) -> None:
        if not self.enabled:
            return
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
            elapsed = time.perf_counter() - self._start
            extra = " ".join(f"{k}={_fmt(v)}" for k, v in status.items())
            pct = 100.0 * done / self.total
            line = (
                f"{self.desc}: {done}/{self.total} {self.unit} ({pct:.0f}%) {elapsed:.1f}s {extra}"
            )
            print(line.rstrip(), file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _fmt(v: float | str) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)
