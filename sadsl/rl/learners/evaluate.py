"""Evaluating greedy policies: sampled rollouts (the paper's estimate) and the exact
acceptance probability on the known model; Wilson intervals (SEMANTICS.md 7.3).

Both kernels are written once over flat tables and run by the two engines like the
training kernel (:mod:`sadsl.rl.learners.jit`).  Ties between greedy actions are broken
by a pool of uniforms drawn per checkpoint: row ``i`` reads ``pool[(i * MIX) % 4096]`` and
takes the ``floor(u * n_ties)``-th maximising action.

At each checkpoint the greedy policy is computed once for every row from the engines'
exact row caches (:meth:`Evaluator.checkpoint`); the rollouts and the exact evaluation
read it.  Exact evaluation propagates probability mass forward from the start
distribution, only over the states that hold mass, in state order (so the sums are those
of a dense sweep, to the last bit), drops mass that can no longer be accepted within the
horizon, and stops once no mass is left.  It records the rows it read; at the next
checkpoint, if the policy takes the same actions there, the propagation would repeat
itself exactly, so its value is reused.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .jit import njit, reference
from .rows import LIST_HELPERS
from .tables import ProductTables

__all__ = [
    "MIX",
    "TIE_POOL",
    "TRACE_LIMIT",
    "Z95",
    "Evaluator",
    "exact_acceptance",
    "greedy_caches",
    "greedy_policy",
    "policy_q",
    "sampled_acceptance",
    "to_published",
    "to_storage",
    "wilson",
]

Z95 = 1.959964
TIE_POOL = 4096  # tie-breaking uniforms per checkpoint, spread over states by hashing
MIX = 2654435761  # odd: (state * MIX) % TIE_POOL is a bijection on residues
TRACE_LIMIT = 1 << 24  # (state, action) pairs an evaluation remembers for reuse, at most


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
    floor(u * n_ties)-th maximum), exactly as the evaluation kernels do."""
    best = q.max(axis=1)
    ties = q == best[:, None]
    counts = ties.sum(axis=1)
    u = pool[(np.arange(q.shape[0], dtype=np.int64) * MIX) % TIE_POOL]
    j = np.minimum((u * counts).astype(np.int64), counts - 1)
    rank = np.cumsum(ties, axis=1) - 1
    chosen: NDArray[np.int64] = np.argmax(ties & (rank == j[:, None]), axis=1).astype(np.int64)
    return chosen


def greedy_caches(
    q: NDArray[np.float64], n_states: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """``(flat Q, M, C, F)`` of a 2-D Q table, as the engines store it: each row's maximum,
    how many actions attain it and the first that does.  ``q`` is in the published row
    order (``t * n_states + x`` with time in the state: give ``n_states``); the engines
    store time-indexed rows state-major (``x * horizon + t``)."""
    if n_states is not None and q.shape[0] != n_states:
        q = to_storage(q, n_states)
    best = q.max(axis=1)
    ties = q == best[:, None]
    flat = np.ascontiguousarray(q, dtype=np.float64).reshape(-1)
    return flat, best, ties.sum(axis=1).astype(np.int64), np.argmax(ties, axis=1).astype(np.int64)


def to_storage(q: NDArray[Any], n_states: int) -> NDArray[Any]:
    """Time-major rows ``t * n_states + x`` to the engines' state-major ``x * T + t``."""
    n_times = q.shape[0] // n_states
    return np.ascontiguousarray(
        q.reshape(n_times, n_states, -1).transpose(1, 0, 2).reshape(q.shape[0], -1)
    )


def to_published(q: NDArray[Any], n_states: int) -> NDArray[Any]:
    """The engines' state-major rows ``x * T + t`` to the published ``t * n_states + x``."""
    n_times = q.shape[0] // n_states
    return np.ascontiguousarray(
        q.reshape(n_states, n_times, -1).transpose(1, 0, 2).reshape(q.shape[0], -1)
    )


def policy_q(policy: NDArray[np.int64], n_actions: int) -> NDArray[np.float64]:
    """A Q table whose greedy policy is exactly ``policy`` (for evaluating given policies)."""
    q = np.zeros((len(policy), n_actions))
    q[np.arange(len(policy)), policy] = 1.0
    return q


# -- the kernels (one source each, two engines) -------------------------------------------


def policy_kernel(
    Q: Any,
    M: Any,
    C: Any,
    F: Any,
    pool: Any,
    n_states: int,
    n_times: int,
    n_actions: int,
    out: Any,
) -> None:
    """``out[r]``: the greedy action of row r, from the engines' exact row caches (the
    maximum ``M``, how many actions attain it ``C``, the first that does ``F``); ties are
    broken by ``pool[(key * MIX) % 4096]`` for the row's key ``t * n_states + x`` (rows are
    stored state-major, ``r = x * n_times + t``; ``n_times`` is 1 without time)."""
    for qi in range(n_states * n_times):
        c = C[qi]
        if c == 1:
            out[qi] = F[qi]
            continue
        x, t = divmod(qi, n_times)
        key = t * n_states + x
        j = int(pool[(key * 2654435761) & 4095] * c)  # key * MIX >= 0: the same as % 4096
        if j >= c:
            j = c - 1
        if c == n_actions:
            out[qi] = j
            continue
        lo = qi * n_actions
        m = M[qi]
        b = lo + F[qi]
        while j:
            b += 1
            if Q[b] == m:
                j -= 1
        out[qi] = b - lo


def rollouts_kernel(
    NS: Any,
    CUM: Any,
    ACC: Any,
    STOP: Any,
    STARTS: Any,
    START_CUM: Any,
    POLICY: Any,
    tis: bool,
    n_states: int,
    horizon: int,
    n_actions: int,
    n_outcomes: int,
    u: Any,
    ustart: Any,
    n_rollouts: int,
) -> int:
    """Accepted rollouts of ``POLICY``; ``u[r * horizon + t]`` picks the outcome of step t
    of rollout r and ``ustart[r]`` its start (several start states only)."""
    accepted = 0
    single_start = len(STARTS) == 1
    for r in range(n_rollouts):
        if single_start:
            s = STARTS[0]
        else:
            j = 0
            while ustart[r] >= START_CUM[j]:
                j += 1
            s = STARTS[j]
        ur = r * horizon
        for t in range(horizon):
            k = (s * n_actions + POLICY[s * horizon + t if tis else s]) * n_outcomes
            v = u[ur + t]
            while v >= CUM[k]:
                k += 1
            s = NS[k]
            if ACC[s]:
                accepted += 1
                break
            if STOP[s]:
                break
    return accepted


def exact_kernel(
    NS: Any,
    P: Any,
    END: Any,
    STEPS: Any,
    STARTS: Any,
    PROBS0: Any,
    POLICY: Any,
    tis: bool,
    n_states: int,
    horizon: int,
    n_actions: int,
    n_outcomes: int,
    cur: Any,
    nxt: Any,
    rows: Any,
) -> tuple[float, int]:
    """The probability that ``POLICY``'s run is accepted within the horizon, and how many
    rows it read, recorded in ``rows`` (-1: more than ``rows`` holds).

    A sweep over the states that hold mass, in state order, step after step (the sums are
    those of a dense sweep, to the last bit).  ``END[x]`` is 1 where entering ``x`` accepts
    and 2 where the run stops; mass is never sent to a state ``x`` from which acceptance
    needs more steps (``STEPS[x]``, under any policy) than remain: it could never be
    accepted, and neither could anything it flows into, so no sum changes.  ``cur`` and
    ``nxt`` hold zeros on entry and are left so.
    """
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
    n = 0
    capacity = len(rows)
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
            if 0 <= n < capacity:
                rows[n] = qi
                n += 1
            else:
                n = -1
            base = (s * n_actions + POLICY[qi]) * n_outcomes
            for k in range(base, base + n_outcomes):
                p = P[k]
                if p == 0.0:
                    continue
                s2 = NS[k]
                end = END[s2]
                if end == 1:
                    accepted += m * p
                elif end == 0 and STEPS[s2] <= left:
                    nxt[s2] += m * p
                    if s2 < lo2:
                        lo2 = s2
                    if s2 > hi2:
                        hi2 = s2
        cur, nxt = nxt, cur
        lo, hi = lo2, hi2
    for s in range(lo, hi + 1):  # mass left at the horizon
        cur[s] = 0.0
    return accepted, n


def same_actions_kernel(POLICY: Any, OLD: Any, rows: Any, n: int) -> bool:
    """Whether ``POLICY`` takes the action ``OLD`` took in every row of ``rows[:n]``."""
    for i in range(n):
        qi = rows[i]
        if POLICY[qi] != OLD[qi]:
            return False
    return True


_KERNELS = (policy_kernel, rollouts_kernel, exact_kernel, same_actions_kernel)
_COMPILED: dict[str, Callable[..., Any]] = {k.__name__: njit(k) for k in _KERNELS}
_REFERENCE: dict[str, Callable[..., Any]] = {
    k.__name__: reference(k, **LIST_HELPERS) for k in _KERNELS
}


class Evaluator:
    """Exact and sampled evaluation of one run's greedy policies, checkpoint after checkpoint.

    ``engine`` is ``"numba"`` (arrays: the numba engine's Q, M, C, F) or ``"python"``
    (lists: the reference engine's).  :meth:`checkpoint` computes a checkpoint's greedy
    policy; :meth:`exact` reuses the previous exact value when the policy takes the same
    actions in every row the previous propagation read (``reused`` counts those
    checkpoints, ``full`` the others).
    """

    def __init__(self, tables: ProductTables, time_in_state: bool, engine: str = "numba") -> None:
        self.tables = tables
        self.tis = bool(time_in_state)
        self.lists = engine == "python"
        self.kernels = _REFERENCE if self.lists else _COMPILED
        t = tables
        arrays: tuple[NDArray[Any], ...] = (
            t.next_state, t.probs, t.cum, t.accept, t.stop, t.outcome, t.steps_to_accept,
            t.starts, t.start_probs, t.start_cum,
        )  # fmt: skip
        self._tables: tuple[Any, ...] = tuple(a.tolist() for a in arrays) if self.lists else arrays
        n = t.n_states
        self.n_rows = n * (t.horizon if self.tis else 1)
        capacity = min(n * t.horizon, TRACE_LIMIT)
        small = np.int8 if t.n_actions < 2**7 else (np.int16 if t.n_actions < 2**15 else np.int32)
        if self.lists:
            self._scratch: tuple[Any, ...] = ([0.0] * n, [0.0] * n)
            self._rows: Any = [0] * capacity
            self._policies: list[Any] = [[0] * self.n_rows, [0] * self.n_rows]
        else:
            self._scratch = (np.zeros(n), np.zeros(n))
            self._rows = np.zeros(capacity, dtype=np.int64)
            self._policies = [np.zeros(self.n_rows, dtype=small) for _ in range(2)]
        self._n_rows_read = -1  # rows the last full propagation read (-1: not recorded)
        self._value = math.nan
        self.full = self.reused = 0

    @property
    def policy(self) -> Any:
        """The greedy policy of the current checkpoint, one action per row."""
        return self._policies[0]

    def checkpoint(self, Q: Any, M: Any, C: Any, F: Any, pool: Any) -> None:
        """Compute the greedy policy of the engine's current tables (``Q`` and its row
        caches), ties broken by this checkpoint's ``pool``."""
        self._policies.reverse()  # keep the previous checkpoint's for the comparison
        t = self.tables
        times = t.horizon if self.tis else 1
        self.kernels["policy_kernel"](Q, M, C, F, pool, t.n_states, times, t.n_actions, self.policy)

    def exact(self) -> float:
        """The exact acceptance probability of the current greedy policy."""
        t, k = self.tables, self.kernels
        new, old = self._policies
        n_read = self._n_rows_read
        if n_read >= 0 and k["same_actions_kernel"](new, old, self._rows, n_read):
            self.reused += 1
            return self._value
        ns, probs, _cum, _acc, _stop, end, steps, starts, probs0, _scum = self._tables
        sizes = (t.n_states, t.horizon, t.n_actions, t.n_outcomes)
        flags = (ns, probs, end, steps, starts, probs0)
        value, n_read = k["exact_kernel"](*flags, new, self.tis, *sizes, *self._scratch, self._rows)
        self.full += 1
        self._value, self._n_rows_read = float(value), int(n_read)
        return self._value

    def sampled(self, u: NDArray[np.float64], ustart: Any) -> int:
        """How many of ``len(u)`` rollouts of the current greedy policy are accepted;
        ``u[r, t]`` picks the outcome of step t of rollout r, ``ustart[r]`` its start
        (several start states only)."""
        t = self.tables
        ns, _probs, cum, acc, stop, _end, _steps, starts, _probs0, scum = self._tables
        flat_u = u.reshape(-1).tolist() if self.lists else np.ascontiguousarray(u).reshape(-1)
        if ustart is None:
            if len(t.starts) > 1:
                raise ValueError("several start states: pass ustart, one uniform per rollout")
            ustart = [] if self.lists else np.zeros(0)
        elif self.lists:
            ustart = list(ustart)
        sizes = (t.n_states, t.horizon, t.n_actions, t.n_outcomes)
        rollouts = self.kernels["rollouts_kernel"]
        tables = (ns, cum, acc, stop, starts, scum)
        return int(rollouts(*tables, self.policy, self.tis, *sizes, flat_u, ustart, len(u)))


def exact_acceptance(
    tables: ProductTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64],
    time_in_state: bool = False,
) -> float:
    """The exact acceptance probability of the greedy policy of a 2-D Q table."""
    ev = Evaluator(tables, time_in_state)
    ev.checkpoint(*greedy_caches(q, tables.n_states), pool)
    return ev.exact()


def sampled_acceptance(
    tables: ProductTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64],
    u: NDArray[np.float64],
    time_in_state: bool = False,
    ustart: NDArray[np.float64] | None = None,
) -> int:
    """How many of ``len(u)`` rollouts of the greedy policy of a 2-D Q table are accepted;
    ``u[r, t]`` picks the outcome of step t of rollout r, ``ustart[r]`` its start state
    (needed with several start states); ``pool`` breaks ties."""
    ev = Evaluator(tables, time_in_state)
    ev.checkpoint(*greedy_caches(q, tables.n_states), pool)
    return ev.sampled(u, ustart)
