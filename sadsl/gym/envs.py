"""Finite MDPs as Gymnasium envs: any :class:`sadsl.rl.envs.FiniteMDP`, and the grid world.

:class:`FiniteMDPEnv` steps any :class:`sadsl.rl.envs.FiniteMDP`: ``Discrete(A)`` actions
(named in ``action_names``); the observation is the state index (``observation="state"``,
``Discrete``) or its integer labels (``"labels"``, ``MultiDiscrete`` over each label's
range); outcomes and start states are drawn from the env's ``np_random`` against the
same cumulative probabilities the backend's learners use; entering a terminal state of
the MDP terminates.  The env has no reward of its own: the objective is a spec.  Render
modes ``"rgb_array"`` and ``"ansi"`` draw the map (:mod:`sadsl.gym.render`).  The paper's
tasks as registered ids are :mod:`sadsl.gym.task_envs`.  Every object here is picklable.
"""

from __future__ import annotations

from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from ..rl.envs import FiniteMDP, GridWorld
from .options import check_render_mode, fail
from .render import Picture

__all__ = ["FiniteMDPEnv", "GridWorldEnv", "Observation", "StateObs"]

StateObs = np.int64 | NDArray[np.int64]
Observation = Literal["state", "labels"]


class FiniteMDPEnv(gym.Env[StateObs, np.int64]):
    """A :class:`FiniteMDP` as a Gymnasium env (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        mdp: FiniteMDP,
        *,
        observation: Observation = "state",
        render_mode: str | None = None,
    ) -> None:
        if observation not in ("state", "labels"):
            raise fail(
                "G018",
                f"observation must be 'state' or 'labels', got {observation!r}",
                "'state': the state index (Discrete); 'labels': the integer labels (MultiDiscrete)",
            )
        check_render_mode(render_mode)
        self.mdp = mdp
        self.observation_mode: Observation = observation
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(mdp.n_actions)
        if observation == "state":
            self.observation_space = spaces.Discrete(mdp.n_states)
        else:
            ints = [i for i, k in enumerate(mdp.label_kinds) if k == "int"]
            if not ints:
                raise fail("G018", f"{mdp.name} has no integer labels to observe", "use 'state'")
            table = mdp.labels[:, ints].astype(np.int64)
            self._label_cols = ints
            self._label_lo = table.min(axis=0)
            self.observation_space = spaces.MultiDiscrete(
                table.max(axis=0) - self._label_lo + 1, start=self._label_lo
            )
        self._succ = mdp.successors.tolist()  # [s][a][k]
        self._cum = mdp.cumulative.tolist()  # [s][a][k]
        self._terminal = mdp.terminal.tolist()
        self._starts = mdp.start_states.tolist()
        self._start_cum = np.cumsum(mdp.start[mdp.start_states]).tolist()
        self.state = self._starts[0]
        self._picture: Picture | None = None
        self._closed = False

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[StateObs, dict[str, Any]]:
        self._check_open("reset")
        if options:
            raise fail(
                "G019",
                f"reset takes no options, got {options!r}",
                "the start states are the MDP's: change them in the task file",
            )
        super().reset(seed=seed)
        if len(self._starts) == 1:
            self.state = self._starts[0]
        else:
            self.state = self._starts[_pick(self._start_cum, float(self.np_random.random()))]
        return self._obs(), {}

    def close(self) -> None:
        """Release the picture; ``step`` and ``reset`` then refuse (G022)."""
        self._picture = None
        self._closed = True

    def _check_open(self, what: str) -> None:
        if getattr(self, "_closed", False):
            raise fail("G022", f"{what}() after close()", "make a new env")

    def step(self, action: np.int64 | int) -> tuple[StateObs, float, bool, bool, dict[str, Any]]:
        self._check_open("step")
        if not self.action_space.contains(action):
            raise fail(
                "G019",
                f"action {action!r} is not in {self.action_space}",
                f"pass an integer in 0..{self.mdp.n_actions - 1}",
            )
        cum = self._cum[self.state][int(action)]
        k = _pick(cum, float(self.np_random.random()))
        self.state = self._succ[self.state][int(action)][k]
        return self._obs(), 0.0, bool(self._terminal[self.state]), False, {}

    def render(self) -> str | NDArray[np.uint8] | None:
        """The map with the agent (``rgb_array``: an image; ``ansi``: text), no spec."""
        values = ", ".join(f"{k} = {v}" for k, v in self.mdp.valuation(self.state).items())
        return self.picture(None, None, f"{self.mdp.name}: {values}")

    def picture(
        self, compiled: Any, location: int | None, caption: str | None
    ) -> str | NDArray[np.uint8] | None:
        """The current state drawn in the render mode, with an automaton's regions as seen
        from ``location`` (:mod:`sadsl.gym.render`); None without a render mode."""
        if self.render_mode is None:
            return None
        if self._picture is None:
            self._picture = Picture(self.mdp)
        return self._picture.draw(self.render_mode, self.state, compiled, location, caption)

    def valuation(self, obs: StateObs) -> dict[str, int | float]:
        """The labels ``v(s)`` of an observation."""
        if self.observation_mode == "state":
            return self.mdp.valuation(int(obs))
        names = [self.mdp.label_names[i] for i in self._label_cols]
        return {n: int(v) for n, v in zip(names, np.asarray(obs), strict=True)}

    def _obs(self) -> StateObs:
        return self._obs_of(self.state)

    def _obs_of(self, state: int) -> StateObs:
        if self.observation_mode == "state":
            return np.int64(state)
        row = self.mdp.labels[state, self._label_cols]
        return row.astype(np.int64)


def _pick(cum: list[float], u: float) -> int:
    """Inverse-CDF sampling: the first k with ``u < cum[k]`` (the last one otherwise)."""
    k = 0
    while k < len(cum) - 1 and u >= cum[k]:
        k += 1
    return k


class GridWorldEnv(FiniteMDPEnv):
    """The paper's grid world as a Gymnasium env (``grid.to_mdp()``)."""

    def __init__(
        self,
        grid: GridWorld,
        *,
        observation: Observation = "state",
        render_mode: str | None = None,
    ) -> None:
        self.grid = grid
        super().__init__(grid.to_mdp(), observation=observation, render_mode=render_mode)
