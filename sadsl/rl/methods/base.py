"""What a reward method is: its potentials (or its own learner), as one record.

Every automaton method pays the sparse reward ``d_max`` on entering acceptance (paper eq.
sparse-reward) plus potential-based shaping in one "distance" form (SEMANTICS.md D4.2,
5.3)::

    r = R + c * (P(s, q) - gamma * P'),    P' = P(s', q')  on a step that does not end,
                                           P' = P_acc      on entering acceptance,
                                           P' = P_fail     on any other end (time-out,
                                                           the environment's termination,
                                                           optional rejection)

with ``P(s, q) = location[q] + phi_weight * Phi(s, q)`` (:class:`Potentials`): the
symbolic potential Phi of SEMANTICS.md D3.4, a per-location term, or both.  ``P_fail``
is 0 (``failure_potential = "zero"``, SEMANTICS.md 5.3) or the method's largest potential
(``"reject"``).  Because the terminal potentials are constant on accepted and on failed
episodes, the shaped return is ``(d_max + c (P_fail - P_acc)) [accepted] + const``: the
acceptance-optimal policies are kept (Grzes 2017).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ...compile import CompiledSpec
    from ..learners.base import Learner
    from ..product import Product
    from ..tasks import Task, TrainConfig

__all__ = ["Method", "Potentials", "shaped_reward"]


@dataclass(frozen=True, eq=False)
class Potentials:
    """``P(s, q) = location[q] + phi_weight * Phi(s, q)``, ``P_acc`` and the largest value."""

    location: NDArray[Any]  # [n_locations] float64
    phi_weight: float
    accept: float
    worst: float
    #: not None: Phi is the authors' potential (SEMANTICS.md D3.5) with this value (their
    #: d_max) at the accepting and dead locations and for an infinite Phi_sym
    authors_cap: float | None = None

    def at(self, q: int, phi: float) -> float:
        """P(s, q) given the location and the symbolic potential Phi(s, q)."""
        p = float(self.location[q])
        return p + self.phi_weight * phi if self.phi_weight else p

    def fail(self, failure_potential: str) -> float:
        """P_fail: 0, or the largest potential with ``failure_potential = "reject"``."""
        return self.worst if failure_potential == "reject" else 0.0


def shaped_reward(
    p: float, p_next: float, *, entered: bool, ended: bool, d_max: float, scale: float, gamma: float
) -> float:
    """The reward of one transition (module docstring); the engines inline exactly this.

    ``p_next`` is the potential that replaces ``P'``: ``P_acc`` when ``entered``, ``P_fail``
    when ``ended`` otherwise, else ``P(s', q')``.
    """
    return (d_max if entered else 0.0) + scale * (p - gamma * p_next)


@dataclass(frozen=True)
class Method:
    """One reward method.

    * ``name``: the method's name in task files, the CLI and run records;
    * ``label``: its name in tables and plots; ``summary``: one line for ``--help``/docs;
    * ``rank``: the display order;
    * ``potentials(compiled, train)``: the shaping potentials of an automaton method;
    * ``learner(task, product, train, episodes, engine)``: for methods that bring their own
      learner (the tau-MDP) instead of shaping the product; ``check(task)`` raises
      :class:`~sadsl.errors.NotApplicableError` where the method does not apply.
    """

    name: str
    label: str
    summary: str
    rank: int
    potentials: Callable[[CompiledSpec, TrainConfig], Potentials] | None = None
    learner: Callable[[Task, Product, TrainConfig, int, str], Learner] | None = None
    check: Callable[[Task], None] | None = None

    @property
    def shapes_the_product(self) -> bool:
        """Whether the method is a shaping of the product (usable by Gymnasium wrappers)."""
        return self.potentials is not None
