"""The numbers of task files, CLI flags and the Python API: one table of bounds, one check.

A :class:`Bounds` says what a value may be (an integer or a real, its range); the same
``Bounds`` checks a key of a task file (reported with its position, codes T004/T005, every
problem collected), a command-line override (``--set``, ``--horizon``: the same message,
pointing at the argument) and an argument of a public function (C090/C091, raised).  The
check is :func:`~sadsl.support.arguments.check_number`: ``bool`` is never a number, and NaN
and +-inf fail before any range is compared (``nan < lo`` is False in Python).

>>> HORIZON.check(Arg("horizon"), 25)
25
>>> HORIZON.check(Arg("horizon"), -5)
Traceback (most recent call last):
...
sadsl.errors.ArgumentValueError: error: horizon must be between 1 and 1000000, got -5 [C091]
hint: pass an integer between 1 and 1000000

A new key adds one line to its reader, e.g. ``omega = collect(problems, "learning_rate",
value, Bounds(0.5, 1.0, lo_open=True), what="omega")``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from ..errors import SadslError
from .arguments import Arg, check_number

__all__ = [
    "EPISODES",
    "FINITE",
    "HORIZON",
    "MAGNITUDE",
    "MAX_EPISODES",
    "MAX_HORIZON",
    "MAX_MAGNITUDE",
    "NON_NEGATIVE",
    "NON_NEGATIVE_INT",
    "POSITIVE_INT",
    "PROBABILITY",
    "ROLLOUTS",
    "SEED",
    "STEP_SIZE",
    "TASK_CODES",
    "Bounds",
    "Reporter",
    "collect",
    "collect_flag",
]

#: The longest episode: value iteration and time-indexed Q tables grow with it.
MAX_HORIZON = 1_000_000
#: The largest training budget in episodes.
MAX_EPISODES = 1_000_000_000
#: The largest magnitude of a reward constant (d_max, reward_scale, kappa, beta, q_init):
#: rewards, potentials and Q values summed over up to MAX_HORIZON steps stay far from the
#: float64 overflow at 1.8e308 (1e308 passed as a scale made Q inf and NaN).
MAX_MAGNITUDE = 1e12


@dataclass(frozen=True, slots=True)
class Bounds:
    """The values a number may take: ``lo``/``hi`` (None: unbounded; ``*_open``: the bound
    itself is excluded) and ``integer`` (an int, not a float such as ``1e3``)."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    @classmethod
    def real(cls, lo: float | None = None, hi: float | None = None) -> Bounds:
        """A real number in ``[lo, hi]``, an unset bound being +-:data:`MAX_MAGNITUDE` (the
        arithmetic's range: every number of a task file has one)."""
        return cls(-MAX_MAGNITUDE if lo is None else lo, MAX_MAGNITUDE if hi is None else hi)

    def check(self, a: Arg, value: object) -> Any:
        """``value`` as an ``int`` (``integer``) or a ``float``; raises as ``a`` says."""
        out = check_number(
            a,
            value,
            lo=self.lo,
            hi=self.hi,
            lo_open=self.lo_open,
            hi_open=self.hi_open,
            integer=self.integer,
        )
        return out if self.integer else float(out)


FINITE = Bounds()
NON_NEGATIVE = Bounds(lo=0)
#: A reward constant: non-negative and at most MAX_MAGNITUDE.
MAGNITUDE = Bounds(lo=0, hi=MAX_MAGNITUDE)
PROBABILITY = Bounds(lo=0, hi=1)
STEP_SIZE = Bounds(lo=0, hi=1, lo_open=True)  # a learning rate: (0, 1]
POSITIVE_INT = Bounds(lo=1, integer=True)
NON_NEGATIVE_INT = Bounds(lo=0, integer=True)
HORIZON = Bounds(lo=1, hi=MAX_HORIZON, integer=True)
EPISODES = Bounds(lo=1, hi=MAX_EPISODES, integer=True)
ROLLOUTS = Bounds(lo=1, hi=10_000_000, integer=True)
SEED = Bounds(lo=0, integer=True)

#: The codes of a task file's values: a wrong type, a bad value (out of range, not finite).
TASK_CODES = ("T004", "T005")


class Reporter(Protocol):
    """Where collected problems go: ``add(code, key, message, hint)`` (a task file's
    section, see sadsl/rl/tasks/located.py)."""

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        """Report one problem with ``key``."""


def _task_arg(what: str | None) -> Arg:
    return Arg(what or "", type_code=TASK_CODES[0], value_code=TASK_CODES[1])


def collect(
    problems: Reporter,
    key: str,
    value: object,
    bounds: Bounds,
    *,
    what: str | None = None,
    hint: str | None = None,
) -> Any | None:
    """``value`` checked against ``bounds``, or None after reporting the problem at ``key``
    (``what`` names a part of the key's value, e.g. ``"floor"`` of ``learning_rate``;
    ``hint`` replaces the hint, which otherwise gives the range)."""
    try:
        return bounds.check(_task_arg(what), value)
    except SadslError as exc:
        for d in exc.diagnostics:
            problems.add(d.code, key, d.message.strip(), hint or d.hint)
        return None


def collect_flag(problems: Reporter, key: str, value: object) -> bool | None:
    """``true`` or ``false``; a string such as ``"no"`` or ``"false"`` is not a boolean."""
    if isinstance(value, bool):
        return value
    hint = "write true or false without quotes"
    if isinstance(value, str) and value.strip().lower() in _WORDS:
        hint = f"write {_WORDS[value.strip().lower()]} without quotes (a quoted word is a string)"
    problems.add(TASK_CODES[0], key, f"must be true or false, got {value!r}", hint)
    return None


_WORDS = {
    "true": "true",
    "yes": "true",
    "on": "true",
    "1": "true",
    "false": "false",
    "no": "false",
    "off": "false",
    "0": "false",
}
