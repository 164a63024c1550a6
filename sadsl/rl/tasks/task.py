"""A task: a compiled spec, a finite MDP whose labelling it reads, a horizon and a protocol.

:func:`make_task` builds one from Python objects (any :class:`~sadsl.rl.envs.FiniteMDP`);
task files build the same record (:mod:`sadsl.rl.tasks.files`).  Both check that the
spec reads only labelling variables the environment offers, with values inside the
spec's domains (:func:`label_problems`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from ...checks import MAX_NUMBER
from ...compile import CompiledSpec, compile_spec
from ...errors import Diagnostic, TaskError
from ...ir import Spec
from ...regions import Metric
from ...support.arguments import Arg, arg, check_instance
from ...support.values import HORIZON, TASK_CODES
from ..envs.mdp import FiniteMDP
from .config import TrainConfig

_HORIZON_ARG = Arg(
    "sadsl.make_task: argument 'horizon'",
    type_code=TASK_CODES[0],
    value_code=TASK_CODES[1],
    type_error=TaskError,
    value_error=TaskError,
)

__all__ = ["LabelProblem", "Task", "label_problems", "make_task", "start_problems"]

# (code, message, hint): a mismatch between a spec's variables and an MDP's labelling
LabelProblem = tuple[str, str, str]


@dataclass(frozen=True, eq=False)
class Task:
    """A loaded task.  ``compiled`` is computed from ``spec`` on first use (with the task's
    ``metric`` and ``region_distance``), so ``dataclasses.replace(task, spec=...)`` stays
    consistent.  ``env`` is the ``[env]`` table as read and ``overrides`` the keys that were
    set from outside the file (they are part of a run's record)."""

    name: str
    spec: Spec = field(repr=False)
    mdp: FiniteMDP = field(repr=False)
    horizon: int
    train: TrainConfig = field(default_factory=TrainConfig)
    metric: Metric = "l1"
    region_distance: str = "set"
    path: Path | None = None
    spec_path: Path | None = None
    env: Mapping[str, Any] = field(default_factory=dict, repr=False)
    overrides: tuple[Any, ...] = ()
    variants: tuple[TrainConfig, ...] = field(default=(), repr=False)
    warnings: tuple[Diagnostic, ...] = field(default=(), repr=False, compare=False)
    #: configurations the overrides cannot apply to: name -> why (left out of
    #: :attr:`configurations`; :meth:`configured` raises it)
    refused: Mapping[str, tuple[Diagnostic, ...]] = field(default_factory=dict, repr=False)

    @property
    def configurations(self) -> tuple[TrainConfig, ...]:
        """The protocols the task is run under: ``train`` (the ``[train]`` table) first,
        then each ``[configurations.NAME]`` table (docs/tasks.md, "Configurations")."""
        rest = tuple(c for c in self.variants if c.name != self.train.name)
        return (self.train, *rest)

    def configured(self, name: str) -> Task:
        """The task under its configuration ``name`` (its ``train`` replaced); a
        configuration the overrides cannot apply to raises why (a TaskError)."""
        if name in self.refused:
            raise TaskError(list(self.refused[name]))
        for cfg in self.configurations:
            if cfg.name == name:
                return self if cfg is self.train else dataclasses.replace(self, train=cfg)
        known = ", ".join(c.name for c in self.configurations)
        raise TaskError.single(
            "T005",
            f"task {self.name!r} has no configuration {name!r}",
            hint=f"its configurations are {known}",
        )

    @cached_property
    def compiled(self) -> CompiledSpec:
        return compile_spec(
            self.spec,
            metric=self.metric,
            region_distance=self.region_distance,  # type: ignore[arg-type]
        )


def label_problems(compiled: CompiledSpec, mdp: FiniteMDP) -> list[LabelProblem]:
    """Every spec variable must be a label of the MDP whose values lie in its domain."""
    out: list[LabelProblem] = []
    offered = ", ".join(mdp.label_names) or "no labels"
    kinds = dict(zip(mdp.label_names, mdp.label_kinds, strict=True))
    for v in compiled.space.variables:
        if v.name not in kinds:
            out.append(
                (
                    "T008",
                    f"the spec's variable '{v.name}' is not a label of the environment "
                    f"{mdp.name!r}",
                    f"the environment offers {offered}",
                )
            )
            continue
        if v.kind == "int" and kinds[v.name] != "int":
            out.append(
                (
                    "T008",
                    f"the spec's variable '{v.name}' is an int, but the environment's label "
                    "takes non-integer values",
                    f"declare var {v.name} : real [...]",
                )
            )
            continue
        col = mdp.label(v.name)
        lo, hi = float(col.min()), float(col.max())
        if lo < v.lo or hi > v.hi:
            shown = f"{_num(lo)}..{_num(hi)}"
            wide = max(abs(lo), abs(hi)) > MAX_NUMBER
            out.append(
                (
                    "T010",
                    f"the environment's label {v.name} takes values {shown}, outside the spec's "
                    f"domain {v.name} : {v.kind} [{_num(v.lo)}, {_num(v.hi)}]",
                    f"a spec's numbers lie within -10^15 .. 10^15 (E203), so no domain covers "
                    f"these values: rescale the label {v.name} in the environment"
                    if wide
                    else f"declare var {v.name} : {v.kind} [{_num(min(lo, v.lo))}, "
                    f"{_num(max(hi, v.hi))}] in the spec",
                )
            )
    return out


def start_problems(mdp: FiniteMDP) -> list[LabelProblem]:
    """Warnings (W401) about start states that no action can leave (a start walled in)."""
    out: list[LabelProblem] = []
    for s in mdp.start_states.tolist():
        moves = (mdp.successors[s] != s) & (mdp.probabilities[s] > 0)
        if mdp.terminal[s] or moves.any():
            continue
        where = ", ".join(f"{k} = {_num(v)}" for k, v in mdp.valuation(s).items())
        out.append(
            (
                "W401",
                f"the start state ({where}) cannot be left: every action keeps the agent "
                "there (it is walled in), so the task is decided by that state alone",
                "move the start or open a wall next to it (sadsl solve shows p*)",
            )
        )
    return out


def _num(x: float | int | Any) -> str:
    f = float(x)
    return str(int(f)) if math.isfinite(f) and f == int(f) else repr(f)


def make_task(
    spec: Spec,
    mdp: FiniteMDP,
    horizon: int,
    *,
    train: TrainConfig | None = None,
    name: str = "task",
    metric: Metric = "l1",
    region_distance: str = "set",
) -> Task:
    """A task from a checked spec and any finite MDP (docs/tasks.md, "Your own MDP").

    Raises :class:`~sadsl.errors.TaskError` when the spec reads a variable the MDP does
    not label, or a label's values fall outside the variable's domain.
    """
    check_instance(
        arg("sadsl.make_task", "mdp"), mdp, FiniteMDP, "a FiniteMDP", "build one: sadsl.finite_mdp"
    )
    steps = HORIZON.check(_HORIZON_ARG, horizon)
    task = Task(name, spec, mdp, steps, train or TrainConfig(), metric, region_distance)
    problems = label_problems(task.compiled, mdp)
    if problems:
        raise TaskError([Diagnostic("error", c, m, None, h) for c, m, h in problems])
    return task
