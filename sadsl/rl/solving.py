"""The public solver: p* and the optimal first action(s) of a task."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..support.arguments import arg, check_instance
from .tasks.loading import load_task

if TYPE_CHECKING:
    from .learners import Solution
    from .tasks import Task

__all__ = ["solve"]


def solve(task: Task | str | Path) -> Solution:
    """p* and the optimal first action(s) of a task (a :class:`Task`, a task file or name)."""
    from .learners import solve_product
    from .product import build_product
    from .tasks import Task

    what = "a Task, a task file or a bundled task's name"
    check_instance(arg("sadsl.solve", "task"), task, (Task, str, os.PathLike), what)
    loaded = task if isinstance(task, Task) else load_task(task)
    return solve_product(build_product(loaded))
