"""The scheduled values of ``[train]``: learning rates, exploration and per-method budgets."""

from __future__ import annotations

from typing import Any

from ...support.values import EPISODES, PROBABILITY, STEP_SIZE, Bounds, collect
from ..envs.base import is_number as is_num
from .config import EpsilonSchedule, LearningRate
from .located import Errors, SectionProblems

__all__ = ["epsilon_schedule", "learning_rate", "method_episodes"]

_OMEGA = Bounds(0.5, 1.0, lo_open=True)
_OFFSET = Bounds(0, 10**9, integer=True)

_LR_FORMS = (
    'a number in (0, 1], { schedule = "inverse", floor = 0.01, offset = 0 } or '
    '{ schedule = "visits", omega = 0.8, floor = 0.0 }'
)


def method_episodes(
    value: Any, methods: tuple[str, ...], errs: Errors
) -> tuple[tuple[str, int], ...] | None:
    """``{ METHOD = EPISODES, ... }``: per-method budgets, for methods the task runs."""
    if not isinstance(value, dict):
        errs.add(
            "T004",
            "train",
            "method_episodes",
            f"must be a table of method = episodes, got {value!r}",
            "e.g. method_episodes = { sparse = 50000 }",
        )
        return None
    section = SectionProblems(errs, "train")
    out: list[tuple[str, int]] = []
    ok = True
    for name, n in value.items():
        if name not in methods:
            errs.add(
                "T005",
                "train",
                "method_episodes",
                f"names {name!r}, which is not one of the task's methods",
                "the task runs " + ", ".join(methods),
            )
            ok = False
            continue
        v = collect(section, "method_episodes", n, EPISODES, what=name)
        if v is None:
            ok = False
        else:
            out.append((str(name), int(v)))
    return tuple(out) if ok else None


def learning_rate(lr: Any, errs: Errors) -> LearningRate | None:
    """A scheduled step size: ``inverse`` (over the global step) or ``visits`` (per
    state-action pair, alpha = max(floor, n^-omega))."""
    keys = {
        "inverse": {"schedule", "floor", "offset"},
        "visits": {"schedule", "floor", "omega"},
    }
    kind = lr.get("schedule") if isinstance(lr, dict) else None
    if kind not in keys or not set(lr) <= keys[kind]:
        errs.add("T004", "train", "learning_rate", f"must be {_LR_FORMS}, got {lr!r}")
        return None
    section = SectionProblems(errs, "train")
    floor_bounds = STEP_SIZE if kind == "inverse" else PROBABILITY
    default_floor = 0.01 if kind == "inverse" else 0.0
    floor = collect(
        section, "learning_rate", lr.get("floor", default_floor), floor_bounds, what="floor"
    )
    omega = collect(
        section,
        "learning_rate",
        lr.get("omega", 0.8),
        _OMEGA,
        what="omega",
        hint="n^-omega converges for omega in (1/2, 1] (Even-Dar and Mansour 2003)",
    )
    offset = collect(section, "learning_rate", lr.get("offset", 0), _OFFSET, what="offset")
    if floor is None or omega is None or offset is None:
        return None
    return LearningRate(kind, 1.0, float(floor), float(omega), int(offset))


def epsilon_schedule(e: Any, default: EpsilonSchedule, errs: Errors) -> EpsilonSchedule | None:
    """A linear (``start``, ``end``, ``fraction``) or GLIE (``schedule = "glie"``, ``c``)
    exploration schedule."""
    if isinstance(e, dict) and e.get("schedule") == "glie":
        c = e.get("c", 1.0)
        if set(e) <= {"schedule", "c"} and is_num(c) and c > 0:
            return EpsilonSchedule(1.0, 0.0, 0.0, "glie", float(c))
        errs.add(
            "T004",
            "train",
            "epsilon",
            f'must be {{ schedule = "glie", c = 1.0 }} with c > 0, got {e!r}',
            "GLIE: epsilon = min(1, c / n) after n visits of the state",
        )
        return None
    if (
        isinstance(e, dict)
        and set(e) <= {"start", "end", "fraction", "schedule", "first_step"}
        and e.get("schedule", "linear") == "linear"
        and all(is_num(v) and 0 <= v <= 1 for k, v in e.items() if k != "schedule")
    ):
        first = e.get("first_step")
        return EpsilonSchedule(
            float(e.get("start", default.start)),
            float(e.get("end", default.end)),
            float(e.get("fraction", default.fraction)),
            first_step=None if first is None else float(first),
        )
    errs.add(
        "T004",
        "train",
        "epsilon",
        "must be a probability, { start = 1.0, end = 0.05, fraction = 0.5 } (values in "
        '[0, 1]; first_step = 0.0 sets the first step\'s) or { schedule = "glie", c = 1.0 }',
    )
    return None
