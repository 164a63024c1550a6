"""The paper's four tasks (and any task file) as Gymnasium envs and registered ids.

``import sadsl.gym`` registers ``sadsl/Reach-v0``, ``sadsl/Recurrence-v0``,
``sadsl/Sequential-v0`` and ``sadsl/Branching-v0`` (specs/*.toml).  ``gym.make`` calls
:func:`make_task_env`, which builds ``TaskSpecWrapper(TimeLimit(TaskEnv(task), horizon))``
(the task's horizon unless ``horizon=`` is given): the spec wrapper sees the time-out,
so ``timeout="terminate"`` and ``observe_time=True`` work.  ``gym.make_vec(...,
vectorization_mode="vector_entry_point")`` builds :class:`sadsl.gym.vector.TaskVectorEnv`
with the same keywords.  Every object here is picklable (no closures).
"""

from __future__ import annotations

import dataclasses
import os
import sys
from pathlib import Path
from types import FrameType
from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils import RecordConstructorArgs

from ..rl.tasks import Task, find_task
from ..rl.tasks.loading import load_task
from .envs import FiniteMDPEnv, Observation, StateObs
from .options import check_gamma, check_observe_time, check_timeout, fail, unknown_keywords
from .shaping import method_constants, shaping_method_names
from .wrapper import SpecWrapper

__all__ = [
    "TASK_IDS",
    "TASK_KEYWORDS",
    "SpecValuation",
    "TaskEnv",
    "TaskSpecWrapper",
    "find_task",
    "make_task_env",
    "register_tasks",
    "task_keywords",
]

#: task name -> Gymnasium id
TASK_IDS: dict[str, str] = {
    "reach": "sadsl/Reach-v0",
    "recurrence": "sadsl/Recurrence-v0",
    "sequential": "sadsl/Sequential-v0",
    "branching": "sadsl/Branching-v0",
}

# The SpecWrapper keywords a TaskEnv takes from the task's [train] unless they are given
# (and the methods' own constants, ``train.constants``).
_OBJECTIVE_KEYS = ("d_max", "reward_scale", "failure_potential", "terminate_on_reject")
#: The keywords of ``gym.make("sadsl/...")`` and ``gym.make_vec`` besides the methods' own
#: constants (:func:`task_keywords`).
TASK_KEYWORDS = (
    "task",
    "observation",
    "render_mode",
    "slip",
    "reward",
    "flatten",
    "gamma",
    "timeout",
    "observe_time",
    "horizon",
    *_OBJECTIVE_KEYS,
)


def task_keywords() -> tuple[str, ...]:
    """Every keyword of ``gym.make("sadsl/...")`` and ``gym.make_vec``: :data:`TASK_KEYWORDS`
    and every registered method's own constants (:func:`sadsl.gym.shaping.method_constants`)."""
    return (*TASK_KEYWORDS, *method_constants())


_Stamp = tuple[tuple[int, int, int] | None, ...]
_TASKS: dict[tuple[str, type, object], tuple[_Stamp, Task]] = {}


def _stamp(*paths: Path | None) -> _Stamp:
    """What tells an edited file from the one loaded: inode, size, modification time."""
    out: list[tuple[int, int, int] | None] = []
    for p in paths:
        try:
            info = os.stat(p) if p is not None else None
        except OSError:
            info = None
        out.append(None if info is None else (info.st_ino, info.st_size, info.st_mtime_ns))
    return tuple(out)


def _load(path: str, slip: object = None) -> Task:
    """The task of ``path`` (with ``slip``), loaded again when its task file or spec file
    changed on disk; the key tells ``slip=True`` from ``slip=1.0`` (only the latter is a
    slip: the task file's check refuses a bool)."""
    key = (path, type(slip), slip)
    cached = _TASKS.get(key)
    if cached is not None and cached[0] == _stamp(cached[1].path, cached[1].spec_path):
        return cached[1]
    task = load_task(path, {} if slip is None else {"env.slip": slip})
    _TASKS[key] = (_stamp(task.path, task.spec_path), task)
    return task


def _task_path(task: object) -> str:
    """``task=`` as the path of a task file (G020 for anything but a name or a path)."""
    if not isinstance(task, str | os.PathLike):
        raise fail(
            "G020",
            f"task must be a bundled task's name or a path to a task file, got {task!r}",
            "e.g. task='sequential' or task='specs/sequential.toml'",
        )
    return str(find_task(os.fspath(task)))


class TaskEnv(FiniteMDPEnv):
    """The finite MDP of a task file, carrying the task's objective for
    :class:`TaskSpecWrapper`.

    ``task``: a built-in name (``"sequential"``) or a path to a task ``.toml``.  ``gamma``
    (required), ``timeout``, ``observe_time``, ``reward``, ``flatten`` and the other
    objective keywords are :class:`SpecWrapper`'s; unset ones come from the task's
    ``[train]``.  ``slip`` overrides a grid world's slip.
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
        gamma: float | None = None,
        timeout: str = "truncate",
        observe_time: bool | None = None,
        **objective: Any,
    ) -> None:
        unknown_keywords(objective, task_keywords(), "a sadsl task env")
        names = shaping_method_names()
        if reward not in names:
            listed = ", ".join(repr(n) for n in names)
            raise fail("G014", f"unknown reward {reward!r}", f"use one of {listed}")
        check_observe_time(observe_time, check_timeout(timeout))
        loaded = _load(_task_path(task), slip)
        super().__init__(loaded.mdp, observation=observation, render_mode=render_mode)
        self.task = loaded
        self.compiled = loaded.compiled
        train = loaded.train
        self.objective: dict[str, Any] = {
            "reward": reward,
            "flatten": flatten,
            "gamma": check_gamma(gamma),
            "timeout": timeout,
            "observe_time": observe_time,
            **{k: getattr(train, k) for k in _OBJECTIVE_KEYS},
            **dict(train.constants),
            **objective,
        }


class SpecValuation:
    """``obs -> {variable: value}`` of an env's ``valuation`` restricted to a spec's
    variables (picklable, unlike a closure)."""

    def __init__(self, env: FiniteMDPEnv, names: tuple[str, ...]) -> None:
        self.env, self.names = env, names

    def __call__(self, obs: StateObs) -> dict[str, int | float]:
        v = self.env.valuation(obs)
        return {n: v[n] for n in self.names}


class TaskSpecWrapper(SpecWrapper):
    """The :class:`SpecWrapper` of a :class:`TaskEnv`'s task, with the env's objective."""

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        RecordConstructorArgs.__init__(self)
        base = env.unwrapped
        if not isinstance(base, TaskEnv):
            raise TypeError(f"TaskSpecWrapper wraps a TaskEnv, got {base}")
        valuation = SpecValuation(base, base.compiled.variables)
        super().__init__(env, base.compiled, valuation=valuation, **base.objective)

    @property
    def spec(self) -> EnvSpec | None:  # type: ignore[override]
        """The registered id's spec: :func:`make_task_env` builds this wrapper and the
        ``TimeLimit`` inside it, so neither is an additional wrapper of the spec; its
        ``max_episode_steps`` is the horizon (where SB3, RLlib and others look for it)."""
        spec: EnvSpec | None = self.env.unwrapped.spec
        if spec is not None and spec.max_episode_steps is None and self.horizon is not None:
            spec = dataclasses.replace(spec, max_episode_steps=self.horizon)  # tools read it
        return spec


def make_task_env(
    task: str | Path, *, horizon: int | None = None, **kwargs: Any
) -> TaskSpecWrapper:
    """The entry point of the registered ids:
    ``TaskSpecWrapper(TimeLimit(TaskEnv(task, **kwargs), horizon))``, ``horizon`` defaulting
    to the task's (keywords: :func:`task_keywords`)."""
    if "max_episode_steps" in kwargs:
        raise fail(
            "G013",
            "max_episode_steps is not a keyword of the sadsl task envs",
            "pass horizon= (the spec wrapper then sees the time-out)",
        )
    outer = _outer_time_limit(sys._getframe(1))
    if outer is not None and kwargs.get("timeout") == "terminate":
        raise fail(
            "G013",
            f"gym.make(..., max_episode_steps={outer!r}) puts a TimeLimit outside the spec "
            "wrapper, which timeout='terminate' cannot see: its time-out would truncate",
            f"pass horizon={outer!r} instead (the spec wrapper then ends the episode there)",
        )
    env = TaskEnv(task, **kwargs)
    limit = env.task.horizon if horizon is None else horizon
    if not isinstance(limit, int) or isinstance(limit, bool) or limit < 1:
        raise fail("G009", f"horizon must be a positive integer, got {limit!r}")
    return TaskSpecWrapper(gym.wrappers.TimeLimit(env, limit))


def _outer_time_limit(caller: FrameType | None) -> int | None:
    """``max_episode_steps`` given to ``gymnasium.make`` when it is the caller (it adds the
    ``TimeLimit`` after the entry point returns, out of the wrapper's sight)."""
    if caller is None or caller.f_code is not gym.envs.registration.make.__code__:
        return None
    value = caller.f_locals.get("max_episode_steps")
    return None if value in (None, -1) else int(value)


def register_tasks() -> None:
    """Register the four tasks (idempotent; :mod:`sadsl.gym` calls it on import)."""
    for name, env_id in TASK_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="sadsl.gym.task_envs:make_task_env",
            vector_entry_point="sadsl.gym.vector:TaskVectorEnv",
            kwargs={"task": name},
        )
