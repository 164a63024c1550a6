"""The training protocol of a task: learning rate, exploration and reward constants."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

__all__ = ["EpsilonSchedule", "LearningRate", "TrainConfig"]


@dataclass(frozen=True)
class EpsilonSchedule:
    """epsilon-greedy exploration.  ``linear``: from ``start`` to ``end`` over the first
    ``fraction`` of the step budget (``episodes * horizon``), then constant ``end``;
    ``glie``: ``min(1, c / n(x))`` after ``n(x)`` visits of the state (greedy in the limit
    with infinite exploration, Singh et al. 2000)."""

    start: float = 1.0
    end: float = 0.05
    fraction: float = 0.5
    kind: Literal["linear", "glie"] = "linear"
    c: float = 1.0


@dataclass(frozen=True)
class LearningRate:
    """``constant``: alpha = value; ``inverse``: alpha_t = max(floor, 1/(t+1)), t = global
    step; ``visits``: alpha = max(floor, 1/n(x,a)**omega) after n(x,a) updates of the pair
    (Even-Dar and Mansour 2003: omega in (1/2, 1])."""

    kind: Literal["constant", "inverse", "visits"] = "constant"
    value: float = 0.25
    floor: float = 0.01
    omega: float = 0.8


@dataclass(frozen=True)
class TrainConfig:
    """The training and evaluation protocol (SEMANTICS.md 7.3).

    * ``episodes``: training episodes; ``eval_every``: checkpoint after episodes
      1, 1+f, 1+2f, ... and after the last one; ``eval_rollouts``: greedy rollouts per
      checkpoint (slip on); ``seeds``: one run per seed.
    * ``learning_rate``, ``epsilon``: schedules; ``discount``: gamma; ``q_init``: initial Q.
    * ``d_max``: the sparse reward on entering acceptance (paper eq. sparse-reward).
    * ``reward_scale``: c in ``R + c (Phi(s,q) - gamma Phi(s',q'))`` (symbolic, lavaei).
    * ``kappa``: the Lavaei potential's constant; ``beta``: the tau-MDP's log-sum-exp constant.
    * ``terminate_on_reject``: end episodes on entering the rejecting sink.
    * ``time_in_state``: learn on (t, s, q) (default: exact, see docs/tasks.md), on (s, q),
      or ``"auto"``: on (s, q) where the automaton decides every run within the horizon
      (the time index then only multiplies the table), else on (t, s, q).
    * ``learner``: ``"q"`` (Q-learning) or ``"double"`` (Double Q-learning).
    * ``q_init``: a number, or ``"optimistic"``: ``c * max Phi`` over the product's states
      (shaped learning from it is sparse learning from ``c (max Phi - Phi) >= 0``, Wiewiora
      2003, instead of the pessimistic ``-c Phi`` that ``q_init = 0`` amounts to).
    * ``name``: the configuration's name (``[train] configuration``; the
      ``[configurations.NAME]`` tables of a task file give the others).
    * ``failure_potential``: the potential of failed terminations (time-out, rejection):
      ``"zero"`` (SEMANTICS.md 5.3) or ``"reject"`` (Phi_rej).
    * ``timeout``: ``"terminal"`` (SEMANTICS.md 5.3: no bootstrapping at the time-out) or
      ``"bootstrap"`` (the authors' code: the time-out is a truncation; needs
      ``time_in_state = false``; shaping is then no longer exactly policy-invariant).
    * ``methods``: the methods the experiment runs on this task.
    """

    episodes: int = 10_000
    eval_every: int = 10
    eval_rollouts: int = 100
    seeds: tuple[int, ...] = (0, 100, 200, 300, 400)
    learning_rate: LearningRate = field(default_factory=LearningRate)
    epsilon: EpsilonSchedule = field(default_factory=EpsilonSchedule)
    discount: float = 1.0
    d_max: float = 50.0
    q_init: float | Literal["optimistic"] = 0.0
    reward_scale: float = 1.0
    kappa: float = 0.5
    beta: float = 50.0
    terminate_on_reject: bool = False
    time_in_state: bool | Literal["auto"] = True
    failure_potential: Literal["zero", "reject"] = "zero"
    timeout: Literal["terminal", "bootstrap"] = "terminal"
    methods: tuple[str, ...] = ("sparse", "symbolic", "lavaei")
    learner: Literal["q", "double"] = "q"
    name: str = "default"
