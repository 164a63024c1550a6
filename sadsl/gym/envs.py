"""Finite MDPs as Gymnasium envs, and the paper's four tasks as registered ids.

:class:`FiniteMDPEnv` steps any :class:`sadsl.rl.envs.FiniteMDP`: ``Discrete(A)`` actions
(named in ``action_names``); the observation is the state index (``observation="state"``,
``Discrete``) or its integer labels (``"labels"``, ``MultiDiscrete`` over each label's
range); outcomes and start states are drawn from the env's ``np_random`` against the
same cumulative probabilities the backend's learners use; entering a terminal state of
the MDP terminates.  The env has no reward of its own: the objective is a spec.
:class:`GridWorldEnv` is the paper's grid world with its ASCII map as ``"ansi"`` render.

``import sadsl.gym`` registers ``sadsl/Reach-v0``, ``sadsl/Recurrence-v0``,
``sadsl/Sequential-v0`` and ``sadsl/Branching-v0`` (specs/*.toml) with the task's horizon
as ``max_episode_steps``.  ``gym.make`` builds
``TaskSpecWrapper(TimeLimit(TaskEnv(task)))``: the spec wrapper is an
``EnvSpec.additional_wrappers`` entry, applied *outside* the time limit, so the time-out is
a failed termination for the potential (SEMANTICS.md 5.3), also when
``max_episode_steps`` is overridden.  The objective settings are ``gym.make`` keywords
(``reward="sparse"``, ``flatten=True``, ...); unset ones come from the task file.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import RecordConstructorArgs
from numpy.typing import NDArray

from ..api import load_task
from ..errors import TaskError
from ..rl.envs import FiniteMDP, GridWorld
from ..rl.tasks import Task, find_task
from .shaping import shaping_method_names
from .wrapper import SpecWrapper

__all__ = [
    "TASK_IDS",
    "FiniteMDPEnv",
    "GridWorldEnv",
    "TaskEnv",
    "TaskSpecWrapper",
    "find_task",
    "register_tasks",
]

StateObs = np.int64 | NDArray[np.int64]
Observation = Literal["state", "labels"]

#: task name -> Gymnasium id
TASK_IDS: dict[str, str] = {
    "reach": "sadsl/Reach-v0",
    "recurrence": "sadsl/Recurrence-v0",
    "sequential": "sadsl/Sequential-v0",
    "branching": "sadsl/Branching-v0",
}

# The SpecWrapper keywords a TaskEnv accepts (unset ones come from the task's [train]).
_OBJECTIVE_KEYS = (
    "d_max",
    "reward_scale",
    "discount",
    "kappa",
    "failure_potential",
    "terminate_on_reject",
)


class FiniteMDPEnv(gym.Env[StateObs, np.int64]):
    """A :class:`FiniteMDP` as a Gymnasium env (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": ["ansi"], "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        mdp: FiniteMDP,
        *,
        observation: Observation = "state",
        render_mode: str | None = None,
    ) -> None:
        if observation not in ("state", "labels"):
            raise ValueError(f"observation must be 'state' or 'labels', got {observation!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.mdp = mdp
        self.observation_mode: Observation = observation
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(mdp.n_actions)
        if observation == "state":
            self.observation_space = spaces.Discrete(mdp.n_states)
        else:
            ints = [i for i, k in enumerate(mdp.label_kinds) if k == "int"]
            if not ints:
                raise ValueError(f"{mdp.name} has no integer labels to observe")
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

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[StateObs, dict[str, Any]]:
        super().reset(seed=seed)
        if len(self._starts) == 1:
            self.state = self._starts[0]
        else:
            self.state = self._starts[_pick(self._start_cum, float(self.np_random.random()))]
        return self._obs(), {}

    def step(self, action: np.int64 | int) -> tuple[StateObs, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        cum = self._cum[self.state][int(action)]
        k = _pick(cum, float(self.np_random.random()))
        self.state = self._succ[self.state][int(action)][k]
        return self._obs(), 0.0, bool(self._terminal[self.state]), False, {}

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        if self.mdp.renderer is not None:
            return self.mdp.renderer.ansi(self.state) + "\n"
        values = ", ".join(f"{k} = {v}" for k, v in self.mdp.valuation(self.state).items())
        return f"{self.mdp.name}: state {self.state} ({values})\n"

    def valuation(self, obs: StateObs) -> dict[str, int | float]:
        """The labels ``v(s)`` of an observation."""
        if self.observation_mode == "state":
            return self.mdp.valuation(int(obs))
        names = [self.mdp.label_names[i] for i in self._label_cols]
        return {n: int(v) for n, v in zip(names, np.asarray(obs), strict=True)}

    def _obs(self) -> StateObs:
        if self.observation_mode == "state":
            return np.int64(self.state)
        row = self.mdp.labels[self.state, self._label_cols]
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


# -- the paper's tasks ----------------------------------------------------------------------


@functools.cache
def _load(path: str, slip: float | None = None) -> Task:
    return load_task(path, {} if slip is None else {"env.slip": slip})


class TaskEnv(FiniteMDPEnv):
    """The finite MDP of a task file, carrying the task's objective for
    :class:`TaskSpecWrapper`.

    ``task``: a built-in name (``"sequential"``) or a path to a task ``.toml``.  ``reward``
    and the other objective keywords override the task's ``[train]`` settings; ``slip``
    overrides a grid world's slip.
    """

    def __init__(
        self,
        task: str | Path,
        *,
        observation: Observation = "state",
        render_mode: str | None = None,
        slip: float | None = None,
        reward: str = "symbolic",
        flatten: bool = False,
        **objective: Any,
    ) -> None:
        unknown = sorted(set(objective) - set(_OBJECTIVE_KEYS))
        if unknown:
            raise TypeError(
                f"unknown keyword(s) {', '.join(unknown)} for TaskEnv; the objective keywords "
                f"are reward, flatten, {', '.join(_OBJECTIVE_KEYS)}"
            )
        names = shaping_method_names()
        if reward not in names:
            raise ValueError(f"unknown reward {reward!r}: use one of {', '.join(names)}")
        loaded = _load(str(find_task(task)), slip)
        super().__init__(loaded.mdp, observation=observation, render_mode=render_mode)
        self.task = loaded
        self.compiled = loaded.compiled
        train = loaded.train
        self.objective: dict[str, Any] = {
            "reward": reward,
            "flatten": flatten,
            **{k: getattr(train, k) for k in _OBJECTIVE_KEYS},
            **objective,
        }


class TaskSpecWrapper(SpecWrapper):
    """The :class:`SpecWrapper` of a :class:`TaskEnv`'s task, with the env's objective."""

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        RecordConstructorArgs.__init__(self)
        base = env.unwrapped
        if not isinstance(base, TaskEnv):
            raise TypeError(f"TaskSpecWrapper wraps a TaskEnv, got {base}")
        names = base.compiled.variables

        def valuation(obs: StateObs) -> dict[str, int | float]:
            v = base.valuation(obs)
            return {n: v[n] for n in names}

        super().__init__(env, base.compiled, valuation=valuation, **base.objective)


def _horizon(name: str) -> int | None:
    try:
        return _load(str(find_task(name))).horizon
    except TaskError:
        return None


def register_tasks() -> None:
    """Register the four tasks (idempotent; :mod:`sadsl.gym` calls it on import)."""
    for name, env_id in TASK_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="sadsl.gym.envs:TaskEnv",
            kwargs={"task": name},
            max_episode_steps=_horizon(name),
            additional_wrappers=(TaskSpecWrapper.wrapper_spec(),),
        )
