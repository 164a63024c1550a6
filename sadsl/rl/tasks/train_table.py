"""The ``[train]`` section of a task file: the protocol, validated key by key."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...support.values import (
    EPISODES,
    NON_NEGATIVE_INT,
    POSITIVE_INT,
    ROLLOUTS,
    Bounds,
    collect,
    collect_flag,
)
from ..envs.base import is_int
from ..envs.base import is_number as is_num
from ..methods import method_names
from .config import EpsilonSchedule, LearningRate, TrainConfig
from .located import Errors, SectionProblems

__all__ = ["TRAIN_KEYS", "load_train"]

TRAIN_KEYS = frozenset(
    {
        "episodes",
        "eval_every",
        "eval_rollouts",
        "seeds",
        "learning_rate",
        "epsilon",
        "discount",
        "d_max",
        "q_init",
        "reward_scale",
        "kappa",
        "beta",
        "terminate_on_reject",
        "time_in_state",
        "failure_potential",
        "timeout",
        "methods",
    }
)

_INT_BOUNDS = {"episodes": EPISODES, "eval_rollouts": ROLLOUTS}


def load_train(t: Mapping[str, Any], errs: Errors) -> TrainConfig:
    """The protocol from ``[train]``; defaults for missing keys (docs/tasks.md)."""
    d = TrainConfig()
    vals: dict[str, Any] = {}

    section = SectionProblems(errs, "train")

    def positive_int(key: str, allow_zero: bool = False) -> None:
        if key in t:
            least = NON_NEGATIVE_INT if allow_zero else POSITIVE_INT
            v = collect(section, key, t[key], _INT_BOUNDS.get(key, least))
            if v is not None:
                vals[key] = v

    def number(key: str, lo: float | None = None, hi: float | None = None) -> None:
        if key in t:
            v = collect(section, key, t[key], Bounds(lo, hi))
            if v is not None:
                vals[key] = v

    def flag(key: str) -> None:
        if key in t:
            v = collect_flag(section, key, t[key])
            if v is not None:
                vals[key] = v

    positive_int("episodes")
    positive_int("eval_every")
    positive_int("eval_rollouts")
    number("discount", 0.0, 1.0)
    number("d_max", 0.0)
    number("q_init")
    number("reward_scale", 0.0)
    number("kappa", 0.0)
    number("beta", 0.0)
    flag("terminate_on_reject")
    flag("time_in_state")
    if "failure_potential" in t:
        if t["failure_potential"] not in ("zero", "reject"):
            bad = t["failure_potential"]
            errs.add(
                "T005", "train", "failure_potential", f'must be "zero" or "reject", got {bad!r}'
            )
        else:
            vals["failure_potential"] = t["failure_potential"]
    if "timeout" in t:
        if t["timeout"] not in ("terminal", "bootstrap"):
            msg = f'must be "terminal" or "bootstrap", got {t["timeout"]!r}'
            errs.add("T005", "train", "timeout", msg)
        elif t["timeout"] == "bootstrap" and t.get("time_in_state", True):
            errs.add(
                "T005",
                "train",
                "timeout",
                "bootstrapping at the time-out needs "
                "time_in_state = false (with time in the state there is no next step)",
            )
        else:
            vals["timeout"] = t["timeout"]
    if "seeds" in t:
        s = t["seeds"]
        if not isinstance(s, list) or not s or not all(is_int(x) and x >= 0 for x in s):
            errs.add("T004", "train", "seeds", "must be a non-empty list of non-negative integers")
        elif len(set(s)) != len(s):
            errs.add("T005", "train", "seeds", f"repeats a seed: {s}", "each seed is one run")
        else:
            vals["seeds"] = tuple(s)
    if "methods" in t:
        m = t["methods"]
        if not isinstance(m, list) or not m or not all(isinstance(x, str) for x in m):
            errs.add("T004", "train", "methods", "must be a non-empty list of method names")
        else:
            known = method_names()
            bad = [x for x in m if x not in known]
            if bad:
                errs.add(
                    "T005",
                    "train",
                    "methods",
                    f"unknown method(s) {', '.join(bad)}",
                    "methods are " + ", ".join(known),
                )
            else:
                vals["methods"] = tuple(m)
    if "learning_rate" in t:
        lr = t["learning_rate"]
        if is_num(lr) and 0 < lr <= 1:
            vals["learning_rate"] = LearningRate("constant", float(lr))
        elif (
            isinstance(lr, dict)
            and lr.get("schedule") == "inverse"
            and set(lr) <= {"schedule", "floor"}
        ):
            floor = lr.get("floor", 0.01)
            if not is_num(floor) or not 0 < floor <= 1:
                errs.add(
                    "T004", "train", "learning_rate", f"floor must be in (0, 1], got {floor!r}"
                )
            else:
                vals["learning_rate"] = LearningRate("inverse", 1.0, float(floor))
        else:
            errs.add(
                "T004",
                "train",
                "learning_rate",
                f"must be a number in (0, 1] or "
                f'{{ schedule = "inverse", floor = 0.01 }}, got {lr!r}',
            )
    if "epsilon" in t:
        e = t["epsilon"]
        if is_num(e) and 0 <= e <= 1:
            vals["epsilon"] = EpsilonSchedule(float(e), float(e), 0.0)
        elif (
            isinstance(e, dict)
            and set(e) <= {"start", "end", "fraction"}
            and all(is_num(v) and 0 <= v <= 1 for v in e.values())
        ):
            vals["epsilon"] = EpsilonSchedule(
                float(e.get("start", d.epsilon.start)),
                float(e.get("end", d.epsilon.end)),
                float(e.get("fraction", d.epsilon.fraction)),
            )
        else:
            errs.add(
                "T004",
                "train",
                "epsilon",
                "must be a probability or "
                "{ start = 1.0, end = 0.05, fraction = 0.5 } (values in [0, 1])",
            )
    return TrainConfig(**{**d.__dict__, **vals})
