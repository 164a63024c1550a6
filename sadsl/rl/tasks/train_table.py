"""The ``[train]`` section of a task file: the protocol, validated key by key."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from typing import Any

from ...support.values import (
    EPISODES,
    NON_NEGATIVE_INT,
    POSITIVE_INT,
    PROBABILITY,
    ROLLOUTS,
    STEP_SIZE,
    Bounds,
    collect,
    collect_flag,
)
from ..envs.base import is_int
from ..envs.base import is_number as is_num
from ..methods import method_names
from .config import EpsilonSchedule, LearningRate, TrainConfig
from .located import Errors, SectionProblems

__all__ = ["CONFIGURATION_KEYS", "TRAIN_KEYS", "load_configurations", "load_train"]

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
        "learner",
        "configuration",
    }
)

_INT_BOUNDS = {"episodes": EPISODES, "eval_rollouts": ROLLOUTS}
_OMEGA = Bounds(0.5, 1.0, lo_open=True)
#: Keys a ``[configurations.NAME]`` table may change (everything but the seeds, the
#: methods and the name: a configuration is compared with the others on the same runs).
CONFIGURATION_KEYS = TRAIN_KEYS - {"seeds", "methods", "configuration"}
_NAME = re.compile(r"[A-Za-z0-9_-]{1,100}")  # part of a directory name under runs/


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
            v = collect(section, key, t[key], Bounds.real(lo, hi))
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
    if t.get("q_init") == "optimistic":
        vals["q_init"] = "optimistic"
    elif "q_init" in t and (
        isinstance(t["q_init"], bool) or not isinstance(t["q_init"], int | float)
    ):  # a number (NaN included) goes to number(): one message for every number
        errs.add(
            "T004", "train", "q_init", f'must be a number or "optimistic", got {t["q_init"]!r}'
        )
    else:
        number("q_init")
    if "configuration" in t:
        c = t["configuration"]
        if isinstance(c, str) and _NAME.fullmatch(c):
            vals["name"] = c
        else:
            errs.add(
                "T004",
                "train",
                "configuration",
                f"must be a name of at most 100 letters, digits, '_', '-', got {c!r}",
                "the name becomes part of file names under runs/",
            )
    number("reward_scale", 0.0)
    number("kappa", 0.0)
    number("beta", 0.0)
    flag("terminate_on_reject")
    if "time_in_state" in t:
        if t["time_in_state"] == "auto" or isinstance(t["time_in_state"], bool):
            vals["time_in_state"] = t["time_in_state"]
        else:
            errs.add(
                "T004",
                "train",
                "time_in_state",
                f'must be true, false or "auto", got {t["time_in_state"]!r}',
            )
    if "learner" in t:
        if t["learner"] not in ("q", "double"):
            errs.add(
                "T005",
                "train",
                "learner",
                f'must be "q" or "double", got {t["learner"]!r}',
                '"q": Q-learning; "double": Double Q-learning (two tables)',
            )
        else:
            vals["learner"] = t["learner"]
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
        elif t["timeout"] == "bootstrap" and t.get("time_in_state", True) is not False:
            errs.add(
                "T005",
                "train",
                "timeout",
                "bootstrapping at the time-out needs "
                "time_in_state = false (with time in the state there is no next step; "
                '"auto" may keep it)',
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
            elif len(set(m)) < len(m):
                errs.add("T005", "train", "methods", f"repeats a method: {m}", "each is one run")
            else:
                vals["methods"] = tuple(m)
    if "learning_rate" in t:
        lr = t["learning_rate"]
        if is_num(lr) and 0 < lr <= 1:
            vals["learning_rate"] = LearningRate("constant", float(lr))
        else:
            rate = _learning_rate(lr, errs)
            if rate is not None:
                vals["learning_rate"] = rate
    if "epsilon" in t:
        e = t["epsilon"]
        if is_num(e) and 0 <= e <= 1:
            vals["epsilon"] = EpsilonSchedule(float(e), float(e), 0.0)
        else:
            eps = _epsilon(e, d.epsilon, errs)
            if eps is not None:
                vals["epsilon"] = eps
    return TrainConfig(**{**d.__dict__, **vals})


_LR_FORMS = (
    'a number in (0, 1], { schedule = "inverse", floor = 0.01 } or '
    '{ schedule = "visits", omega = 0.8, floor = 0.0 }'
)


def _learning_rate(lr: Any, errs: Errors) -> LearningRate | None:
    """A scheduled step size: ``inverse`` (over the global step) or ``visits`` (per
    state-action pair, alpha = max(floor, n^-omega))."""
    keys = {"inverse": {"schedule", "floor"}, "visits": {"schedule", "floor", "omega"}}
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
    if floor is None or omega is None:
        return None
    return LearningRate(kind, 1.0, float(floor), float(omega))


def _epsilon(e: Any, default: EpsilonSchedule, errs: Errors) -> EpsilonSchedule | None:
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
        and set(e) <= {"start", "end", "fraction", "schedule"}
        and e.get("schedule", "linear") == "linear"
        and all(is_num(v) and 0 <= v <= 1 for k, v in e.items() if k != "schedule")
    ):
        return EpsilonSchedule(
            float(e.get("start", default.start)),
            float(e.get("end", default.end)),
            float(e.get("fraction", default.fraction)),
        )
    errs.add(
        "T004",
        "train",
        "epsilon",
        "must be a probability, { start = 1.0, end = 0.05, fraction = 0.5 } (values in "
        '[0, 1]) or { schedule = "glie", c = 1.0 }',
    )
    return None


class _Renamed(Errors):
    """The problems of a ``[configurations.NAME]`` table: those of its own keys, located
    in it (the keys it inherits from ``[train]`` were reported there)."""

    def __init__(self, errs: Errors, section: str, own: Mapping[str, Any]) -> None:
        self.errs, self.section, self.own = errs, section, own
        self.diags = errs.diags

    def add(
        self, code: str, section: str | None, key: str | None, msg: str, hint: str | None = None
    ) -> None:
        if key is None or key in self.own:
            self.errs.add(code, self.section, key, msg, hint)


def load_configurations(
    configs: Any, train_t: Mapping[str, Any], base: TrainConfig, errs: Errors
) -> tuple[TrainConfig, ...]:
    """The ``[configurations.NAME]`` tables: each is ``[train]`` with its keys changed,
    validated as ``[train]`` is; the base configuration comes first."""
    if configs is None:
        return (base,)
    if not isinstance(configs, dict):
        errs.add("T004", "configurations", None, "must be tables [configurations.NAME]")
        return (base,)
    out = [base]
    for name, table in configs.items():
        section = f"configurations.{name}"
        if not _NAME.fullmatch(name):
            errs.add(
                "T004",
                section,
                None,
                f"a configuration is named by at most 100 letters, digits, '_', '-', got {name!r}",
            )
            continue
        if name == base.name:
            errs.add(
                "T005",
                section,
                None,
                f"repeats the name of the [train] configuration {base.name!r}",
                'name the [train] table\'s configuration with configuration = "..."',
            )
            continue
        if not isinstance(table, dict):
            errs.add("T004", section, None, "must be a table of [train] keys")
            continue
        before = len(errs.diags)
        for key in table:
            if key not in CONFIGURATION_KEYS:
                hint = (
                    "a configuration shares the seeds, the methods and the runs of [train]"
                    if key in TRAIN_KEYS
                    else "known keys: " + ", ".join(sorted(CONFIGURATION_KEYS))
                )
                errs.add("T002", section, key, "unknown key" if key not in TRAIN_KEYS
                         else "cannot be set per configuration", hint)  # fmt: skip
        merged = {k: v for k, v in train_t.items() if k != "configuration"} | {
            k: v for k, v in table.items() if k in CONFIGURATION_KEYS
        }
        cfg = load_train(merged, _Renamed(errs, section, table))
        if len(errs.diags) == before:
            out.append(dataclasses.replace(cfg, name=name))
    return tuple(out)
