"""Tasks: a spec and a finite MDP joined with a horizon and a training protocol.

:func:`make_task` builds one from Python objects; :func:`read_task` / :func:`parse_task`
from a task file (TOML, docs/tasks.md), with every problem positioned at its key; the
methods a task may name, with their own constants, are passed in (:data:`Methods`).
"""

from __future__ import annotations

from .bundled import PAPER_TASKS, bundled_tasks, find_task, specs_dir
from .config import EpsilonSchedule, LearningRate, Methods, TrainConfig
from .files import SpecLoader, parse_task, read_task
from .task import Task, label_problems, make_task

__all__ = [
    "PAPER_TASKS",
    "EpsilonSchedule",
    "LearningRate",
    "Methods",
    "SpecLoader",
    "Task",
    "TrainConfig",
    "bundled_tasks",
    "find_task",
    "label_problems",
    "make_task",
    "parse_task",
    "read_task",
    "specs_dir",
]
