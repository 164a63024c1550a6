"""Row helpers for flat Q tables (row ``x`` is ``Q[x * A : x * A + A]``), for both engines.

The numba engine calls these compiled functions over arrays, on the rare paths only (a
call between compiled functions with array arguments costs tens of nanoseconds); the
reference engine binds the same names to Python's list methods (:data:`LIST_HELPERS`).
"""

from __future__ import annotations

from typing import Any

from .jit import njit

__all__ = ["LIST_HELPERS", "row_count", "row_index", "row_max"]


@njit
def row_count(row: Any, m: float) -> int:
    """How many entries of ``row`` equal ``m`` (``list.count`` for arrays)."""
    c = 0
    for v in row:
        if v == m:
            c += 1
    return c


@njit
def row_index(q: Any, m: float, lo: int, hi: int) -> int:
    """The first index in ``[lo, hi)`` holding ``m`` (``list.index`` for arrays)."""
    for b in range(lo, hi):
        if q[b] == m:
            return b
    return -1


@njit
def row_max(row: Any) -> float:
    """``max(row)`` for arrays."""
    m = row[0]
    for b in range(1, len(row)):
        if row[b] > m:
            m = row[b]
    return m  # type: ignore[no-any-return]


#: The helpers' list twins, for :func:`sadsl.rl.learners.jit.reference`.
LIST_HELPERS: dict[str, Any] = {"row_count": list.count, "row_index": list.index, "row_max": max}
