"""The learner of a method: the one it names (the tau-MDP), or Q-learning on its shaping."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from ..methods import Method
from ..product import Product
from ..rewards import reward_tables
from ..tasks import Task, TrainConfig
from .base import Learner
from .counterfactual import make_cf_engine
from .qlearning import QLearner

__all__ = ["LEARNERS", "make_learner"]

Build = Callable[[Task, Product, TrainConfig, int, str], Learner]


def _taumdp(
    task: Task, product: Product, train: TrainConfig, episodes: int, engine: str
) -> Learner:
    from .taumdp import TauLearner  # loaded only for the method that names it

    return TauLearner(task, product, train, episodes, engine)


#: A method's ``learner`` key -> how to build that learner.
LEARNERS: dict[str, Build] = {"taumdp": _taumdp}


def make_learner(
    method: Method, task: Task, product: Product, train: TrainConfig, episodes: int, engine: str
) -> Learner:
    """Check that ``method`` applies to ``task``, then build the learner of one run (for
    the automaton methods with ``time_in_state = "auto"`` resolved for the product,
    :meth:`Product.time_in_state`; the tau-MDP's rewards read the clock, so there
    ``"auto"`` keeps time in the state)."""
    if method.check is not None:
        method.check(task)
    if method.learner is not None:
        if train.time_in_state == "auto":
            train = dataclasses.replace(train, time_in_state=True)
        return LEARNERS[method.learner](task, product, train, episodes, engine)
    train = dataclasses.replace(train, time_in_state=product.time_in_state(train.time_in_state))
    rewards = reward_tables(product, method, train)
    make = make_cf_engine if train.counterfactual else None  # CRM (kernel_cf.py)
    return QLearner(product, rewards, train, episodes, engine, make)
