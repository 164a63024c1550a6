"""What a learner is to the one checkpoint loop (:mod:`sadsl.experiments.run`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = ["Learner"]


class Learner(Protocol):
    """Trains in blocks of episodes and evaluates its greedy policy at checkpoints.

    ``episode_steps`` groups of ``step_uniforms`` uniforms are drawn per training episode; with
    ``start_uniforms`` one more uniform per episode (and per rollout) picks the start.
    """

    engine: str
    episode_steps: int
    step_uniforms: int  # uniforms per training step (3; 4 for Double Q-learning)
    horizon: int
    start_uniforms: bool

    def train(self, rand: NDArray[Any], step0: int, ustart: NDArray[Any] | None) -> tuple[int, int]:
        """Train ``len(rand)`` episodes; returns (steps, accepted training episodes)."""

    @property
    def exact_reused(self) -> int:
        """Checkpoints whose exact value was reused because the greedy policy was unchanged."""

    def checkpoint(self, pool: NDArray[Any]) -> None:
        """Fix the greedy policy of the current Q table; ties are broken by ``pool``."""

    def sampled(self, u: NDArray[Any], ustart: NDArray[Any] | None) -> int:
        """Accepted rollouts (of ``len(u)``) of the checkpoint's greedy policy; ``u[r, t]``
        picks the outcome of step t of rollout r, ``ustart[r]`` its start state."""

    def exact(self) -> float:
        """The exact acceptance probability of the checkpoint's greedy policy (NaN where
        the model is too large to enumerate)."""

    def q_table(self) -> NDArray[Any] | None:
        """The final Q table, published row order (None where there is no dense table);
        called once, after training (a learner may hand over its own table)."""

    def extra(self) -> dict[str, Any]:
        """Facts for the run record (state counts, constants), JSON values."""
