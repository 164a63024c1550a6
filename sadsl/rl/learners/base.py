"""What a learner is to the one checkpoint loop (:mod:`sadsl.experiments.run`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = ["Learner"]


class Learner(Protocol):
    """Trains in blocks of episodes and evaluates its greedy policy at checkpoints.

    ``episode_steps`` uniforms triples are drawn per training episode; with
    ``start_uniforms`` one more uniform per episode (and per rollout) picks the start.
    """

    engine: str
    episode_steps: int
    horizon: int
    start_uniforms: bool

    def train(self, rand: NDArray[Any], step0: int, ustart: NDArray[Any] | None) -> tuple[int, int]:
        """Train ``len(rand)`` episodes; returns (steps, accepted training episodes)."""

    def evaluate(
        self, pool: NDArray[Any], u: NDArray[Any], ustart: NDArray[Any] | None
    ) -> tuple[int, float]:
        """(accepted rollouts of ``len(u)``, exact acceptance probability) of the greedy
        policy; ties are broken by ``pool``, ``u[r, t]`` picks the outcome of step t."""

    def q_table(self) -> NDArray[Any] | None:
        """A copy of the final Q table (None where there is no dense table)."""

    def extra(self) -> dict[str, Any]:
        """Facts for the run record (state counts, constants), JSON values."""
