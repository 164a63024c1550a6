"""The RL backend: everything that consumes a compiled spec and a finite MDP.

envs/      the finite-MDP record and its makers (grid world, Gymnasium toy text, yours)
tasks/     task files -> (finite MDP, spec, protocol)
product.py the product of SEMANTICS.md 6, on the tables
methods/   one module per reward method (its potentials, constants, learner); the registry
rewards.py one method's shaping on a spec (and on a product's states)
learners/  the Q-learning kernel (numba and reference engines), the tau-MDP,
           exact and sampled evaluation, value iteration for p*
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .envs import FiniteMDP, GridWorld, MDPError, finite_mdp, parse_ascii_map
    from .learners import Solution, solve_product
    from .methods import Constant, Method, Potentials, get_method, method_names, register
    from .product import Product, build_product
    from .rewards import Shaping, reward_tables
    from .tasks import (
        PAPER_TASKS,
        EpsilonSchedule,
        LearningRate,
        Task,
        TrainConfig,
        find_task,
        make_task,
    )

# name -> submodule that defines it, loaded on first access (PEP 562), so that reading
# the method registry (``sadsl train --help``) does not import numpy.
_LAZY = {
    "FiniteMDP": "envs",
    "GridWorld": "envs",
    "MDPError": "envs",
    "finite_mdp": "envs",
    "parse_ascii_map": "envs",
    "Solution": "learners",
    "solve_product": "learners",
    "Constant": "methods",
    "Method": "methods",
    "Potentials": "methods",
    "get_method": "methods",
    "method_names": "methods",
    "register": "methods",
    "Product": "product",
    "build_product": "product",
    "Shaping": "rewards",
    "reward_tables": "rewards",
    "PAPER_TASKS": "tasks",
    "EpsilonSchedule": "tasks",
    "LearningRate": "tasks",
    "Task": "tasks",
    "TrainConfig": "tasks",
    "find_task": "tasks",
    "make_task": "tasks",
}

__all__ = [
    "PAPER_TASKS",
    "Constant",
    "EpsilonSchedule",
    "FiniteMDP",
    "GridWorld",
    "LearningRate",
    "MDPError",
    "Method",
    "Potentials",
    "Product",
    "Shaping",
    "Solution",
    "Task",
    "TrainConfig",
    "build_product",
    "find_task",
    "finite_mdp",
    "get_method",
    "make_task",
    "method_names",
    "parse_ascii_map",
    "register",
    "reward_tables",
    "solve_product",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sadsl.rl' has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{module}"), name)
