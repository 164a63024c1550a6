"""``taumdp``: the tau-MDP baseline (Aksaray et al. 2016), a learner on state histories.

It does not shape the product: it brings its own learner
(:class:`sadsl.rl.learners.taumdp.TauLearner`) and applies only to objectives
``F[0,T] Phi`` / ``G[0,T] Phi`` with a bounded Phi (SEMANTICS.md D4.4, docs/taumdp.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import Method

if TYPE_CHECKING:
    from ..learners.base import Learner
    from ..product import Product
    from ..tasks import Task, TrainConfig

__all__ = ["METHOD"]


def learner(
    task: Task, product: Product, train: TrainConfig, episodes: int, engine: str
) -> Learner:
    from ..learners.taumdp import TauLearner

    return TauLearner(task, product, train, episodes, engine)


def check(task: Task) -> None:
    """Raise NotApplicableError unless the objective is F[0,T] Phi / G[0,T] Phi (T014)
    and the protocol uses only the options its own Q-learning has (T100)."""
    from ...logic.tau import tau_shape
    from ..learners.taumdp.learner import check_options

    tau_shape(task.spec, task.name)
    check_options(task.name, task.train)


METHOD = Method(
    name="taumdp",
    label="tau-MDP (Aksaray et al. 2016)",
    summary="Aksaray et al. 2016: Q-learning on histories of tau states (F[0,T]/G[0,T] formulas)",
    rank=3,
    learner=learner,
    check=check,
)
