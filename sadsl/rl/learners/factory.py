"""The learner of a method: its own (the tau-MDP), or Q-learning on its reward tables."""

from __future__ import annotations

import dataclasses

from ..methods import Method
from ..product import Product
from ..rewards import reward_tables
from ..tasks import Task, TrainConfig
from .base import Learner
from .counterfactual import make_cf_engine
from .qlearning import QLearner

__all__ = ["make_learner"]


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
        return method.learner(task, product, train, episodes, engine)
    train = dataclasses.replace(train, time_in_state=product.time_in_state(train.time_in_state))
    rewards = reward_tables(product, method.name, train)
    make = make_cf_engine if train.counterfactual else None  # CRM (kernel_cf.py)
    return QLearner(product, rewards, train, episodes, engine, make)
