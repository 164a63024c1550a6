"""``taumdp``: the tau-MDP baseline (Aksaray et al. 2016), a learner on state histories.

It does not shape the product: it names its own learner (``"taumdp"``,
:class:`sadsl.rl.learners.taumdp.TauLearner`) and applies only to objectives
``F[0,T] Phi`` / ``G[0,T] Phi`` with a bounded Phi (SEMANTICS.md D4.4, docs/taumdp.md).
"""

from __future__ import annotations

from collections.abc import Callable
from operator import attrgetter
from typing import TYPE_CHECKING, Protocol

from ...errors import Diagnostic, NotApplicableError
from ...support.values import MAGNITUDE
from .base import Constant, Method

if TYPE_CHECKING:
    from ...ir import Spec

__all__ = ["BETA", "METHOD", "check_options"]

#: beta of the log-sum-exp robustness reward (Aksaray et al. 2016)
BETA = Constant("beta", 50.0, MAGNITUDE, "the tau-MDP's log-sum-exp constant")


#: (what the tau-MDP's own Q-learning does not have, the protocol's attribute, whether
#: its value asks for it)
_UNSUPPORTED: tuple[tuple[str, str, Callable[[object], bool]], ...] = (
    ('learner = "double"', "learner", lambda v: v != "q"),
    ('learning_rate = { schedule = "visits" }', "learning_rate.kind", lambda v: v == "visits"),
    ('epsilon = { schedule = "glie" }', "epsilon.kind", lambda v: v == "glie"),
    ('q_init = "optimistic"', "q_init", lambda v: v == "optimistic"),
    ('timeout = "bootstrap"', "timeout", lambda v: v == "bootstrap"),
    ('acceptance = "every_step"', "acceptance", lambda v: v != "terminal"),
    ('ties = "first"', "ties", lambda v: v != "random"),
    ('update = "authors"', "update", lambda v: v != "standard"),
    ("a learning-rate offset", "learning_rate.offset", lambda v: v != 0),
    ("epsilon first_step", "epsilon.first_step", lambda v: v is not None),
    ("counterfactual updates (it has no automaton locations)", "counterfactual", bool),
)


class _Task(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def spec(self) -> Spec: ...
    @property
    def train(self) -> object: ...


def check_options(name: str, train: object) -> None:
    """Raise NotApplicableError (T100) for the learner options the tau-MDP's own
    Q-learning does not have (it would otherwise ignore them)."""
    unsupported = [what for what, key, used in _UNSUPPORTED if used(attrgetter(key)(train))]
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
