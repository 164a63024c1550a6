"""The tau-MDP baseline (Aksaray et al., CDC 2016): Q-learning on histories, robustness rewards."""

from __future__ import annotations

from .evaluate import SUPPORT_LIMIT, QTable, exact_acceptance, greedy, sampled_acceptance
from .histories import CLIP, STATE_LIMIT, TauMDP, build_taumdp, reachable_histories
from .learner import HistoryQLearning, TauLearner

__all__ = [
    "CLIP",
    "STATE_LIMIT",
    "SUPPORT_LIMIT",
    "HistoryQLearning",
    "QTable",
    "TauLearner",
    "TauMDP",
    "build_taumdp",
    "exact_acceptance",
    "greedy",
    "reachable_histories",
    "sampled_acceptance",
]
