"""Evaluating greedy policies: sampled rollouts (the paper's estimate) and the exact
acceptance probability on the known model; Wilson intervals (SEMANTICS.md 7.3).

The kernels are compiled with numba when it is installed and run as plain Python
otherwise (same code, same numbers, slower).  Ties between greedy actions are broken by
a pool of uniforms drawn per checkpoint: state row ``i`` reads ``pool[(i * MIX) % 4096]``
and takes the ``floor(u * n_ties)``-th maximising action.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..product import Product
from .jit import njit

__all__ = [
    "TIE_POOL",
    "Z95",
    "EvalTables",
    "eval_tables",
    "exact_acceptance",
    "greedy_action",
    "greedy_policy",
    "policy_q",
    "sampled_acceptance",
    "wilson",
]

Z95 = 1.959964
TIE_POOL = 4096  # tie-breaking uniforms per checkpoint, spread over states by hashing
_MIX = 2654435761  # odd: (state * _MIX) % TIE_POOL is a bijection on residues


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion.

    >>> [round(v, 4) for v in wilson(250, 500)]
    [0.4563, 0.5437]
    """
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def greedy_policy(q: NDArray[np.float64], pool: NDArray[np.float64]) -> NDArray[np.int64]:
    """argmax_a Q[i, a] per row; ties broken by ``pool[(i * MIX) % TIE_POOL]`` (the
    floor(u * n_ties)-th maximum), exactly as the evaluation kernels do on the fly."""
    best = q.max(axis=1)
    ties = q == best[:, None]
    counts = ties.sum(axis=1)
    u = pool[(np.arange(q.shape[0], dtype=np.int64) * _MIX) % TIE_POOL]
    j = np.minimum((u * counts).astype(np.int64), counts - 1)
    rank = np.cumsum(ties, axis=1) - 1
    chosen: NDArray[np.int64] = np.argmax(ties & (rank == j[:, None]), axis=1).astype(np.int64)
    return chosen


@njit
def greedy_action(Q: Any, qi: int, u: float) -> int:
    """argmax_a Q[qi, a], ties broken by ``u``: the floor(u * n_ties)-th maximising action."""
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
def _greedy(Q: Any, qi: int, pool: Any) -> int:
    return greedy_action(Q, qi, pool[(qi * 2654435761) % 4096])  # type: ignore[no-any-return]


@dataclass(frozen=True, eq=False)
class EvalTables:
    """The flat product tables the evaluation kernels read (indexed ``(x * A + a) * K + k``).

    ``stop[x]``: entering ``x`` ends a rollout without acceptance (the rejecting sink, from
    which acceptance is impossible, or a terminal state of the environment).
    """

    next_state: NDArray[np.int64]
    cum: NDArray[np.float64]
    probs: NDArray[np.float64]
    accept: NDArray[np.bool_]
    stop: NDArray[np.bool_]
    starts: NDArray[np.int64]
    start_probs: NDArray[np.float64]
    start_cum: NDArray[np.float64]
    horizon: int
    n_states: int
    n_actions: int
    n_outcomes: int


def start_cumulative(probs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cumulative start probabilities, 1.0 at the last start (inverse-CDF sampling)."""
    cum = np.cumsum(probs)
    cum[-1] = 1.0
    return cum


def eval_tables(product: Product) -> EvalTables:
    return EvalTables(
        np.ascontiguousarray(product.next_state.reshape(-1)),
        np.ascontiguousarray(product.cumulative.reshape(-1)),
        np.ascontiguousarray(product.probabilities.reshape(-1)),
        product.is_accepting,
        product.is_rejecting | product.fails(False),
        product.starts,
        product.start_probs,
        start_cumulative(product.start_probs),
        product.horizon,
        product.n_states,
        product.n_actions,
        product.n_outcomes,
    )


@njit
def _rollouts(
    NS: Any,
    CUM: Any,
    ACC: Any,
    STOP: Any,
    STARTS: Any,
    SCUM: Any,
    Q: Any,
    pool: Any,
    tis: bool,
    n_states: int,
    horizon: int,
    n_actions: int,
    n_outcomes: int,
    u: Any,
    us: Any,
) -> int:
    accepted = 0
    n_start = len(STARTS)
    for r in range(u.shape[0]):
        if n_start == 1:
            s = STARTS[0]
        else:
            j = 0
            while j < n_start - 1 and us[r] >= SCUM[j]:
                j += 1
            s = STARTS[j]
        for t in range(horizon):
            a = _greedy(Q, t * n_states + s if tis else s, pool)
            base = (s * n_actions + a) * n_outcomes
            v = u[r, t]
            k = 0
            while k < n_outcomes - 1 and v >= CUM[base + k]:
                k += 1
            s = NS[base + k]
            if ACC[s]:
                accepted += 1
                break
            if STOP[s]:
                break
    return accepted


@njit
def _exact(
    NS: Any,
    P: Any,
    ACC: Any,
    STOP: Any,
    STARTS: Any,
    PROBS0: Any,
    Q: Any,
    pool: Any,
    tis: bool,
    n_states: int,
    horizon: int,
    n_actions: int,
    n_outcomes: int,
) -> float:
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
        # A dense sweep in state order: the Q rows of step t are read contiguously.
        for s in range(n_states):
            m = cur[s]
            if m == 0.0:
                continue
            cur[s] = 0.0
            a = _greedy(Q, t * n_states + s if tis else s, pool)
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


def sampled_acceptance(
    tables: EvalTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64],
    u: NDArray[np.float64],
    time_in_state: bool = False,
    ustart: NDArray[np.float64] | None = None,
) -> int:
    """How many of ``len(u)`` rollouts of the greedy policy of ``q`` are accepted.

    ``u[r, t]`` picks the outcome of step t of rollout r, ``ustart[r]`` its start state
    (needed with several start states); ``pool`` breaks ties.
    """
    if ustart is None:
        if len(tables.starts) > 1:
            raise ValueError("several start states: pass ustart, one uniform per rollout")
        ustart = np.zeros(0)
    return int(
        _rollouts(
            tables.next_state,
            tables.cum,
            tables.accept,
            tables.stop,
            tables.starts,
            tables.start_cum,
            q,
            pool,
            time_in_state,
            tables.n_states,
            tables.horizon,
            tables.n_actions,
            tables.n_outcomes,
            np.ascontiguousarray(u),
            np.ascontiguousarray(ustart),
        )
    )


def exact_acceptance(
    tables: EvalTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64],
    time_in_state: bool = False,
) -> float:
    """The exact probability that the greedy policy's run is accepted within the horizon.

    Forward propagation of the state distribution over the product from the start
    distribution, absorbing the mass that enters acceptance (mass that stops is dropped:
    it can never be accepted).  Greedy actions are computed only where mass is.
    """
    return float(
        _exact(
            tables.next_state,
            tables.probs,
            tables.accept,
            tables.stop,
            tables.starts,
            tables.start_probs,
            q,
            pool,
            time_in_state,
            tables.n_states,
            tables.horizon,
            tables.n_actions,
            tables.n_outcomes,
        )
    )


def policy_q(policy: NDArray[np.int64], n_actions: int) -> NDArray[np.float64]:
    """A Q table whose greedy policy is exactly ``policy`` (for evaluating given policies)."""
    q = np.zeros((len(policy), n_actions))
    q[np.arange(len(policy)), policy] = 1.0
    return q
