"""What a reward method is: its potentials, its own constants and the learner it names.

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

This module is a leaf of :mod:`sadsl.rl`: a method reads a training protocol through
:class:`Settings` (which :class:`sadsl.rl.TrainConfig` satisfies) and names its learner
by a key of :mod:`sadsl.rl.learners.factory`; it imports no task, learner or product.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ...compile import CompiledSpec
    from ...support.values import Bounds

__all__ = ["Constant", "Method", "Potentials", "Settings", "shaped_reward"]


class Settings(Protocol):
    """What a method reads of a training protocol: ``d_max``, the symbolic potential's
    variant and the values of the methods' own constants (``(name, value)`` pairs)."""

    @property
    def d_max(self) -> float: ...

    @property
    def potential(self) -> str: ...

    @property
    def constants(self) -> tuple[tuple[str, float], ...]: ...


@dataclass(frozen=True)
class Constant:
    """A constant of one method: its key in ``[train]`` and in the Gymnasium wrappers'
    keywords, its default, the values it may take and one line of documentation."""

    name: str
    default: float
    bounds: Bounds
    doc: str

    def of(self, settings: Settings) -> float:
        """The constant's value in ``settings`` (its default where it is not set)."""
        return float(dict(settings.constants).get(self.name, self.default))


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
    * ``potentials(compiled, settings)``: the shaping potentials of an automaton method;
    * ``learner``: the key of the learner a method brings instead of shaping the product
      (the tau-MDP's ``"taumdp"``, :mod:`sadsl.rl.learners.factory`); ``check(task)``
      raises :class:`~sadsl.errors.NotApplicableError` where the method does not apply;
    * ``constants``: the method's own constants (:class:`Constant`), set in a task file's
      ``[train]`` and as keywords of the Gymnasium wrappers.
    """

    name: str
    label: str
    summary: str
    rank: int
    potentials: Callable[[CompiledSpec, Settings], Potentials] | None = None
    learner: str | None = None
    check: Callable[[Any], None] | None = None
    constants: tuple[Constant, ...] = ()

    @property
    def shapes_the_product(self) -> bool:
        """Whether the method is a shaping of the product (usable by Gymnasium wrappers)."""
        return self.potentials is not None
