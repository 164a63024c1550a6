"""The reward of one product transition for any environment (SEMANTICS.md D4.1-D4.3, 5.3).

The potentials come from the method registry (:mod:`sadsl.rl.methods`) and the formula
is :func:`sadsl.rl.methods.shaped_reward`, exactly as in the tabular backend, with the
potential evaluated on the observed valuation instead of read from a product table::

    r = R + c * (P(s, q) - gamma * P'),    P' = P(s', q')  on a step that does not terminate
                                                           (a truncation included),
                                           P' = P_acc      in acceptance,
                                           P' = P_fail     on any other termination
                                                           (rejection, the env's own, and
                                                           the time-out with
                                                           ``timeout="terminate"``)

``P_fail`` is 0 (``failure_potential="zero"``, SEMANTICS.md 5.3) or the method's largest
potential (``"reject"``).  ``gamma`` is the learner's discount factor (required by the
wrappers); the other defaults are those of :class:`sadsl.rl.TrainConfig`.

>>> import sadsl
>>> c = sadsl.compile_spec(sadsl.parse(
...     "var x : int [0, 4]\\n"
...     "automaton {\\n initial q0\\n accepting qF\\n q0 -> qF on x >= 4\\n"
...     " q0 -> q0 on else\\n qF -> qF on true\\n}\\n"))
>>> s = Shaping.of(c, "symbolic", TrainConfig(d_max=50.0))
>>> phi = c.potential_at(c.initial, {"x": 3})   # the distance to x >= 4
>>> phi
1.0
>>> s.reward(s.potential(c.initial, phi), 0.0, entered=True, accepting=True, failed=False)
51.0
>>> s.reward(1.0, 1.0, entered=False, accepting=False, failed=False)  # standing still
0.0
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..compile import CompiledSpec
from ..errors import Diagnostic
from ..rl.methods import Potentials, get_method, methods, shaped_reward
from ..rl.tasks import TrainConfig
from ..support.values import MAGNITUDE, PROBABILITY, collect
from .options import GymArgumentError

__all__ = ["DEFAULTS", "FailurePotential", "Shaping", "shaping_method_names"]

FailurePotential = Literal["zero", "reject"]

#: The backend's defaults (d_max, reward_scale, discount, kappa, failure_potential, ...).
DEFAULTS = TrainConfig()


def shaping_method_names() -> tuple[str, ...]:
    """The registered methods that shape the product (usable as ``reward=``)."""
    return tuple(name for name, m in methods().items() if m.shapes_the_product)


class _Messages:
    """Collects ``NAME message`` lines from the numeric layer's reporter calls."""

    def __init__(self, out: list[str], name: str) -> None:
        self.out, self.name = out, name

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        self.out.append(f"{self.name} {message}")


@dataclass(frozen=True, eq=False)
class Shaping:
    """One method's potentials and constants on one compiled spec."""

    method: str
    potentials: Potentials
    fail_potential: float
    d_max: float
    scale: float
    discount: float

    @property
    def accept_potential(self) -> float:
        return self.potentials.accept

    @classmethod
    def of(cls, compiled: CompiledSpec, method: str, train: TrainConfig = DEFAULTS) -> Shaping:
        """The method's potentials on ``compiled`` with the constants of ``train`` (d_max,
        reward_scale, discount, kappa, failure_potential), which are validated here."""
        names = shaping_method_names()
        if method not in names:
            listed = ", ".join(repr(n) for n in names)
            if method in methods():
                message = f"reward={method!r} is not a shaping of the automaton product"
            else:
                message = f"unknown reward {method!r}"
            raise GymArgumentError(
                [Diagnostic("error", "G014", message, None, f"use one of {listed}")]
            )
        problems = []
        if str(train.failure_potential) not in ("zero", "reject"):  # a Literal, unless forged
            problems.append(
                f'failure_potential must be "zero" or "reject", got {train.failure_potential!r}'
            )
        for key, bounds in (
            ("d_max", MAGNITUDE),
            ("reward_scale", MAGNITUDE),
            ("discount", PROBABILITY),
            ("kappa", MAGNITUDE),
        ):  # the task files' numeric layer (sadsl.support.values): NaN and inf refused
            name = "gamma" if key == "discount" else key
            collect(_Messages(problems, name), key, getattr(train, key), bounds)
        if problems:
            raise GymArgumentError([Diagnostic("error", "G015", p, None) for p in problems])
        potentials_of = get_method(method).potentials
        assert potentials_of is not None
        pots = potentials_of(compiled, train)
        return cls(
            method,
            pots,
            pots.fail(train.failure_potential),
            float(train.d_max),
            float(train.reward_scale),
            float(train.discount),
        )

    @property
    def needs_phi(self) -> bool:
        """Whether P(s, q) reads the symbolic potential Phi(s, q)."""
        return bool(self.potentials.phi_weight)

    def potential(self, q: int, phi: float) -> float:
        """P(s, q), given the location and the symbolic potential Phi(s, q)."""
        return self.potentials.at(q, phi)

    def reward(
        self, p: float, p_next: float, *, entered: bool, accepting: bool, failed: bool
    ) -> float:
        """The reward of ``(s, q) -> (s', q')``: ``p = P(s, q)``, ``p_next = P(s', q')``.

        ``entered``: q' is accepting and q is not (pays ``d_max``); ``accepting``: q' is
        accepting; ``failed``: the episode *terminates* here without acceptance (a
        truncation is not a failure: the learner bootstraps from ``P(s', q')``).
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
