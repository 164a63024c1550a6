"""The exact value of any policy on the product tables: acceptance and expected returns.

A policy is a table of action distributions ``pi[t, x, a]`` over the time ``t`` and the
product state ``x`` (``T = 1`` for a policy that does not see the time), or of actions
``pi[t, x]``.  One backward dynamic program over the flat tables
(:mod:`sadsl.rl.learners.tables`), vectorised over every state, gives (SEMANTICS.md 7.3)::

    V_H(x) = 0
    V_t(x) = sum_a pi_t(a | x) sum_k p(x, a, k) * ( 1                   if x' accepts,
                                                    0                   if the run ends at x'
                                                                        or t + 1 = H,
                                                    V_{t+1}(x')         otherwise )

with ``x' = next_state(x, a, k)``; the acceptance probability within the horizon is
``sum_x0 p0(x0) V_0(x0)``.  With a reward (:class:`Rewards`), the same recursion gives the
expected discounted return ``G_t(x) = E[r + gamma' G_{t+1}(x')]`` of the shaped reward
``r = R + c (P(x) - gamma P')`` (SEMANTICS.md D4.1-D4.3, 5.3; ``P'`` is ``P_acc`` in
acceptance, ``P_fail`` on a failure, else ``P(x')``) and of the unshaped ``R`` (``d_max`` on
entering acceptance).  The greedy evaluator of :mod:`sadsl.rl.learners.evaluate` computes
the same acceptance forwards for greedy policies of Q tables; the tests compare them.

>>> import numpy as np
>>> from sadsl.rl.learners.tables import ProductTables
>>> t = ProductTables(  # one action: from state 0, accept with probability 1/2, else stay
...     next_state=np.array([1, 0, 1, 1]), cum=np.array([0.5, 1.0, 1.0, 1.0]),
...     probs=np.array([0.5, 0.5, 1.0, 0.0]), accept=np.array([False, True]),
...     fail=np.zeros(2, bool), reject=np.zeros(2, bool), starts=np.array([0]),
...     start_probs=np.array([1.0]), start_cum=np.array([1.0]), horizon=3, n_states=2,
...     n_actions=1, n_outcomes=2)
>>> float(policy_values(t, np.zeros((1, 2), dtype=np.int64)).acceptance)  # 1 - 1/2**3
0.875
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..rewards import Shaping
from .tables import ProductTables

__all__ = ["PolicyValues", "Rewards", "policy_values"]


@dataclass(frozen=True)
class Rewards:
    """The reward of one transition, per product state (SEMANTICS.md D4.1-D4.3, 5.3).

    ``potential[x]`` is the method's ``P(x)``; ``accept`` and ``fail`` are ``P_acc`` and
    ``P_fail``; ``gamma`` is the shaping's; ``discount`` the return's (often the same).
    ``terminal_timeout``: the time-out ends the episode with ``P_fail`` (a finite-horizon
    objective) rather than truncating it (``P' = P(x')``).
    """

    potential: NDArray[np.float64]
    accept: float
    fail: float
    d_max: float
    scale: float
    gamma: float
    discount: float
    terminal_timeout: bool

    @classmethod
    def of(cls, shaping: Shaping, discount: float, terminal_timeout: bool) -> Rewards:
        """The rewards of ``shaping`` on its product (:meth:`Shaping.on`)."""
        return cls(
            shaping.table(),
            shaping.accept_potential,
            shaping.fail_potential,
            shaping.d_max,
            shaping.scale,
            shaping.discount,
            float(discount),
            terminal_timeout,
        )


@dataclass(frozen=True)
class PolicyValues:
    """What :func:`policy_values` computes.

    ``values[t, x]``: the probability that a run in ``x`` at time ``t`` is accepted before
    the horizon; ``acceptance``: the same from the start distribution; ``shaped_return``
    and ``unshaped_return``: the expected discounted returns (NaN without rewards).
    """

    acceptance: float
    values: NDArray[np.float64]
    shaped_return: float
    unshaped_return: float


def policy_values(
    tables: ProductTables,
    policy: NDArray[np.int64] | NDArray[np.float64],
    *,
    ends: NDArray[np.bool_] | None = None,
    rewards: Rewards | None = None,
) -> PolicyValues:
    """The exact acceptance probability and returns of ``policy`` (module docstring).

    ``policy``: ``[T, n_states]`` actions or ``[T, n_states, n_actions]`` distributions,
    ``T`` the horizon or 1 (the same at every step).  ``ends[x]``: entering ``x`` ends the
    episode without acceptance (default: ``tables.stop``, the environment's terminal states
    and the rejecting sink; runs that go on in the sink are never accepted, so only the
    returns depend on it).
    """
    n, n_a, n_k, horizon = tables.n_states, tables.n_actions, tables.n_outcomes, tables.horizon
    pi = np.asarray(policy)
    if pi.ndim not in (2, 3) or pi.shape[1] != n or pi.shape[0] not in (1, horizon):
        raise ValueError(
            f"policy must be [T, {n}] actions or [T, {n}, {n_a}] distributions with T = 1 "
            f"or {horizon}, got shape {list(pi.shape)}"
        )
    if pi.ndim == 3 and pi.shape[2] != n_a:
        raise ValueError(f"the distributions have {pi.shape[2]} actions, the MDP {n_a}")
    ns = tables.next_state.reshape(n, n_a, n_k)
    p = tables.probs.reshape(n, n_a, n_k)
    accept_next = tables.accept[ns]
    stop = tables.stop if ends is None else ends
    goes_on = ~(accept_next | stop[ns])  # the run continues from x' (before the horizon)
    hit = p * accept_next  # the probability of accepting on this transition
    live = p * goes_on
    shaped = _step_rewards(tables, rewards, ns, accept_next, stop) if rewards else None
    rows = np.arange(n)
    values = np.zeros((horizon, n))
    v_next = np.zeros(n)
    g_next = np.zeros(n)
    u_next = np.zeros(n)
    for t in range(horizon - 1, -1, -1):
        last = t == horizon - 1
        q_acc = hit.sum(axis=2) if last else hit.sum(axis=2) + (live * v_next[ns]).sum(axis=2)
        pi_t = pi[t if pi.shape[0] > 1 else 0]
        values[t] = _expect(q_acc, pi_t, rows)
        if shaped is not None and rewards is not None:
            r_shaped, r_sparse = shaped[1] if last else shaped[0]
            q_g = (p * r_shaped).sum(axis=2)
            q_u = (p * r_sparse).sum(axis=2)
            if not last:
                q_g += rewards.discount * (live * g_next[ns]).sum(axis=2)
                q_u += rewards.discount * (live * u_next[ns]).sum(axis=2)
            g_next, u_next = _expect(q_g, pi_t, rows), _expect(q_u, pi_t, rows)
        v_next = values[t]
    p0, s0 = tables.start_probs, tables.starts
    acceptance = min(float(p0 @ values[0, s0]), 1.0)
    if shaped is None:
        return PolicyValues(acceptance, values, float("nan"), float("nan"))
    return PolicyValues(acceptance, values, float(p0 @ g_next[s0]), float(p0 @ u_next[s0]))


def _expect(
    q: NDArray[np.float64], pi: NDArray[np.int64] | NDArray[np.float64], rows: NDArray[np.int64]
) -> NDArray[np.float64]:
    """``sum_a pi(a | x) q[x, a]`` for distributions, ``q[x, pi(x)]`` for actions."""
    if pi.ndim == 1:
        out: NDArray[np.float64] = q[rows, pi.astype(np.int64)]
        return out
    return np.asarray((pi * q).sum(axis=1), dtype=np.float64)


RewardPair = tuple[NDArray[np.float64], NDArray[np.float64]]


def _step_rewards(
    tables: ProductTables,
    rewards: Rewards,
    ns: NDArray[np.int64],
    accept_next: NDArray[np.bool_],
    stop: NDArray[np.bool_],
) -> tuple[RewardPair, RewardPair]:
    """``(shaped, sparse)`` rewards ``[x, a, k]`` of a step before the last one, and of the
    last (the time-out) one."""
    pot = rewards.potential
    entered = accept_next & ~tables.accept[:, None, None]
    sparse = np.where(entered, rewards.d_max, 0.0)

    def shaped(failed: NDArray[np.bool_]) -> NDArray[np.float64]:
        nxt = np.where(accept_next, rewards.accept, np.where(failed, rewards.fail, pot[ns]))
        out: NDArray[np.float64] = sparse + rewards.scale * (
            pot[:, None, None] - rewards.gamma * nxt
        )
        return out

    failed = stop[ns] & ~accept_next
    at_timeout = ~accept_next if rewards.terminal_timeout else failed
    return (shaped(failed), sparse), (shaped(at_timeout), sparse)
