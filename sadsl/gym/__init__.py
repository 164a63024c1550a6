"""Gymnasium integration: any Gymnasium env plus a ``.sa`` spec is a shaped product env.

* :class:`SpecWrapper` runs a spec's automaton beside an environment (SEMANTICS.md 6): the
  observation gains the automaton location, the reward is the chosen shaping (SEMANTICS.md
  D4.1-D4.3 with the terminal rule of 5.3) and acceptance terminates the episode.
* :class:`GridWorldEnv` is the paper's slippery grid world as a Gymnasium env, and the
  paper's four tasks are registered as ``sadsl/Reach-v0``, ``sadsl/Recurrence-v0``,
  ``sadsl/Sequential-v0`` and ``sadsl/Branching-v0`` when this module is imported.

Gymnasium is an optional dependency (``pip install 'sadsl[gym]'``); ``import sadsl`` never
imports this package.  See docs/gymnasium.md.
"""

from __future__ import annotations

try:
    import gymnasium as _gymnasium
except ImportError as exc:  # pragma: no cover - exercised in a subprocess by the tests
    raise ImportError(
        "sadsl.gym needs the optional dependency gymnasium: pip install 'sadsl[gym]'"
    ) from exc

from .envs import (
    TASK_IDS,
    FiniteMDPEnv,
    GridWorldEnv,
    TaskEnv,
    TaskSpecWrapper,
    find_task,
    register_tasks,
)
from .shaping import Shaping, shaping_method_names
from .valuation import ValuationError
from .wrapper import SpecWrapper

__all__ = [
    "TASK_IDS",
    "FiniteMDPEnv",
    "GridWorldEnv",
    "Shaping",
    "SpecWrapper",
    "TaskEnv",
    "TaskSpecWrapper",
    "ValuationError",
    "find_task",
    "register_tasks",
    "shaping_method_names",
]

del _gymnasium
register_tasks()
