"""The wrappers' arguments, checked once, with G-coded errors that list the allowed values.

>>> check_timeout("truncate")
'truncate'
>>> try:
...     check_gamma(None)
... except GymArgumentError as exc:
...     print(exc.diagnostics[0].code, exc.diagnostics[0].message)
G007 the shaping needs gamma=, the discount factor of your learner
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Iterable
from typing import Literal

import numpy as np

from ..errors import Diagnostic, SadslError
from ..support.sizes import format_bytes
from ..support.values import collect_flag

__all__ = [
    "RENDER_MODES",
    "TIMEOUTS",
    "VECTOR_MEMORY_LIMIT",
    "GymArgumentError",
    "Timeout",
    "check_flag",
    "check_gamma",
    "check_horizon",
    "check_num_envs",
    "check_observe_time",
    "check_render_mode",
    "check_timeout",
    "check_vector_memory",
    "fail",
    "unknown_keywords",
]

Timeout = Literal["truncate", "terminate"]
#: ``timeout=``: truncate (the learner bootstraps) or terminate (a finite-horizon episode).
TIMEOUTS: tuple[Timeout, ...] = ("truncate", "terminate")
#: ``render_mode=`` of the finite-MDP envs and the spec wrapper.
RENDER_MODES = ("rgb_array", "ansi")


class GymArgumentError(SadslError, ValueError):
    """A bad argument of a Gymnasium wrapper, env or vector env (also a ``ValueError``; not
    a ``TypeError``, which ``gymnasium.make`` would re-raise as a bare message)."""


def fail(code: str, message: str, hint: str | None = None) -> GymArgumentError:
    """One G-coded :class:`GymArgumentError` (to raise)."""
    return GymArgumentError([Diagnostic("error", code, message, None, hint)])


def _choices(values: Iterable[object]) -> str:
    return ", ".join(repr(v) for v in values)


def _real(value: object) -> float | None:
    """``value`` as a float if it is a real number and not a bool."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    return float(value)


def check_gamma(gamma: object) -> float:
    """The shaping's gamma: required (G007), a number in [0, 1]."""
    if gamma is None:
        raise fail(
            "G007",
            "the shaping needs gamma=, the discount factor of your learner",
            "pass the learner's gamma (SB3, CleanRL and RLlib use 0.99 by default; 1.0 is "
            "allowed): with another gamma the shaping is not potential-based for that learner",
        )
    value = _real(gamma)
    if value is None or not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise fail(
            "G007",
            f"gamma must be a number in [0, 1], got {gamma!r}",
            "pass the discount factor of your learner, e.g. gamma=0.99",
        )
    return value


def check_timeout(timeout: object) -> Timeout:
    """``"truncate"`` or ``"terminate"`` (G008)."""
    if timeout == "truncate":
        return "truncate"
    if timeout == "terminate":
        return "terminate"
    raise fail(
        "G008",
        f"timeout must be one of {_choices(TIMEOUTS)}, got {timeout!r}",
        "'truncate' for learners that bootstrap on truncation (SB3, CleanRL, RLlib); "
        "'terminate' for a finite-horizon learner that sees the time",
    )


def check_observe_time(observe_time: object, timeout: Timeout) -> bool:
    """``observe_time`` (default: with ``timeout="terminate"``); G010 for a contradiction."""
    if observe_time is None:
        return timeout == "terminate"
    if not isinstance(observe_time, bool):
        raise fail("G010", f"observe_time must be True, False or None, got {observe_time!r}")
    if timeout == "terminate" and not observe_time:
        raise fail(
            "G010",
            "timeout='terminate' needs the time in the observation (observe_time=True)",
            "a time-out that terminates is Markov only in (t, s, q); without the time use "
            "timeout='truncate'",
        )
    return observe_time


def check_horizon(horizon: object, found: int | None, needed_by: str | None) -> int | None:
    """The episode length: ``horizon=`` or a ``TimeLimit`` inside the wrapper (G009)."""
    if horizon is not None:
        if not isinstance(horizon, int) or isinstance(horizon, bool) or horizon < 1:
            raise fail("G009", f"horizon must be a positive integer, got {horizon!r}")
        return horizon
    if found is None and needed_by is not None:
        raise fail(
            "G009",
            f"{needed_by} needs the episode length, and the wrapped env has no TimeLimit",
            "put the TimeLimit inside the wrapper (gym.make adds one), or pass horizon=",
        )
    return found


def check_render_mode(render_mode: object, allowed: tuple[str, ...] = RENDER_MODES) -> str | None:
    """None or one of ``allowed`` (G011)."""
    if render_mode is not None and render_mode not in allowed:
        raise fail(
            "G011",
            f"render_mode must be None or one of {_choices(allowed)}, got {render_mode!r}",
            "'rgb_array' draws the map (gymnasium.wrappers.RecordVideo records it); "
            "'ansi' returns the same as text",
        )
    return render_mode


class _Flag:
    """The numeric layer's reporter (:func:`~sadsl.support.values.collect_flag`) as G021."""

    def __init__(self, name: str) -> None:
        self.name = name

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        raise fail("G021", f"{self.name} {message}", hint)


def check_flag(name: str, value: object) -> bool:
    """``True`` or ``False`` (a numpy bool too), as in task files: ``"no"`` is not a
    boolean (G021)."""
    if isinstance(value, np.bool_):
        return bool(value)
    out = collect_flag(_Flag(name), name, value)
    assert out is not None
    return out


#: The largest estimate of a vector env's own arrays that it accepts (2 GiB).
VECTOR_MEMORY_LIMIT = 2 * 2**30
_PER_COPY = 256 * 8 + 4 * 8 + 1 + 64  # its block of uniforms, s/q/t/used, flag, Generator


def check_vector_memory(num_envs: int, limit: int = VECTOR_MEMORY_LIMIT) -> None:
    """G023 before allocating, if ``num_envs`` copies would need more than ``limit``."""
    need = num_envs * _PER_COPY
    if need > limit:
        raise fail(
            "G023",
            f"{num_envs:,} copies would need about {format_bytes(need)} "
            f"({_PER_COPY} bytes each), more than the limit of {format_bytes(limit)}",
            "use fewer copies (num_envs)",
        )


def check_num_envs(num_envs: object) -> int:
    """A positive int (G012)."""
    if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
        raise fail("G012", f"num_envs must be a positive integer, got {num_envs!r}")
    return num_envs


def unknown_keywords(given: Iterable[str], allowed: Iterable[str], where: str) -> None:
    """G013 naming every unknown keyword, the closest known one and the allowed ones."""
    known = sorted(set(allowed))
    bad = sorted(set(given) - set(known))
    if not bad:
        return
    hints = []
    for key in bad:
        if key == "discount":
            hints.append("'discount' is now gamma= (the learner's discount factor)")
            continue
        close = difflib.get_close_matches(key, known, n=1)
        if close:
            hints.append(f"did you mean {close[0]!r} for {key!r}?")
    hints.append(f"the keywords are {', '.join(known)}")
    raise fail("G013", f"unknown keyword(s) {', '.join(bad)} for {where}", "; ".join(hints))
