"""The RL backend: everything that consumes a compiled spec and a finite MDP.

envs/      the finite-MDP record and its makers (grid world, Gymnasium toy text, yours)
tasks/     task files -> (finite MDP, spec, protocol)
product.py the product of SEMANTICS.md 6, on the tables
methods/   one module per reward method (its potentials, constants, learner); the registry
rewards.py one method's shaping on a spec (and on a product's states)
learners/  the Q-learning kernel (numba and reference engines), the tau-MDP,
           exact and sampled evaluation, value iteration for p*
solving.py p* of a task and the optimal first actions (``sadsl solve``)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..support.lazy import lazy_attributes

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
    "FiniteMDP": "sadsl.rl.envs",
    "GridWorld": "sadsl.rl.envs",
    "MDPError": "sadsl.rl.envs",
    "finite_mdp": "sadsl.rl.envs",
    "parse_ascii_map": "sadsl.rl.envs",
    "Solution": "sadsl.rl.learners",
    "solve_product": "sadsl.rl.learners",
    "Constant": "sadsl.rl.methods",
    "Method": "sadsl.rl.methods",
    "Potentials": "sadsl.rl.methods",
    "get_method": "sadsl.rl.methods",
    "method_names": "sadsl.rl.methods",
    "register": "sadsl.rl.methods",
    "Product": "sadsl.rl.product",
    "build_product": "sadsl.rl.product",
    "Shaping": "sadsl.rl.rewards",
    "reward_tables": "sadsl.rl.rewards",
    "PAPER_TASKS": "sadsl.rl.tasks",
    "EpsilonSchedule": "sadsl.rl.tasks",
    "LearningRate": "sadsl.rl.tasks",
    "Task": "sadsl.rl.tasks",
    "TrainConfig": "sadsl.rl.tasks",
    "find_task": "sadsl.rl.tasks",
    "make_task": "sadsl.rl.tasks",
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


__getattr__ = lazy_attributes(__name__, _LAZY, globals())
