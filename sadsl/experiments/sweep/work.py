"""How much work a run is, so that progress and its ETA are honest across tasks.

Counting episodes says a 500-episode reach run is a twentieth of a 10,000-episode
sequential one; it is a few hundredths of a percent of it, because almost all of a run's
time goes to evaluation, whose cost grows with the product and the horizon.  A run's
work is counted in *steps*: one per training step it may take (episodes x steps per
episode), one per rollout step at each checkpoint (rollouts x horizon), and one per
(time, product state) pair that the exact evaluation may visit at each checkpoint
(horizon x product states).  The measured costs of the three kinds of step are within a
small factor of each other (``sadsl bench`` prints them), and every count is an upper
bound of the same kind, so the shares of the work are close to the shares of the time.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

from ..run import checkpoints

__all__ = ["RunWork", "run_work"]


@dataclass(frozen=True)
class RunWork:
    """The work of one run: ``episodes`` of ``episode_steps`` training steps, evaluated
    every ``every`` episodes at ``eval_steps`` steps a checkpoint."""

    episodes: int
    every: int
    episode_steps: int
    eval_steps: int

    @property
    def points(self) -> list[int]:
        return checkpoints(self.episodes, self.every)

    @property
    def total(self) -> int:
        return self.done(self.episodes)

    def done(self, episodes: int) -> int:
        """The work done once ``episodes`` episodes and their checkpoints are done."""
        e = max(0, min(int(episodes), self.episodes))
        evaluated = bisect.bisect_right(self.points, e)
        return e * self.episode_steps + evaluated * self.eval_steps


def run_work(
    *,
    episodes: int,
    every: int,
    episode_steps: int,
    horizon: int,
    rollouts: int,
    product_states: int,
) -> RunWork:
    """The work of a run (see the module docstring)."""
    eval_steps = rollouts * horizon + product_states * horizon
    return RunWork(int(episodes), max(int(every), 1), int(episode_steps), int(eval_steps))
