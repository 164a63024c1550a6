"""The exact estimator: the acceptance probability of the greedy policy, ties included,
with no random draw, and its exact reuse between checkpoints (issue 24).

A greedy learner that breaks ties at random takes each of the ``k`` maximising actions of
a row with probability ``1/k``; its expected acceptance is computed exactly by sending
``m / k`` of a row's mass ``m`` through each of them (``ties = "uniform"``).  A learner
that breaks ties to the lowest action index (``ties = "first"``, the authors') is
evaluated under that rule: all the mass takes the first maximiser.  Rows without a tie
send their whole mass through their one maximiser in both, so a Q table without ties on
the rows its policy reaches gets the value of the previous (pool-based) estimator to the
bit (the same products summed in the same order).

Mass is propagated forward from the start distribution over the states that hold mass,
in state order and, within a row, in action order (the sums are those of a dense sweep:
:func:`sadsl.rl.learners.dense.dense_exact_acceptance`), dropping mass that can no longer
be accepted within the horizon.  The value depends on the Q table only through the
maximiser sets (``first``: the first maximiser) of the rows the propagation reads, so the
propagation records each row it reads with that key (``SNAP[row]``; ``-1`` for the rows
it did not read), and the next checkpoint reuses the value when no recorded key has
changed: the propagation would repeat itself exactly.  The numba engine keeps the
maximiser sets as bit masks (``T``), so the check is one pass over two small arrays;
elsewhere the keys of the recorded rows are recomputed from the Q rows.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .jit import njit, reference
from .rows import LIST_HELPERS, MASK_ACTIONS, tie_mask

__all__ = [
    "KERNELS",
    "MASK_ACTIONS",
    "REFERENCE",
    "changed_kernel",
    "exact_kernel",
    "uniform_mixture",
]


def exact_kernel(
    model: Any,
    UNS: Any,
    UP: Any,
    n_uniform: int,
    greedy: Any,
    first: bool,
    sizes: Any,
    cur: Any,
    nxt: Any,
    SNAP: Any,
    ROWS: Any,
    n_prev: int,
) -> tuple[float, int]:
    """The probability that the greedy policy's run is accepted within the horizon, ties
    averaged uniformly (``first``: broken to the lowest maximiser), and how many rows it
    read (-1 when it records none: ``SNAP`` is empty).

    ``NEED[x]`` is -1 where entering ``x`` accepts, else the fewest steps from ``x`` to
    acceptance under any policy; mass is never sent where acceptance needs more steps than
    remain.  A row where every action ties (an untrained row) sends its mass through the
    uniform mixture of its state's actions, merged per successor: ``UNS[x * n_uniform + j]``
    with probability ``UP[...]`` (see :func:`uniform_mixture`; ``n_uniform`` 0: none).
    The first ``n_prev`` rows of ``ROWS`` (the previous call's) are cleared from ``SNAP``
    (back to -1), then every row read is appended to ``ROWS`` and its key written
    to ``SNAP``: the first maximiser (``first``) or the mask of the maximisers.  ``cur``
    and ``nxt`` hold zeros on entry and are left so.
    """
    NS, P, _CUM, _ACC, _STOP, NEED, STARTS, PROBS0, _START_CUM = model
    Q, M, C, F, T = greedy
    tis, n_states, horizon, n_actions, n_outcomes = sizes
    masks = len(T) == len(C)  # the tie masks are kept (else: compare with the row maximum)
    record = len(SNAP) > 0
    for i in range(n_prev):
        SNAP[ROWS[i]] = -1
    n_rows = 0
    lo = n_states
    hi = -1
    for j in range(len(STARTS)):
        s = STARTS[j]
        cur[s] += PROBS0[j]
        if s < lo:
            lo = s
        if s > hi:
            hi = s
    accepted = 0.0
    for t in range(horizon):
        if hi < lo:
            break
        left = horizon - t - 1  # steps that remain after this one
        lo2 = n_states
        hi2 = -1
        for s in range(lo, hi + 1):
            m = cur[s]
            if m == 0.0:
                continue
            cur[s] = 0.0
            qi = s * horizon + t if tis else s
            a = F[qi]
            c = C[qi]
            if first or c == 1:
                c = 1
                w = m
            else:
                w = m / c
            if record and SNAP[qi] == -1:
                if first:
                    SNAP[qi] = a
                elif masks:
                    SNAP[qi] = T[qi]
                else:
                    SNAP[qi] = tie_mask(Q, M[qi], qi * n_actions, n_actions)
                ROWS[n_rows] = qi
                n_rows += 1
            if c > 1 and c == n_actions and n_uniform > 0:  # all tie: the merged mixture
                c = 0
                for k in range(s * n_uniform, s * n_uniform + n_uniform):
                    p = UP[k]
                    if p == 0.0:
                        continue
                    s2 = UNS[k]
                    need = NEED[s2]
                    if need < 0:
                        accepted += m * p
                    elif need <= left:
                        nxt[s2] += m * p
                        if s2 < lo2:
                            lo2 = s2
                        if s2 > hi2:
                            hi2 = s2
            mq = M[qi]
            lo_q = qi * n_actions
            done = 0
            while done < c:
                if a > F[qi]:  # the next maximiser after the previous one
                    if masks:
                        while not (T[qi] >> a) & 1:
                            a += 1
                    else:
                        while Q[lo_q + a] != mq:
                            a += 1
                base = (s * n_actions + a) * n_outcomes
                for k in range(base, base + n_outcomes):
                    p = P[k]
                    if p == 0.0:
                        continue
                    s2 = NS[k]
                    need = NEED[s2]
                    if need < 0:
                        accepted += w * p
                    elif need <= left:
                        nxt[s2] += w * p
                        if s2 < lo2:
                            lo2 = s2
                        if s2 > hi2:
                            hi2 = s2
                done += 1
                a += 1
        cur, nxt = nxt, cur
        lo, hi = lo2, hi2
    for s in range(lo, hi + 1):  # mass left at the horizon
        cur[s] = 0.0
    return accepted, (n_rows if record else -1)


def changed_kernel(
    Q: Any,
    M: Any,
    F: Any,
    T: Any,
    KEYS: Any,
    first: bool,
    n_actions: int,
    SNAP: Any,
    ROWS: Any,
    n_rows: int,
    stream: bool,
) -> bool:
    """Whether a row the last propagation read has another key now (see
    :func:`exact_kernel`).  ``stream``: compare ``KEYS`` (``F`` with ``first``, else the
    masks ``T``) with ``SNAP`` over all rows in one pass (arrays: fast and cache-friendly);
    else recompute the keys of the ``n_rows`` recorded rows."""
    if stream:
        for i in range(len(SNAP)):
            v = SNAP[i]
            if v != -1 and KEYS[i] != v:
                return True
        return False
    masks = len(T) == len(F)
    for i in range(n_rows):
        qi = ROWS[i]
        if first:
            key = F[qi]
        elif masks:
            key = T[qi]
        else:
            key = tie_mask(Q, M[qi], qi * n_actions, n_actions)
        if key != SNAP[qi]:
            return True
    return False


def uniform_mixture(
    next_state: NDArray[np.int64], probs: NDArray[np.float64], n_actions: int, n_outcomes: int
) -> tuple[NDArray[np.int64], NDArray[np.float64], int]:
    """Per state, the successors of the uniformly random action merged (ascending), with
    their probabilities ``sum over (a, k) reaching them of P[x, a, k] / n_actions``
    (summed in (a, k) order), padded with probability 0: ``(UNS, UP, width)`` flat."""
    n = len(next_state) // (n_actions * n_outcomes)
    ns = next_state.reshape(n, n_actions * n_outcomes)
    pr = probs.reshape(n, n_actions * n_outcomes) / n_actions
    rows: list[tuple[list[int], list[float]]] = []
    for x in range(n):
        merged: dict[int, float] = {}
        for s2, p in zip(ns[x].tolist(), pr[x].tolist(), strict=True):
            if p != 0.0:
                merged[s2] = merged.get(s2, 0.0) + p
        keys = sorted(merged)
        rows.append((keys, [merged[k] for k in keys]))
    width = max((len(k) for k, _ in rows), default=0)
    uns = np.zeros((n, max(width, 1)), dtype=np.int64)
    up = np.zeros((n, max(width, 1)))
    for x, (keys, ps) in enumerate(rows):
        uns[x, : len(keys)] = keys
        up[x, : len(ps)] = ps
    return uns.reshape(-1), up.reshape(-1), max(width, 1)


_KERNELS = (exact_kernel, changed_kernel)
#: The kernels compiled by numba (over arrays), and their list twins (the same bytecode).
KERNELS: dict[str, Callable[..., Any]] = {k.__name__: njit(k) for k in _KERNELS}
REFERENCE: dict[str, Callable[..., Any]] = {
    k.__name__: reference(k, **LIST_HELPERS) for k in _KERNELS
}
