"""Learners on the product tables: the Q-learning kernel and its two engines, the tau-MDP,
exact and sampled evaluation, and value iteration for p*."""

from __future__ import annotations

from .base import Learner
from .dense import dense_exact_acceptance
from .evaluate import (
    TIE_POOL,
    Evaluator,
    exact_acceptance,
    greedy_caches,
    greedy_policy,
    policy_q,
    sampled_acceptance,
)
from .qlearning import ENGINES, Engine, KernelInputs, QLearner, kernel_inputs, make_engine
from .solve import Solution, solve_product
from .tables import ProductTables, product_tables

__all__ = [
    "ENGINES",
    "TIE_POOL",
    "Engine",
    "Evaluator",
    "KernelInputs",
    "Learner",
    "ProductTables",
    "QLearner",
    "Solution",
    "dense_exact_acceptance",
    "exact_acceptance",
    "greedy_caches",
    "greedy_policy",
    "kernel_inputs",
    "make_engine",
    "policy_q",
    "product_tables",
    "sampled_acceptance",
    "solve_product",
]
