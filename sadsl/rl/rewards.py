"""A method's reward tables on one product, computed once (SEMANTICS.md D4.1-D4.3, 5.3).

The formula is :func:`sadsl.rl.methods.shaped_reward`; the potentials come from the
method (:mod:`sadsl.rl.methods`): ``P[x] = location[q] + phi_weight * Phi(s, q)`` over
product states ``x = (s, q)``, ``P_acc`` and ``P_fail``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .methods import get_method, shaped_reward
from .product import Product, authors_potential_on_states
from .tasks import TrainConfig

__all__ = ["RewardTables", "reward_tables"]


@dataclass(frozen=True, eq=False)
class RewardTables:
    """``potential[x]`` over product states, the terminal potentials and the constants."""

    method: str
    potential: NDArray[np.float64]
    accept_potential: float
    fail_potential: float
    d_max: float
    scale: float
    discount: float

    def initial_q(self, q_init: float | str) -> float:
        """The initial Q-value: ``q_init``, or for ``"optimistic"`` ``c * max Phi`` over
        the product's states (0 for the sparse reward).  By Wiewiora (2003), shaped
        learning from ``Q0`` is unshaped learning from ``Q0 + c Phi_ng`` with
        ``Phi_ng = -Phi``: ``Q0 = 0`` is pessimistic about every state with ``Phi > 0``,
        ``c max Phi`` is not about any."""
        if q_init == "optimistic":
            pot = self.potential
            return float(self.scale * pot.max()) if pot.size else 0.0
        return float(q_init)

    def reward(self, x: int, x2: int, entered: bool, ended: bool) -> float:
        """The reward of the transition ``x -> x2`` (``entered``: into acceptance;
        ``ended``: the episode ends there otherwise)."""
        if entered:
            nxt = self.accept_potential
        elif ended:
            nxt = self.fail_potential
        else:
            nxt = float(self.potential[x2])
        return shaped_reward(
            float(self.potential[x]),
            nxt,
            entered=entered,
            ended=ended,
            d_max=self.d_max,
            scale=self.scale,
            gamma=self.discount,
        )


def reward_tables(product: Product, method: str, train: TrainConfig) -> RewardTables:
    """The tables of one automaton method on one product."""
    m = get_method(method)
    if m.potentials is None:
        raise ValueError(f"method {method!r} is not a shaping of the product")
    pots = m.potentials(product.compiled, train)
    per_state = np.repeat(np.asarray(pots.location, dtype=np.float64), product.n_env_states)
    if pots.phi_weight:
        phi = (
            product.potential
            if pots.authors_cap is None
            else authors_potential_on_states(product.compiled, product.mdp, pots.authors_cap)
        )
        per_state = per_state + pots.phi_weight * phi
    return RewardTables(
        method,
        np.ascontiguousarray(per_state, dtype=np.float64),
        float(pots.accept),
        pots.fail(train.failure_potential),
        float(train.d_max),
        float(train.reward_scale),
        float(train.discount),
    )
