"""``taumdp``: the tau-MDP baseline (Aksaray et al. 2016), a learner on state histories.

It does not shape the product: it names its own learner (``"taumdp"``,
:class:`sadsl.rl.learners.taumdp.TauLearner`) and applies only to objectives
``F[0,T] Phi`` / ``G[0,T] Phi`` with a bounded Phi (SEMANTICS.md D4.4, docs/taumdp.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from ...errors import Diagnostic, NotApplicableError
from ...support.values import MAGNITUDE
from .base import Constant, Method

if TYPE_CHECKING:
    from ...ir import Spec

__all__ = ["BETA", "METHOD", "Options", "check_options"]

#: beta of the log-sum-exp robustness reward (Aksaray et al. 2016)
BETA = Constant("beta", 50.0, MAGNITUDE, "the tau-MDP's log-sum-exp constant")


class _Schedule(Protocol):
    @property
    def kind(self) -> str: ...


class _Rate(_Schedule, Protocol):
    @property
    def offset(self) -> int: ...


class _Exploration(_Schedule, Protocol):
    @property
    def first_step(self) -> float | None: ...


class Options(Protocol):
    """The learner options of a training protocol that the tau-MDP checks."""

    @property
    def learner(self) -> str: ...
    @property
    def learning_rate(self) -> _Rate: ...
    @property
    def epsilon(self) -> _Exploration: ...
    @property
    def q_init(self) -> float | str: ...
    @property
    def timeout(self) -> str: ...
    @property
    def acceptance(self) -> str: ...
    @property
    def ties(self) -> str: ...
    @property
    def update(self) -> str: ...
    @property
    def counterfactual(self) -> bool: ...


class _Task(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def spec(self) -> Spec: ...
    @property
    def train(self) -> Options: ...


def check_options(name: str, train: Options) -> None:
    """Raise NotApplicableError (T100) for the learner options the tau-MDP's own
    Q-learning does not have (it would otherwise ignore them)."""
    unsupported = [
        what
        for what, used in (
            ('learner = "double"', train.learner != "q"),
            ('learning_rate = { schedule = "visits" }', train.learning_rate.kind == "visits"),
            ('epsilon = { schedule = "glie" }', train.epsilon.kind == "glie"),
            ('q_init = "optimistic"', train.q_init == "optimistic"),
            ('timeout = "bootstrap"', train.timeout == "bootstrap"),
            ('acceptance = "every_step"', train.acceptance != "terminal"),
            ('ties = "first"', train.ties != "random"),
            ('update = "authors"', train.update != "standard"),
            ("a learning-rate offset", train.learning_rate.offset != 0),
            ("epsilon first_step", train.epsilon.first_step is not None),
            ("counterfactual updates (it has no automaton locations)", train.counterfactual),
        )
        if used
    ]
    if unsupported:
        raise NotApplicableError(
            [
                Diagnostic(
                    "error",
                    "T100",
                    f"the tau-MDP learner of task '{name}' has no " + ", no ".join(unsupported),
                    None,
                    "these options are for the automaton methods (sparse, symbolic, "
                    "lavaei); run the tau-MDP with plain Q-learning",
                )
            ]
        )


def check(task: _Task) -> None:
    """Raise NotApplicableError unless the objective is F[0,T] Phi / G[0,T] Phi (T014)
    and the protocol uses only the options its own Q-learning has (T100)."""
    from ...logic.tau import tau_shape

    tau_shape(task.spec, task.name)
    check_options(task.name, task.train)


METHOD = Method(
    name="taumdp",
    label="tau-MDP (Aksaray et al. 2016)",
    summary="Aksaray et al. 2016: Q-learning on histories of tau states (F[0,T]/G[0,T] formulas)",
    rank=3,
    learner="taumdp",
    check=check,
    constants=(BETA,),
)
