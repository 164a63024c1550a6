"""Row helpers for flat Q tables (row ``x`` is ``Q[x * A : x * A + A]``), for both engines.

The numba engine calls these compiled functions over arrays, on the rare paths only (a
call between compiled functions with array arguments costs tens of nanoseconds); the
reference engine binds the same names to Python's list methods (:data:`LIST_HELPERS`).
"""

from __future__ import annotations

from typing import Any

from .jit import njit, reference

__all__ = [
    "LIST_HELPERS",
    "MASK_ACTIONS",
    "greedy_rank",
    "nth_bit",
    "row_argmax",
    "row_count",
    "row_index",
    "row_max",
    "tie_mask",
    "tied_action",
]

#: Rows of at most this many actions keep the set of their maximising actions as the bits
#: of one signed 64-bit integer (numba mixes unsigned and signed integers into floats).
MASK_ACTIONS = 63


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


@njit
def greedy_rank(c: int, first: int, u: float, n_actions: int) -> int:
    """The greedy action of a row whose maximum ``c`` actions attain, ``first`` the first
    of them, with the tie broken by the uniform ``u`` (the ``floor(u * c)``-th maximiser);
    ``-1 - j`` when that is the j-th maximiser of a partial tie (find it with
    :func:`tied_action`).  ``u * c`` rounds up to ``c`` for u = 1 - 2**-53: it is capped."""
    if c == 1:
        return first
    j = int(u * c)
    if j >= c:
        j = c - 1
    if c == n_actions:
        return j
    return -1 - j


@njit
def nth_bit(bits: int, first: int, j: int) -> int:
    """The position of the ``j``-th (from 0) set bit of ``bits``, searching from bit
    ``first`` (the lowest set bit, or 0)."""
    a = first
    bits >>= first
    while True:
        if bits & 1:
            if j == 0:
                return a
            j -= 1
        bits >>= 1
        a += 1


def _row_argmax(Q: Any, lo: int, n: int) -> int:
    """The first action of the row ``Q[lo : lo + n]`` whose value is the row's maximum."""
    best = 0
    m = Q[lo]
    for b in range(1, n):
        if Q[lo + b] > m:
            m = Q[lo + b]
            best = b
    return best


row_argmax = njit(_row_argmax)


def _tie_mask(Q: Any, m: float, lo: int, n_actions: int) -> int:
    """The bit mask of the actions whose value in the row at ``Q[lo : lo + n_actions]`` is
    its maximum ``m``."""
    bits = 0
    for a in range(n_actions):
        if Q[lo + a] == m:
            bits |= 1 << a
    return bits


tie_mask = njit(_tie_mask)


def _tied_action(Q: Any, m: float, first: int, lo: int, j: int, n_actions: int) -> int:
    """The ``j``-th (from 0) action of the row at ``Q[lo : lo + n_actions]`` whose value is
    the row's maximum ``m``; ``first`` is the first such action."""
    b = lo + first
    hi = lo + n_actions
    while j:
        b = row_index(Q, m, b + 1, hi)
        j -= 1
    return b - lo


tied_action = njit(_tied_action)

_LISTS: dict[str, Any] = {"row_count": list.count, "row_index": list.index, "row_max": max}

#: The helpers' list twins, for :func:`sadsl.rl.learners.jit.reference`.
LIST_HELPERS: dict[str, Any] = {
    **_LISTS,
    "greedy_rank": getattr(greedy_rank, "py_func", greedy_rank),
    "nth_bit": getattr(nth_bit, "py_func", nth_bit),
    "tie_mask": _tie_mask,
    "row_argmax": _row_argmax,
    "tied_action": reference(_tied_action, **_LISTS),
}
