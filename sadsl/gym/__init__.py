"""Gymnasium integration: any Gymnasium env plus a ``.sa`` spec is a shaped product env.

* :class:`SpecWrapper` runs a spec's automaton beside an environment (SEMANTICS.md 6): the
  observation gains the automaton location (and optionally the time), the reward is the
  chosen shaping with the learner's ``gamma`` (SEMANTICS.md D4.1-D4.3), acceptance
  terminates the episode, and the time-out truncates (``timeout="truncate"``) or
  terminates with the failure potential (``"terminate"``, SEMANTICS.md 5.3).
* :class:`FiniteMDPEnv` / :class:`GridWorldEnv` step finite MDPs; the paper's four tasks are
  registered as ``sadsl/Reach-v0``, ``sadsl/Recurrence-v0``, ``sadsl/Sequential-v0`` and
  ``sadsl/Branching-v0`` when this module is imported, with a numpy vector env
  (:class:`SpecVectorEnv`) as their ``vector_entry_point``.
* :func:`exact_acceptance` / :func:`exact_evaluation`: the exact acceptance probability
  (and expected returns) of any policy (an SB3 model, a function, a table) on such an env;
  :mod:`sadsl.gym.sb3` logs it during Stable-Baselines3 training.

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

from .counterfactual import CounterfactualExperiences, Experience
from .envs import FiniteMDPEnv, GridWorldEnv
from .exact import ExactEvaluation, exact_acceptance, exact_evaluation
from .options import GymArgumentError
from .shaping import shaping_method_names
from .task_envs import (
    TASK_IDS,
    TaskEnv,
    TaskSpecWrapper,
    find_task,
    make_task_env,
    register_tasks,
)
from .valuation import ValuationError
from .vector import SpecVectorEnv, TaskVectorEnv
from .wrapper import SpecWrapper

__all__ = [
    "TASK_IDS",
    "CounterfactualExperiences",
    "ExactEvaluation",
    "Experience",
    "FiniteMDPEnv",
    "GridWorldEnv",
    "GymArgumentError",
    "SpecVectorEnv",
    "SpecWrapper",
    "TaskEnv",
    "TaskSpecWrapper",
    "TaskVectorEnv",
    "ValuationError",
    "exact_acceptance",
    "exact_evaluation",
    "find_task",
    "make_task_env",
    "register_tasks",
    "shaping_method_names",
]

del _gymnasium
register_tasks()
