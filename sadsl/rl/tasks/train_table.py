"""The ``[train]`` section of a task file: the protocol, validated key by key."""

from __future__ import annotations

import re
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
from .config import EpsilonSchedule, LearningRate, Methods, TrainConfig
from .located import Errors, SectionProblems
from .schedules import epsilon_schedule, learning_rate, method_episodes

__all__ = [
    "CONFIGURATION_KEYS",
    "NAME",
    "TRAIN_KEYS",
    "configuration_keys",
    "load_train",
    "train_keys",
]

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
        "terminate_on_reject",
        "time_in_state",
        "failure_potential",
        "timeout",
        "methods",
        "learner",
        "configuration",
        "method_episodes",
        "acceptance",
        "ties",
        "update",
        "potential",
        "counterfactual",
    }
)

_INT_BOUNDS = {"episodes": EPISODES, "eval_rollouts": ROLLOUTS}
#: The keys that take one of a few words: key -> (the words, what each means).
_CHOICES: dict[str, tuple[tuple[str, ...], str]] = {
    "learner": (("q", "double"), '"q": Q-learning; "double": Double Q-learning (two tables)'),
    "failure_potential": (("zero", "reject"), "the potential of failed terminations"),
    "acceptance": (
        ("terminal", "every_step"),
        '"terminal": the episode ends on acceptance, d_max paid once; "every_step": the '
        "authors' code, acceptance goes on and pays d_max per step",
    ),
    "ties": (("random", "first"), "greedy ties: uniformly at random, or the lowest action"),
    "update": (
        ("standard", "authors"),
        '"authors": Q += alpha (r + gamma (max Q\' - Q)) (SEMANTICS.md 5.6)',
    ),
    "potential": (("exact", "authors"), "the symbolic potential: SEMANTICS.md D3.4 or D3.5"),
}
#: Keys a ``[configurations.NAME]`` table may change (everything but the seeds, the
#: methods and the name: a configuration is compared with the others on the same runs).
CONFIGURATION_KEYS = TRAIN_KEYS - {"seeds", "methods", "configuration"}
NAME = re.compile(r"[A-Za-z0-9_-]{1,100}")  # part of a directory name under runs/


def _constant_keys(methods: Methods) -> frozenset[str]:
    return frozenset(c.name for m in methods.values() for c in m.constants)


def train_keys(methods: Methods) -> frozenset[str]:
    """The keys of ``[train]``: :data:`TRAIN_KEYS` and the constants of ``methods``."""
    return TRAIN_KEYS | _constant_keys(methods)


def configuration_keys(methods: Methods) -> frozenset[str]:
    """The keys a configuration may change: :data:`CONFIGURATION_KEYS` and the constants."""
    return CONFIGURATION_KEYS | _constant_keys(methods)


def load_train(t: Mapping[str, Any], errs: Errors, methods: Methods) -> TrainConfig:
    """The protocol from ``[train]``; defaults for missing keys (docs/tasks.md).  The
    methods a task may run, and their constants, are those of ``methods``."""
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
        if isinstance(c, str) and NAME.fullmatch(c):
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
    constants: dict[str, float] = {}
    for method in methods.values():
        for const in method.constants:
            value = (
                collect(section, const.name, t[const.name], const.bounds)
                if const.name in t
                else const.default
            )
            if value is not None:
                constants[const.name] = float(value)
    vals["constants"] = tuple(sorted(constants.items()))
    flag("terminate_on_reject")
    flag("counterfactual")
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
    for key, (words, meaning) in _CHOICES.items():
        if key not in t:
            continue
        if t[key] in words:
            vals[key] = t[key]
        else:
            shown = " or ".join(f'"{w}"' for w in words)
            errs.add("T005", "train", key, f"must be {shown}, got {t[key]!r}", meaning)
    if vals.get("update") == "authors" and vals.get("learner", d.learner) != "q":
        errs.add(
            "T005",
            "train",
            "update",
            'the authors\' update is plain Q-learning: it cannot go with learner = "double"',
        )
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
    timeless = t.get("time_in_state", d.time_in_state) is False
    if vals.get("update") == "authors" and not timeless:
        errs.add(
            "T005",
            "train",
            "update",
            "the authors' update bootstraps on every step: it needs time_in_state = false "
            "(their states are (s, q))",
        )
    if vals.get("acceptance") == "every_step" and vals.get("timeout", d.timeout) != "bootstrap":
        errs.add(
            "T005",
            "train",
            "acceptance",
            'acceptance that goes on needs timeout = "bootstrap" (and time_in_state = false)',
            "an accepted run still runs to the time-out, which must not read as a failure",
        )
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
            known = tuple(methods)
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
    if "method_episodes" in t:
        budgets = method_episodes(t["method_episodes"], vals.get("methods", d.methods), errs)
        if budgets is not None:
            vals["method_episodes"] = budgets
    if "learning_rate" in t:
        lr = t["learning_rate"]
        if is_num(lr) and 0 < lr <= 1:
            vals["learning_rate"] = LearningRate("constant", float(lr))
        else:
            rate = learning_rate(lr, errs)
            if rate is not None:
                vals["learning_rate"] = rate
    if "epsilon" in t:
        e = t["epsilon"]
        if is_num(e) and 0 <= e <= 1:
            vals["epsilon"] = EpsilonSchedule(float(e), float(e), 0.0)
        else:
            eps = epsilon_schedule(e, d.epsilon, errs)
            if eps is not None:
                vals["epsilon"] = eps
    return TrainConfig(**{**d.__dict__, **vals})
