"""The Gymnasium wrappers' reward keywords, validated into the backend's shaping record.

The reward is :class:`sadsl.rl.rewards.Shaping`, the record the grid backend's learners
read too (SEMANTICS.md D4.1-D4.3, 5.3), with the potential evaluated on the observed
valuation instead of read from a product table::

    r = R + c * (P(s, q) - gamma * P'),    P' = P(s', q')  on a step that does not terminate
                                                           (a truncation included),
                                           P' = P_acc      in acceptance,
                                           P' = P_fail     on any other termination
                                                           (rejection, the env's own, and
                                                           the time-out with
                                                           ``timeout="terminate"``)

``P_fail`` is 0 (``failure_potential="zero"``, SEMANTICS.md 5.3) or the method's largest
potential (``"reject"``).  ``gamma`` is the learner's discount factor (required by the
wrappers); the other defaults are those of :class:`sadsl.rl.TrainConfig`, and every
method's own constants (:func:`method_constants`, e.g. Lavaei's ``kappa``) are keywords.

>>> import sadsl
>>> c = sadsl.compile_spec(sadsl.parse(
...     "var x : int [0, 4]\\n"
...     "automaton {\\n initial q0\\n accepting qF\\n q0 -> qF on x >= 4\\n"
...     " q0 -> q0 on else\\n qF -> qF on true\\n}\\n"))
>>> s = gym_shaping(c, "symbolic", gamma=1.0, d_max=50.0)
>>> phi = c.potential_at(c.initial, {"x": 3})   # the distance to x >= 4
>>> phi
1.0
>>> s.reward(s.at(c.initial, phi), 0.0, entered=True, accepting=True, failed=False)
51.0
>>> s.reward(1.0, 1.0, entered=False, accepting=False, failed=False)  # standing still
0.0
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Literal

from ..compile import CompiledSpec
from ..errors import Diagnostic
from ..rl.methods import Constant, methods
from ..rl.rewards import Shaping
from ..rl.tasks import TrainConfig
from ..support.values import MAGNITUDE, PROBABILITY, Bounds, collect
from .options import GymArgumentError, unknown_keywords

__all__ = [
    "DEFAULTS",
    "FailurePotential",
    "gym_shaping",
    "method_constants",
    "shaping_method_names",
]

FailurePotential = Literal["zero", "reject"]

#: The backend's defaults (d_max, reward_scale, discount, failure_potential, ...).
DEFAULTS = TrainConfig()


def shaping_method_names() -> tuple[str, ...]:
    """The registered methods that shape the product (usable as ``reward=``)."""
    return tuple(name for name, m in methods().items() if m.shapes_the_product)


def method_constants() -> dict[str, Constant]:
    """Every registered method's own constants by name: keywords of the wrappers."""
    return {c.name: c for m in methods().values() for c in m.constants}


class _Messages:
    """Collects ``NAME message`` lines from the numeric layer's reporter calls."""

    def __init__(self, out: list[str], name: str) -> None:
        self.out, self.name = out, name

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        self.out.append(f"{self.name} {message}")


def gym_shaping(
    compiled: CompiledSpec,
    reward: str,
    *,
    gamma: float,
    d_max: object = DEFAULTS.d_max,
    reward_scale: object = DEFAULTS.reward_scale,
    failure_potential: object = DEFAULTS.failure_potential,
    constants: Mapping[str, object] | None = None,
) -> Shaping:
    """The shaping of method ``reward`` on ``compiled``: a G014 error names the methods
    for an unknown one or the tau-MDP; the numbers are validated as a task file's
    (:mod:`sadsl.support.values`: NaN and inf refused, G015) and ``constants`` must be
    the registered methods' own (G013, :func:`method_constants`)."""
    names = shaping_method_names()
    known = methods()
    if reward not in names:
        listed = ", ".join(repr(n) for n in names)
        if reward in known:
            message = f"reward={reward!r} is not a shaping of the automaton product"
        else:
            message = f"unknown reward {reward!r}"
        raise GymArgumentError([Diagnostic("error", "G014", message, None, f"use one of {listed}")])
    given = dict(constants or {})
    declared = method_constants()
    unknown_keywords(given, declared, "the shaping (the methods' own constants)")
    problems = []
    if str(failure_potential) not in ("zero", "reject"):  # a Literal, unless forged
        problems.append(f'failure_potential must be "zero" or "reject", got {failure_potential!r}')
    checked: list[tuple[str, object, Bounds]] = [
        ("d_max", d_max, MAGNITUDE),
        ("reward_scale", reward_scale, MAGNITUDE),
        ("gamma", gamma, PROBABILITY),
        *((name, value, declared[name].bounds) for name, value in given.items()),
    ]
    values: dict[str, float] = {}
    for name, value, bounds in checked:  # the task files' numeric layer
        v = collect(_Messages(problems, name), name, value, bounds)
        if v is not None:
            values[name] = float(v)
    if problems:
        raise GymArgumentError([Diagnostic("error", "G015", p, None) for p in problems])
    train = dataclasses.replace(
        DEFAULTS,
        d_max=values["d_max"],
        reward_scale=values["reward_scale"],
        discount=values["gamma"],
        failure_potential=failure_potential,  # type: ignore[arg-type]
        constants=tuple(sorted((k, values[k]) for k in given)),
    )
    return Shaping.of(compiled, known[reward], train)
