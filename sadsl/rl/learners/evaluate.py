"""Evaluating greedy policies: sampled rollouts (the paper's estimate) and the exact
acceptance probability on the known model.

The rollouts kernel is written once over flat tables and run by the two engines like the
training kernel (:mod:`sadsl.rl.learners.jit`).  Ties between greedy actions in rollouts
are broken by a pool of uniforms drawn per checkpoint: row ``i`` reads
``pool[(i * MIX) % 4096]`` and takes the ``floor(u * n_ties)``-th maximising action, where
``i`` is the row's key ``t * n_states + x`` (``x`` without time).  The kernel writes
``(i * MIX) & 4095``: the product is never negative, so it is the same residue.  The
kernels compute the greedy action of each row they visit from the engines' exact row
caches (maximum, number of maximising actions, first maximiser, tie mask), reading the Q
row only to find a tied maximiser, so no checkpoint pays for rows its policy never
reaches.

The exact value draws nothing: :mod:`sadsl.rl.learners.exact` averages ties uniformly
(or takes the first maximiser, for learners that break ties so) and reuses its value
while the maximisers of the rows it read are unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .exact import KERNELS as EXACT_KERNELS
from .exact import REFERENCE as EXACT_REFERENCE
from .exact import uniform_mixture
from .jit import njit, reference
from .rows import LIST_HELPERS, MASK_ACTIONS, greedy_rank, nth_bit, tied_action
from .tables import ProductTables

__all__ = [
    "MIX",
    "TIE_POOL",
    "TRACE_LIMIT",
    "Evaluator",
    "exact_acceptance",
    "greedy_caches",
    "greedy_policy",
    "policy_q",
    "publish_in_place",
    "sampled_acceptance",
    "to_published",
    "to_storage",
]

TIE_POOL = 4096  # tie-breaking uniforms per checkpoint, spread over states by hashing
MIX = 2654435761  # odd: (state * MIX) % TIE_POOL is a bijection on residues
TRACE_LIMIT = 1 << 24  # rows an exact evaluation remembers for reuse, at most
_NONE = np.zeros(0, dtype=np.int64)  # no trace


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
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
    """``(flat Q, M, C, F, T)`` of a 2-D Q table, as the engines store it: each row's
    maximum, how many actions attain it, the first that does and the bit mask of those that
    do (empty for rows of more than :data:`MASK_ACTIONS` actions: the kernels then scan
    the Q row for a tied maximiser).  ``q`` is in the
    published row order (``t * n_states + x`` with time in the state: give ``n_states``);
    the engines store time-indexed rows state-major (``x * horizon + t``)."""
    if n_states is not None and q.shape[0] != n_states:
        q = to_storage(q, n_states)
    best = q.max(axis=1)
    ties = q == best[:, None]
    flat = np.ascontiguousarray(q, dtype=np.float64).reshape(-1)
    n_actions = q.shape[1]
    masks = np.zeros(0, dtype=np.int64)
    if n_actions <= MASK_ACTIONS:
        masks = (ties.astype(np.int64) << np.arange(n_actions, dtype=np.int64)).sum(axis=1)
    counts = ties.sum(axis=1).astype(np.int64)
    return flat, best, counts, np.argmax(ties, axis=1).astype(np.int64), masks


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


def _publish_in_place(Q: Any, n_states: int, n_times: int, n_actions: int, seen: Any) -> None:
    """Reorder the rows of the flat table ``Q`` from state-major ``x * T + t`` to the
    published ``t * n_states + x`` in place, cycle by cycle (``seen``: one zero per row)."""
    n_rows = n_states * n_times
    tmp = np.empty(n_actions)
    for start in range(n_rows):
        if seen[start]:
            continue
        for b in range(n_actions):
            tmp[b] = Q[start * n_actions + b]
        cur = start
        while True:
            seen[cur] = 1
            t, x = divmod(cur, n_states)  # the published row ``cur`` is stored at src
            src = x * n_times + t
            if src == start:
                break
            for b in range(n_actions):
                Q[cur * n_actions + b] = Q[src * n_actions + b]
            cur = src
        for b in range(n_actions):
            Q[cur * n_actions + b] = tmp[b]


_publish = njit(_publish_in_place)


def publish_in_place(q: NDArray[np.float64], n_states: int) -> NDArray[np.float64]:
    """:func:`to_published` without a copy: ``q`` (2-D, state-major rows) is reordered in
    place and returned; a time-indexed Q table of the sequential task is 45 MB."""
    n_times = q.shape[0] // n_states
    if n_times > 1:
        flat = q.reshape(-1)  # a view: q is C-contiguous
        _publish(flat, n_states, n_times, q.shape[1], np.zeros(q.shape[0], dtype=np.uint8))
    return q


def policy_q(policy: NDArray[np.int64], n_actions: int) -> NDArray[np.float64]:
    """A Q table whose greedy policy is exactly ``policy`` (for evaluating given policies)."""
    q = np.zeros((len(policy), n_actions))
    q[np.arange(len(policy)), policy] = 1.0
    return q


# -- the kernels (one source each, two engines) -------------------------------------------


def rollouts_kernel(
    model: Any, greedy: Any, pool: Any, sizes: Any, u: Any, ustart: Any, n_rollouts: int
) -> int:
    """Accepted rollouts of the greedy policy; ``u[r * horizon + t]`` picks the outcome of
    step t of rollout r and ``ustart[r]`` its start (several start states only).  ``model``
    and ``sizes`` are :meth:`ProductTables.arrays` and :meth:`ProductTables.sizes` (lists
    for the reference engine), ``greedy`` the engine's ``(Q, M, C, F, T)``."""
    NS, _P, CUM, ACC, STOP, _NEED, STARTS, _PROBS0, START_CUM = model
    Q, M, C, F, T = greedy
    tis, n_states, horizon, n_actions, n_outcomes = sizes
    masks = len(T) == len(C)  # the tie masks are kept (else: scan the Q row)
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
            qi = s * horizon + t if tis else s
            key = t * n_states + s if tis else s
            a = greedy_rank(C[qi], F[qi], pool[(key * 2654435761) & 4095], n_actions)
            if a < 0:  # a partial tie: the (-1 - a)-th maximiser
                if masks:
                    a = nth_bit(T[qi], F[qi], -1 - a)
                else:
                    a = tied_action(Q, M[qi], F[qi], qi * n_actions, -1 - a, n_actions)
            k = (s * n_actions + a) * n_outcomes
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


_KERNELS = (rollouts_kernel,)
_COMPILED: dict[str, Callable[..., Any]] = {k.__name__: njit(k) for k in _KERNELS}
_REFERENCE: dict[str, Callable[..., Any]] = {
    k.__name__: reference(k, **LIST_HELPERS) for k in _KERNELS
}


class Evaluator:
    """Exact and sampled evaluation of one run's greedy policies, checkpoint after checkpoint.

    ``engine`` is ``"numba"`` (arrays: the numba engine's Q, M, C, F, T) or ``"python"``
    (lists: the reference engine's).  :meth:`checkpoint` fixes a checkpoint's tables and
    the pool that breaks ties in the sampled rollouts; the kernels compute the greedy
    action of each row they visit.  :meth:`exact` is the exact estimator of
    :mod:`sadsl.rl.learners.exact` (``ties``: ``"uniform"``, the expected acceptance of the
    learner that breaks ties at random, or ``"first"``, the lowest maximiser); it reuses
    the previous value when no row the previous propagation read has changed its
    maximisers (``reused`` counts those checkpoints, ``full`` the others).
    """

    def __init__(
        self,
        tables: ProductTables,
        time_in_state: bool,
        engine: str = "numba",
        ties: str = "uniform",
    ) -> None:
        if ties not in ("uniform", "first"):
            raise ValueError(f"ties must be 'uniform' or 'first', not {ties!r}")
        self.tables = tables
        self.tis = bool(time_in_state)
        self.first = ties == "first"
        self.lists = engine == "python"
        self.kernels = _REFERENCE if self.lists else _COMPILED
        self.exact_kernels = EXACT_REFERENCE if self.lists else EXACT_KERNELS
        t = tables
        arrays = t.arrays()
        self._tables: tuple[Any, ...] = tuple(a.tolist() for a in arrays) if self.lists else arrays
        self._sizes = t.sizes(self.tis)
        uns, up, width = uniform_mixture(t.next_state, t.probs, t.n_actions, t.n_outcomes)
        if self.first:
            width = 0
        self._uniform: tuple[Any, ...] = (
            (uns.tolist(), up.tolist(), width) if self.lists else (uns, up, width)
        )
        n = t.n_states
        self._n_rows = n * (t.horizon if self.tis else 1)
        self._record = self._n_rows <= TRACE_LIMIT and (self.first or t.n_actions <= MASK_ACTIONS)
        if self.lists:
            self._scratch: tuple[Any, ...] = ([0.0] * n, [0.0] * n)
        else:
            self._scratch = (np.zeros(n), np.zeros(n))
        self._snap: Any = None  # per row: the key the last propagation read, or -1
        self._rows: Any = None  # the rows it read
        self._greedy: tuple[Any, ...] = ()  # the engine's (Q, M, C, F, T)
        self._pool: Any = None
        self._read = -1  # rows the last propagation read (-1: none, or not recorded)
        self._value = math.nan
        self.full = self.reused = 0

    def checkpoint(self, Q: Any, M: Any, C: Any, F: Any, T: Any, pool: Any) -> None:
        """Evaluate the greedy policy of the engine's current tables (``Q`` and its row
        caches) until the next checkpoint; ``pool`` breaks ties in sampled rollouts."""
        self._greedy, self._pool = (Q, M, C, F, T), pool

    def _trace(self, keys: Any) -> tuple[Any, Any]:
        """``SNAP`` and ``ROWS`` of :func:`~sadsl.rl.learners.exact.exact_kernel` (empty
        when no trace is kept), made at the first exact value (typed like the keys)."""
        if self._snap is None:
            if not self._record:
                self._snap, self._rows = ([], []) if self.lists else (_NONE, _NONE)
            elif self.lists:
                self._snap, self._rows = [-1] * self._n_rows, [0] * self._n_rows
            else:
                dtype = keys.dtype if len(keys) == self._n_rows else np.int64
                self._snap = np.full(self._n_rows, -1, dtype=dtype)
                self._rows = np.zeros(self._n_rows, dtype=np.int64)
        return self._snap, self._rows

    def exact(self) -> float:
        """The exact acceptance probability of the current greedy policy."""
        k = self.exact_kernels
        Q, M, C, F, T = self._greedy
        keys = F if self.first else T
        snap, rows = self._trace(keys)
        n_actions = self.tables.n_actions
        stream = not self.lists and (self.first or len(T) == len(C))
        if self._read >= 0 and not k["changed_kernel"](
            Q, M, F, T, keys, self.first, n_actions, snap, rows, self._read, stream
        ):
            self.reused += 1
            return self._value
        value, n_read = k["exact_kernel"](
            self._tables, *self._uniform, self._greedy, self.first, self._sizes,
            *self._scratch, snap, rows, max(self._read, 0),
        )  # fmt: skip
        self.full += 1
        # a probability: the sum of a few million products may round past 1 by an ulp or so
        self._value, self._read = min(float(value), 1.0), int(n_read)
        return self._value

    def sampled(self, u: NDArray[np.float64], ustart: Any) -> int:
        """How many of ``len(u)`` rollouts of the current greedy policy are accepted;
        ``u[r, t]`` picks the outcome of step t of rollout r, ``ustart[r]`` its start
        (several start states only)."""
        t = self.tables
        flat_u = u.reshape(-1).tolist() if self.lists else np.ascontiguousarray(u).reshape(-1)
        if ustart is None:
            if len(t.starts) > 1:
                raise ValueError("several start states: pass ustart, one uniform per rollout")
            ustart = [] if self.lists else np.zeros(0)
        elif self.lists:
            ustart = list(ustart)
        rollouts = self.kernels["rollouts_kernel"]
        sizes, n = self._sizes, len(u)
        return int(rollouts(self._tables, self._greedy, self._pool, sizes, flat_u, ustart, n))


def exact_acceptance(
    tables: ProductTables,
    q: NDArray[np.float64],
    pool: NDArray[np.float64] | None = None,
    time_in_state: bool = False,
    ties: str = "uniform",
) -> float:
    """The exact acceptance probability of the greedy policy of a 2-D Q table, ties
    averaged uniformly (``ties="first"``: broken to the lowest action); ``pool`` is not
    read (the estimator draws nothing), it is kept for the callers that pass one."""
    ev = Evaluator(tables, time_in_state, ties=ties)
    pool = np.zeros(TIE_POOL) if pool is None else pool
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
