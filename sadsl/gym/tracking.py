"""The exact acceptance of a policy during training, for any training loop.

:class:`AcceptanceLog` evaluates a policy exactly (:func:`sadsl.gym.exact.exact_acceptance`)
every ``every`` environment steps and keeps the curve, the best value and where it was
reached; a CleanRL-style loop calls it by hand, the Stable-Baselines3 callback
(:mod:`sadsl.gym.sb3`) from SB3's hooks.  The final policy of a run need not be its best:
DQN with SB3's defaults on ``sadsl/Reach-v0`` is optimal from 5k to 40k steps and then
drops (issue 29), which only a curve shows.

>>> import numpy as np
>>> import gymnasium as gym
>>> import sadsl.gym
>>> log = AcceptanceLog(gym.make("sadsl/Reach-v0", gamma=0.99), every=100)
>>> log.due(0)
True
>>> stay = lambda obs: np.full(len(obs["location"]), 8)  # the STAY action everywhere
>>> log.record(0, stay)
0.0
>>> log.due(99), log.due(100), log.steps, log.best
(False, True, [0], 0.0)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym

from .exact import exact_acceptance
from .options import fail
from .policies import Policy

__all__ = ["AcceptanceLog"]


class AcceptanceLog:
    """Exact acceptance every ``every`` steps on ``env`` (a task name or path, or an env with
    a :class:`~sadsl.gym.SpecWrapper` inside; see :func:`~sadsl.gym.exact.exact_acceptance`).

    * :meth:`due` ``(step)``: whether an evaluation is due (``every`` steps after the last);
    * :meth:`record` ``(step, policy)``: evaluate, append to ``steps`` / ``values``, update
      ``best`` and ``best_step``; ``improved`` says whether this was a new best;
    * ``reached``: ``target`` is set and ``best >= target`` (stop training then).
    """

    def __init__(
        self,
        env: gym.Env[Any, Any] | str | Path,
        every: int,
        *,
        target: float | None = None,
        deterministic: bool = True,
    ) -> None:
        if not isinstance(every, int) or isinstance(every, bool) or every < 1:
            raise fail("G033", f"every must be a positive number of steps, got {every!r}")
        if target is not None and not 0.0 <= float(target) <= 1.0:
            raise fail("G033", f"target must be a probability, got {target!r}")
        if isinstance(env, str | Path):  # made once, not at every evaluation
            from .exact import task_discount
            from .task_envs import make_task_env

            env = make_task_env(env, gamma=task_discount(env))
        self.env, self.every, self.target = env, every, target
        self.deterministic = deterministic
        self.steps: list[int] = []
        self.values: list[float] = []
        self.best = -1.0
        self.best_step = -1
        self.improved = False
        self._next = 0

    def due(self, step: int) -> bool:
        """Whether ``step`` is at or past the next evaluation."""
        return step >= self._next

    def record(self, step: int, policy: Policy) -> float:
        """Evaluate ``policy`` exactly at ``step``; the next evaluation is ``every`` later."""
        value = exact_acceptance(self.env, policy, deterministic=self.deterministic)
        self.steps.append(int(step))
        self.values.append(value)
        self.improved = value > self.best
        if self.improved:
            self.best, self.best_step = value, int(step)
        self._next = int(step) + self.every
        return value

    @property
    def reached(self) -> bool:
        """The target is set and the best value reaches it."""
        return self.target is not None and self.best >= self.target
