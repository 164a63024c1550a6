"""Test helpers for grid worlds: the GridWorld behind a loaded task, and a spec for
Gymnasium's FrozenLake (4x4) with its valuation."""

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


#: FrozenLake-v1 (4x4) as a spec: reach the goal without falling into a hole.
FROZEN_LAKE = """
var row : int [0, 3]
var col : int [0, 3]
region hole = (row == 1 & (col == 1 | col == 3)) | (row == 2 & col == 3) | (row == 3 & col == 0)
region goal = row == 3 & col == 3
automaton {
  initial walking
  accepting safe
  walking -> safe on goal
  walking -> fell on hole
  walking -> walking on else
  fell -> fell on true
  safe -> safe on true
}
"""


def lake_valuation(state: Any) -> dict[str, int]:
    """FrozenLake's state number as the spec's (row, col)."""
    return {"row": int(state) // 4, "col": int(state) % 4}
