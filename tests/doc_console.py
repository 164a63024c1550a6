"""Expected console output as written in the docs, and how it is compared with real output.

In a ```console block each ``$ command`` line is followed by what the command prints
(stdout and stderr, interleaved as on a terminal).  The comparison is exact, line by
line, except that:

* ``…`` (one character, U+2026) inside a line stands for any text within that line:
  write it for what varies between runs (timings, throughput, the engine in use);
* a line holding only ``…`` stands for any number of lines (also none): write it where
  a long output is cut short on purpose;
* blank lines and trailing spaces are not compared;
* paths under ``/tmp/`` in a command are redirected to a fresh folder per block, and
  that folder is shown as ``/tmp`` in the output.
"""

from __future__ import annotations

import functools
import re

__all__ = ["ELLIPSIS", "mismatch", "normalise"]

ELLIPSIS = "\u2026"


def normalise(text: str) -> list[str]:
    """The lines that are compared: no trailing spaces, no blank lines."""
    return [line.rstrip() for line in text.splitlines() if line.strip()]


@functools.lru_cache(maxsize=4096)
def _pattern(line: str) -> re.Pattern[str]:
    return re.compile(".*?".join(re.escape(part) for part in line.split(ELLIPSIS)))


def mismatch(expected: list[str], actual: list[str]) -> str | None:
    """None when ``actual`` matches the ``expected`` lines, else what went wrong."""

    @functools.cache
    def ok(i: int, j: int) -> bool:
        if i == len(expected):
            return j == len(actual)
        if expected[i] == ELLIPSIS:
            return any(ok(i + 1, k) for k in range(j, len(actual) + 1))
        return (
            j < len(actual)
            and bool(_pattern(expected[i]).fullmatch(actual[j]))
            and ok(i + 1, j + 1)
        )

    if ok(0, 0):
        return None
    # Report the first expected line that cannot be matched in order.
    j = 0
    for i, want in enumerate(expected):
        if want == ELLIPSIS:
            continue
        k = next((k for k in range(j, len(actual)) if _pattern(want).fullmatch(actual[k])), None)
        if k is None:
            got = actual[j] if j < len(actual) else "<end of output>"
            return f"expected line {i + 1} {want!r}, got {got!r}"
        j = k + 1
    return "the output has lines the docs do not show (end the block with '…' to allow more)"
