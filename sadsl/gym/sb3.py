"""A Stable-Baselines3 callback that logs the exact acceptance probability while training.

``ExactAcceptanceCallback(eval_env, every=N)`` evaluates the model exactly
(:func:`sadsl.gym.exact.exact_acceptance`, ``predict(obs, deterministic=True)``) when
training starts and every ``N`` environment steps after, logs ``eval/exact_acceptance``
and ``eval/best_exact_acceptance`` to SB3's logger (stdout, TensorBoard, CSV: whatever the
model's logger writes), keeps the best parameters (:meth:`restore_best`; also saved to
``best_model_path`` when given) and stops training once ``target`` is reached.  The
curve is in ``callback.log`` (:class:`sadsl.gym.tracking.AcceptanceLog`).

This module imports ``stable_baselines3`` (and so torch); without it, it still imports and
the callback raises an ``ImportError`` naming the package when it is made.
``import sadsl.gym`` never imports this module.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import gymnasium as gym

from .tracking import AcceptanceLog

try:
    from stable_baselines3.common.callbacks import BaseCallback
except ImportError:  # pragma: no cover - exercised in a subprocess by the tests

    class BaseCallback:  # type: ignore[no-redef]
        """Stands in for SB3's base class when SB3 is not installed."""

        def __init__(self, verbose: int = 0) -> None:
            raise ImportError(
                "sadsl.gym.sb3 needs Stable-Baselines3: pip install stable-baselines3"
            )


__all__ = ["ExactAcceptanceCallback"]


class ExactAcceptanceCallback(BaseCallback):
    """Log the exact acceptance every ``every`` steps; keep the best model; stop at
    ``target`` (the module docstring).  ``eval_env``: an env with a
    :class:`~sadsl.gym.SpecWrapper` inside, or a task name or path."""

    def __init__(
        self,
        eval_env: gym.Env[Any, Any] | str | Path,
        every: int = 1000,
        *,
        target: float | None = None,
        best_model_path: str | Path | None = None,
        deterministic: bool = True,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.log = AcceptanceLog(eval_env, every, target=target, deterministic=deterministic)
        self.best_model_path = None if best_model_path is None else Path(best_model_path)
        self._best: dict[str, Any] | None = None

    def _on_training_start(self) -> None:
        self._evaluate()

    def _on_step(self) -> bool:
        if self.log.due(self.num_timesteps):
            self._evaluate()
        return not self.log.reached

    def _evaluate(self) -> None:
        value = self.log.record(self.num_timesteps, self.model)
        self.logger.record("eval/exact_acceptance", value)
        self.logger.record("eval/best_exact_acceptance", self.log.best)
        if self.log.improved:
            self._best = copy.deepcopy(self.model.get_parameters())
            if self.best_model_path is not None:
                self.model.save(self.best_model_path)
        if self.verbose:
            print(f"step {self.num_timesteps}: exact acceptance {value:.6f}")

    def restore_best(self) -> None:
        """Load the parameters of the best evaluation into the model."""
        if self._best is None:
            raise RuntimeError("no evaluation yet: train the model with this callback first")
        self.model.set_parameters(self._best, exact_match=True)
