"""One method's shaping on one compiled spec, for the grid backend and Gymnasium alike.

:class:`Shaping` holds a method's potentials (:mod:`sadsl.rl.methods`) and the reward
constants of a protocol; the formula is :func:`sadsl.rl.methods.shaped_reward`
(SEMANTICS.md D4.1-D4.3, 5.3).  The Gymnasium wrappers evaluate ``P(s, q) =
location[q] + phi_weight * Phi(s, q)`` on the observed valuation (:meth:`Shaping.at`);
the tabular learners read it from ``potential[x]`` over product states ``x = (s, q)``,
which :func:`reward_tables` adds (:meth:`Shaping.on`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .methods import Method, Potentials, shaped_reward
from .product import Product, authors_potential_on_states

if TYPE_CHECKING:
    from ..compile import CompiledSpec
    from .tasks import TrainConfig

__all__ = ["Shaping", "reward_tables"]


@dataclass(frozen=True, eq=False)
class Shaping:
    """A method's potentials, the terminal potentials and the reward constants; with
    ``potential``, ``P[x]`` over the product states (:meth:`on`)."""

    method: Method
    potentials: Potentials
    fail_potential: float
    d_max: float
    scale: float
    discount: float
    potential: NDArray[np.float64] | None = None

    @classmethod
    def of(cls, compiled: CompiledSpec, method: Method, train: TrainConfig) -> Shaping:
        """``method``'s potentials on ``compiled`` with the constants of ``train``
        (``d_max``, ``reward_scale``, ``discount``, ``failure_potential``, the method's own)."""
        if method.potentials is None:
            raise ValueError(f"method {method.name!r} is not a shaping of the product")
        pots = method.potentials(compiled, train)
        return cls(
            method,
            pots,
            pots.fail(train.failure_potential),
            float(train.d_max),
            float(train.reward_scale),
            float(train.discount),
        )

    def on(self, product: Product) -> Shaping:
        """The same shaping with ``potential[x]`` over ``product``'s states."""
        pots = self.potentials
        per_state = np.repeat(np.asarray(pots.location, dtype=np.float64), product.n_env_states)
        if pots.phi_weight:
            phi = (
                product.potential
                if pots.authors_cap is None
                else authors_potential_on_states(product.compiled, product.mdp, pots.authors_cap)
            )
            per_state = per_state + pots.phi_weight * phi
        return dataclasses.replace(self, potential=np.ascontiguousarray(per_state, np.float64))

    @property
    def accept_potential(self) -> float:
        """P_acc, the potential that replaces ``P'`` on entering acceptance."""
        return float(self.potentials.accept)

    @property
    def needs_phi(self) -> bool:
        """Whether P(s, q) reads the symbolic potential Phi(s, q)."""
        return bool(self.potentials.phi_weight)

    def at(self, q: int, phi: float) -> float:
        """P(s, q), given the location and the symbolic potential Phi(s, q)."""
        return self.potentials.at(q, phi)

    def table(self) -> NDArray[np.float64]:
        """``potential[x]`` over the product states (:meth:`on` computes it)."""
        if self.potential is None:
            raise ValueError("the shaping has no product table: call .on(product)")
        return self.potential

    def initial_q(self, q_init: float | str) -> float:
        """The initial Q-value: ``q_init``, or for ``"optimistic"`` ``c * max Phi`` over
        the product's states (0 for the sparse reward).  By Wiewiora (2003), shaped
        learning from ``Q0`` is unshaped learning from ``Q0 + c Phi_ng`` with
        ``Phi_ng = -Phi``: ``Q0 = 0`` is pessimistic about every state with ``Phi > 0``,
        ``c max Phi`` is not about any."""
        if q_init == "optimistic":
            pot = self.table()
            return float(self.scale * pot.max()) if pot.size else 0.0
        return float(q_init)

    def reward(
        self, p: float, p_next: float, *, entered: bool, accepting: bool, failed: bool
    ) -> float:
        """The reward of ``(s, q) -> (s', q')``: ``p = P(s, q)``, ``p_next = P(s', q')``.

        ``entered``: q' is accepting and q is not (pays ``d_max``); ``accepting``: q' is
        accepting (``P' = P_acc``); ``failed``: the episode *ends* here without acceptance
        (``P' = P_fail``; a truncation is not a failure: the learner bootstraps from
        ``P(s', q')``).
        """
        if accepting:
            nxt = self.accept_potential
        elif failed:
            nxt = self.fail_potential
        else:
            nxt = p_next
        return shaped_reward(
            p,
            nxt,
            entered=entered,
            ended=failed,
            d_max=self.d_max,
            scale=self.scale,
            gamma=self.discount,
        )

    def transition(self, x: int, x2: int, entered: bool, ended: bool) -> float:
        """The reward of the product transition ``x -> x2`` (``entered``: into acceptance;
        ``ended``: the episode ends there otherwise), read from the product table."""
        pot = self.table()
        return self.reward(
            float(pot[x]), float(pot[x2]), entered=entered, accepting=entered, failed=ended
        )


def reward_tables(product: Product, method: Method, train: TrainConfig) -> Shaping:
    """The shaping of one automaton method on one product, with its product table."""
    return Shaping.of(product.compiled, method, train).on(product)
