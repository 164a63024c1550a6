"""Test helpers for the paper's grid-world tasks: the GridWorld behind a loaded task."""

from __future__ import annotations

from typing import Any

from sadsl.rl.envs.gridworld import GridWorld, read_grid


class _Raise:
    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        raise AssertionError(f"[env] {key}: {message} [{code}]")


def grid_of(task: Any) -> GridWorld:
    """The grid world of a task loaded from a ``type = "gridworld"`` task file."""
    grid = read_grid(task.env, _Raise())
    assert grid is not None
    return grid
