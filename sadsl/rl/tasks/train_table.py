"""The ``[train]`` section of a task file: the protocol, validated key by key."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from typing import Any

from ...errors import Diagnostic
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

__all__ = ["CONFIGURATION_KEYS", "TRAIN_KEYS", "Refused", "load_configurations", "load_train"]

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
        "method_episodes",
        "acceptance",
        "ties",
        "update",
        "potential",
        "counterfactual",
    }
)

_INT_BOUNDS = {"episodes": EPISODES, "eval_rollouts": ROLLOUTS}
_OMEGA = Bounds(0.5, 1.0, lo_open=True)
_OFFSET = Bounds(0, 10**9, integer=True)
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
    if "method_episodes" in t:
        budgets = _method_episodes(t["method_episodes"], vals.get("methods", d.methods), errs)
        if budgets is not None:
            vals["method_episodes"] = budgets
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
    'a number in (0, 1], { schedule = "inverse", floor = 0.01, offset = 0 } or '
    '{ schedule = "visits", omega = 0.8, floor = 0.0 }'
)


def _method_episodes(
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


def _learning_rate(lr: Any, errs: Errors) -> LearningRate | None:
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


#: name -> why the overrides cannot apply to that configuration (its diagnostics)
Refused = dict[str, tuple[Diagnostic, ...]]


def load_configurations(
    configs: Any,
    train_t: Mapping[str, Any],
    base: TrainConfig,
    errs: Errors,
    overrides: Mapping[str, Any] | None = None,
) -> tuple[tuple[TrainConfig, ...], Refused]:
    """The ``[configurations.NAME]`` tables: each is ``[train]`` with its keys changed,
    validated as ``[train]`` is; the base configuration comes first.  ``overrides`` (the
    ``train.KEY`` values set from outside the file, ``--set``) apply on top of every
    configuration: the user's explicit value wins over the table's (and a new episode
    budget replaces the per-method ones unless those are overridden too).  A
    configuration that is valid as written but not with the overrides (``--set
    train.learner="double"`` against the authors' Q-learning) is *refused*, not an error of
    the file: it is left out, and choosing it raises its diagnostics
    (:meth:`~sadsl.rl.tasks.Task.configured`)."""
    refused: Refused = {}
    if configs is None:
        return (base,), refused
    if not isinstance(configs, dict):
        errs.add("T004", "configurations", None, "must be tables [configurations.NAME]")
        return (base,), refused
    forced = dict(overrides or {})
    if "episodes" in forced and "method_episodes" not in forced:
        forced["method_episodes"] = {}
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
        as_written = dict(merged)
        merged |= {k: v for k, v in forced.items() if k in CONFIGURATION_KEYS}
        own = {k: v for k, v in table.items() if k not in forced}
        probe = Errors(errs.where, tuple(errs.overridden.values()))
        cfg = load_train(merged, _Renamed(probe, section, own))
        if probe.diags and merged != as_written:
            clean = Errors(errs.where)
            load_train(as_written, _Renamed(clean, section, table))
            if not clean.diags:  # the overrides, not the file, make it invalid
                refused[name] = tuple(probe.diags)
                continue
        errs.diags.extend(probe.diags)
        if len(errs.diags) == before:
            out.append(dataclasses.replace(cfg, name=name))
    return tuple(out), refused
