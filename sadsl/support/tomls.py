"""TOML text to data, with nesting too deep for ``tomllib`` reported as a decode error.

``tomllib`` recurses once per nested array or inline table, so a file nested a few
thousand deep ends in a ``RecursionError``; :func:`loads` raises the
``tomllib.TOMLDecodeError`` every caller already reports (with its position) instead.

>>> loads("a = [[1]]")
{'a': [[1]]}
>>> try:
...     loads("a = " + "[" * 5000 + "]" * 5000)
... except tomllib.TOMLDecodeError as exc:
...     print(exc)
arrays and inline tables nested more than 100 deep (at line 1, column 105)
"""

from __future__ import annotations

import tomllib
from typing import Any

__all__ = ["MAX_TOML_DEPTH", "loads"]

#: The deepest nesting of arrays and inline tables a TOML value may have.
MAX_TOML_DEPTH = 100


def _too_deep(text: str) -> tuple[int, int] | None:
    """(line, column) of the first bracket nested deeper than MAX_TOML_DEPTH (strings and
    comments skipped), or None."""
    depth, line, col, quote, comment = 0, 1, 0, "", False
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        col += 1
        if ch == "\n":
            line, col, comment = line + 1, 0, False
            if quote in ('"', "'"):
                quote = ""
        elif comment:
            pass
        elif quote:
            if quote == '"' and ch == "\\":
                i, col = i + 1, col + 1
            elif text.startswith(quote, i):
                i, col, quote = i + len(quote) - 1, col + len(quote) - 1, ""
        elif ch == "#":
            comment = True
        elif ch in "\"'":
            quote = ch * 3 if text.startswith(ch * 3, i) else ch
            i, col = i + len(quote) - 1, col + len(quote) - 1
        elif ch in "[{":
            depth += 1
            if depth > MAX_TOML_DEPTH:
                return line, col
        elif ch in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return None


def loads(text: str) -> dict[str, Any]:
    """``tomllib.loads(text)``; nesting deeper than :data:`MAX_TOML_DEPTH` raises
    ``tomllib.TOMLDecodeError`` with its line and column."""
    where = _too_deep(text) if text.count("[") + text.count("{") > MAX_TOML_DEPTH else None
    if where is not None:
        raise tomllib.TOMLDecodeError(
            f"arrays and inline tables nested more than {MAX_TOML_DEPTH} deep "
            f"(at line {where[0]}, column {where[1]})"
        )
    try:
        return tomllib.loads(text)
    except RecursionError:  # pragma: no cover - the scan above finds it first
        raise tomllib.TOMLDecodeError("nested too deeply") from None
