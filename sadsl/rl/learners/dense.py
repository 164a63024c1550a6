"""The dense exact evaluator: a sweep over every product state at every step.

This is how sadsl evaluated greedy policies before :mod:`sadsl.rl.learners.evaluate`
learned to propagate only the mass the policy reaches; it is kept as an oracle (the tests
compare the two on every task) and as the baseline of ``sadsl bench``.  Ties are broken
by the same pool as the evaluation kernels.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .jit import njit
from .tables import ProductTables

__all__ = ["dense_exact_acceptance"]


@njit
def _greedy_row(Q: Any, qi: int, u: float) -> int:
    n = Q.shape[1]
    m = Q[qi, 0]
    c = 1
    for b in range(1, n):
        v = Q[qi, b]
        if v > m:
            m = v
            c = 1
        elif v == m:
            c += 1
    j = int(u * c) if c > 1 else 0
    if j >= c:
        j = c - 1
    for b in range(n):
        if Q[qi, b] == m:
            if j == 0:
                return b
            j -= 1
    return 0


@njit
def _dense(model: Any, Q: Any, pool: Any, sizes: Any) -> float:
    NS, P, _CUM, ACC, STOP, _NEED, STARTS, PROBS0, _START_CUM = model
    tis, n_states, horizon, n_actions, n_outcomes = sizes
    cur = np.zeros(n_states)
    nxt = np.zeros(n_states)
    for j in range(len(STARTS)):
        cur[STARTS[j]] += PROBS0[j]
    accepted = 0.0
    live = 1.0
    for t in range(horizon):
        if live == 0.0:
            break
        live = 0.0
        for s in range(n_states):
            m = cur[s]
            if m == 0.0:
                continue
            cur[s] = 0.0
            qi = t * n_states + s if tis else s
            a = _greedy_row(Q, qi, pool[(qi * 2654435761) % 4096])
            base = (s * n_actions + a) * n_outcomes
            for k in range(n_outcomes):
                p = P[base + k]
                if p == 0.0:
                    continue
                s2 = NS[base + k]
                if ACC[s2]:
                    accepted += m * p
                elif not STOP[s2]:
                    nxt[s2] += m * p
                    live += m * p
        cur, nxt = nxt, cur
    return accepted


def dense_exact_acceptance(
    tables: ProductTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64],
    time_in_state: bool = False,
) -> float:
    """The exact acceptance probability of the greedy policy of a 2-D Q table, by a dense
    sweep (the previous evaluator)."""
    q = np.ascontiguousarray(q)
    return float(_dense(tables.arrays(), q, pool, tables.sizes(time_in_state)))
