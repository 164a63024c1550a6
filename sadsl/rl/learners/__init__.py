"""Learners on the product tables: the Q-learning kernel and its two engines, the tau-MDP,
exact and sampled evaluation, and value iteration for p*."""

from __future__ import annotations

from .base import Learner
from .evaluate import (
    TIE_POOL,
    EvalTables,
    eval_tables,
    exact_acceptance,
    greedy_policy,
    policy_q,
    sampled_acceptance,
    wilson,
)
from .qlearning import ENGINES, Engine, KernelInputs, QLearner, kernel_inputs, make_engine
from .solve import Solution, solve_product

__all__ = [
    "ENGINES",
    "TIE_POOL",
    "Engine",
    "EvalTables",
    "KernelInputs",
    "Learner",
    "QLearner",
    "Solution",
    "eval_tables",
    "exact_acceptance",
    "greedy_policy",
    "kernel_inputs",
    "make_engine",
    "policy_q",
    "sampled_acceptance",
    "solve_product",
    "wilson",
]
