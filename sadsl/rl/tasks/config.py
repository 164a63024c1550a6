"""The training protocol of a task: learning rate, exploration and reward constants."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

from ..methods.base import Method

__all__ = [
    "EpsilonSchedule",
    "LearningRate",
    "Methods",
    "TrainConfig",
]


#: The methods a task may name, by name (the registry, :func:`sadsl.rl.methods.methods`,
#: is passed in by the caller, as the spec loader is).
Methods: TypeAlias = Mapping[str, Method]


@dataclass(frozen=True)
class EpsilonSchedule:
    """epsilon-greedy exploration.  ``linear``: from ``start`` to ``end`` over the first
    ``fraction`` of the step budget (``episodes * horizon``), then constant ``end``;
    ``glie``: ``min(1, c / n(x))`` after ``n(x)`` visits of the state (greedy in the limit
    with infinite exploration, Singh et al. 2000).  ``first_step``: epsilon of the very first
    training step instead (None: the schedule's); the authors' learner starts its
    exploration rate at 0 and updates it after each step, so its first action is greedy
    (their ``sym_rl/qlearning.py``, ``exploration_rate = 0.0``; SEMANTICS.md 7.3)."""

    start: float = 1.0
    end: float = 0.05
    fraction: float = 0.5
    kind: Literal["linear", "glie"] = "linear"
    c: float = 1.0
    first_step: float | None = None


@dataclass(frozen=True)
class LearningRate:
    """``constant``: alpha = value; ``inverse``: alpha_t = max(floor, 1/(t + 1 + offset)),
    t = the global steps before this one (the authors' schedule counts this step too:
    ``offset = 1``, their ``bin/run_qlearning.py`` ``_LRSchedule`` reads the step counter
    after incrementing it); ``visits``: alpha = max(floor, 1/n(x,a)**omega) after n(x,a)
    updates of the pair (Even-Dar and Mansour 2003: omega in (1/2, 1])."""

    kind: Literal["constant", "inverse", "visits"] = "constant"
    value: float = 0.25
    floor: float = 0.01
    omega: float = 0.8
    offset: int = 0


@dataclass(frozen=True)
class TrainConfig:
    """The training and evaluation protocol (SEMANTICS.md 7.3).

    * ``episodes``: training episodes; ``eval_every``: checkpoint after episodes
      1, 1+f, 1+2f, ... and after the last one; ``eval_rollouts``: greedy rollouts per
      checkpoint (slip on); ``seeds``: one run per seed.
    * ``learning_rate``, ``epsilon``: schedules; ``discount``: gamma; ``q_init``: initial Q.
    * ``d_max``: the sparse reward on entering acceptance (paper eq. sparse-reward).
    * ``reward_scale``: c in ``R + c (Phi(s,q) - gamma Phi(s',q'))`` (symbolic, lavaei).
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
    * ``methods``: the methods the experiment runs on this task; ``method_episodes``:
      per-method episode budgets that replace ``episodes`` (the paper runs sequential
      sparse and Lavaei "for 50000 training epochs", tex line 1057).
    * ``acceptance``: ``"terminal"`` (the episode ends on entering acceptance, the sparse
      reward d_max is paid once: paper eq. sparse-reward, SEMANTICS.md D4.1) or
      ``"every_step"`` (the authors' code: acceptance does not end the episode and every
      step whose new location is accepting pays d_max, D4.1 "authors mode", 5.6).
    * ``ties``: how the greedy choice breaks ties between maximising actions, in training
      and evaluation: ``"random"`` (uniformly) or ``"first"`` (the lowest action index, as
      ``numpy.argmax`` in the authors' ``TabularQLearning.predict``).
    * ``update``: ``"standard"`` Q-learning, ``Q += alpha (r + gamma max Q' - Q)``, or
      ``"authors"``, their ``Q += alpha (r + gamma (max Q' - Q))`` (SEMANTICS.md 5.6, P12:
      the same rule for gamma = 1, computed in their order), which bootstraps on every
      step, the time-out and acceptance included.
    * ``potential``: the symbolic potential ``"exact"`` (SEMANTICS.md D3.4) or
      ``"authors"`` (D3.3, D3.5: the code's Phi, with Phi = d_max at the accepting and the
      dead locations, an infinite Phi_sym capped at d_max, and d_max where every edge is
      filtered; vpd stays exact, see docs/experiments.md).
    * ``counterfactual``: after each real step, update every automaton location's row with
      that step's experience (CRM, Toro Icarte et al. 2022; docs/counterfactual.md).
    * ``constants``: the values of the methods' own constants (Lavaei's ``kappa``, the
      tau-MDP's ``beta``: :mod:`sadsl.rl.methods`), ``(name, value)`` pairs sorted by name;
      a constant left out takes its method's default.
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
    terminate_on_reject: bool = False
    time_in_state: bool | Literal["auto"] = True
    failure_potential: Literal["zero", "reject"] = "zero"
    timeout: Literal["terminal", "bootstrap"] = "terminal"
    methods: tuple[str, ...] = ("sparse", "symbolic", "lavaei")
    learner: Literal["q", "double"] = "q"
    name: str = "default"
    method_episodes: tuple[tuple[str, int], ...] = ()
    acceptance: Literal["terminal", "every_step"] = "terminal"
    ties: Literal["random", "first"] = "random"
    update: Literal["standard", "authors"] = "standard"
    potential: Literal["exact", "authors"] = "exact"
    counterfactual: bool = False
    constants: tuple[tuple[str, float], ...] = ()

    def episodes_of(self, method: str) -> int:
        """The episode budget of ``method``: its ``method_episodes`` entry, else ``episodes``."""
        return dict(self.method_episodes).get(method, self.episodes)
