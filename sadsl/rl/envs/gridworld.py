"""The paper's slippery 8-connected grid world, compiled into flat tables (SEMANTICS.md 7.1).

Coordinates are the valuation ``(x, y)``: ``x`` is the row and NORTH is ``+x``; ``y`` is
the column and EAST is ``+y``.  Actions 0..8 are N, NE, E, SE, S, SW, W, NW, STAY.  A move
goes in the intended direction with probability ``1 - slip`` and to each of the two
neighbouring compass directions (+-45 degrees) with ``slip / 2``; STAY never slips.  Each
axis is clamped at the border (NE on the top row moves E); a move whose target is a wall
is cancelled (the agent stays); there is no corner-cutting check.

As a finite MDP (:meth:`GridWorld.to_mdp`) state ``x * size_y + y`` is a cell (walls
included: they are states that cannot be entered) with the int labels ``x`` and ``y``, and
every action has three outcomes (intended, +45, -45 degrees).  ``type = "gridworld"`` in
a task file's ``[env]`` builds one (docs/tasks.md).

>>> g = GridWorld(size=(3, 3), start=(0, 0), slip=0.1)
>>> g.successors((0, 0), NORTH)   # intended N; slips NE, and NW (clamped to N)
[((1, 0), 0.9), ((1, 1), 0.05), ((1, 0), 0.05)]
>>> m = g.to_mdp()
>>> m.n_states, m.n_actions, m.n_outcomes, m.label_names, m.valuation(5)
(9, 9, 3, ('x', 'y'), {'x': 1, 'y': 2})
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import TaskError
from ...support.sizes import format_bytes
from ...support.values import PROBABILITY, collect
from .base import EnvType, Problems, int_pair
from .mdp import FiniteMDP, finite_mdp

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "BYTES_PER_CELL",
    "ENV_TYPE",
    "GRID_MEMORY_LIMIT",
    "NORTH",
    "STAY",
    "GridWorld",
    "check_grid_size",
    "grid_size_problem",
    "parse_ascii_map",
    "read_env",
    "read_grid",
]

NORTH, NORTHEAST, EAST, SOUTHEAST, SOUTH, SOUTHWEST, WEST, NORTHWEST, STAY = range(9)
ACTION_NAMES = ("N", "NE", "E", "SE", "S", "SW", "W", "NW", "STAY")
#: (dx, dy) per action: x is the row (NORTH = +x), y the column (EAST = +y).
ACTIONS: tuple[tuple[int, int], ...] = (
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
    (0, 0),
)


def parse_ascii_map(
    text: str,
) -> tuple[tuple[int, int], set[tuple[int, int]], tuple[int, int] | None]:
    """``(size, walls, start)`` from an ASCII map.

    The first line is the northernmost row (largest x); columns are y = 0, 1, ... from
    the left.  ``.`` is a free cell, ``#`` a wall, ``S`` the start (optional).
    Raises ValueError with a message naming the line and column of a bad character.
    """
    rows = [line.strip() for line in text.strip("\n").splitlines() if line.strip()]
    if not rows:
        raise ValueError("the map is empty")
    width = len(rows[0])
    walls: set[tuple[int, int]] = set()
    start = None
    n = len(rows)
    for i, row in enumerate(rows):
        if len(row) != width:
            raise ValueError(f"map line {i + 1} has {len(row)} cells, the first line has {width}")
        x = n - 1 - i
        for y, ch in enumerate(row):
            if ch == "#":
                walls.add((x, y))
            elif ch == "S":
                if start is not None:
                    raise ValueError(f"map line {i + 1}: a second start 'S'")
                start = (x, y)
            elif ch != ".":
                raise ValueError(
                    f"map line {i + 1}, column {y + 1}: unknown cell {ch!r} (use . # S)"
                )
    return (n, width), walls, start


@dataclass(frozen=True)
class GridWorld:
    """A ``size = (extent of x, extent of y)`` grid with walls and slip."""

    size: tuple[int, int]
    start: tuple[int, int]
    slip: float = 0.1
    walls: frozenset[tuple[int, int]] = field(default_factory=frozenset)

    @property
    def n_cells(self) -> int:
        return self.size[0] * self.size[1]

    def cell(self, pos: tuple[int, int]) -> int:
        """Flat cell index ``x * size_y + y``."""
        return pos[0] * self.size[1] + pos[1]

    def pos(self, cell: int) -> tuple[int, int]:
        return divmod(int(cell), self.size[1])

    def inside(self, pos: tuple[int, int]) -> bool:
        return 0 <= pos[0] < self.size[0] and 0 <= pos[1] < self.size[1]

    def move(self, pos: tuple[int, int], direction: int) -> tuple[int, int]:
        """The deterministic result of moving in ``direction`` (clamping, walls)."""
        dx, dy = ACTIONS[direction]
        x = min(max(pos[0] + dx, 0), self.size[0] - 1)
        y = min(max(pos[1] + dy, 0), self.size[1] - 1)
        target = (x, y)
        return pos if target in self.walls else target

    def outcomes(self, action: int) -> list[tuple[int, float]]:
        """(direction, probability) of each outcome: intended, +45 degrees, -45 degrees."""
        if action == STAY:
            return [(STAY, 1.0), (STAY, 0.0), (STAY, 0.0)]
        return [
            (action, 1.0 - self.slip),
            ((action + 1) % 8, self.slip / 2),
            ((action - 1) % 8, self.slip / 2),
        ]

    def successors(self, pos: tuple[int, int], action: int) -> list[tuple[tuple[int, int], float]]:
        return [(self.move(pos, d), p) for d, p in self.outcomes(action)]

    @cached_property
    def succ(self) -> NDArray[np.int64]:
        """``succ[cell, action, k]``: the cell reached by outcome k (0 intended, 1 +45, 2 -45);
        :meth:`move` on every cell at once (the tests compare the two)."""
        check_grid_size(self.size)
        nx, ny = self.size
        x, y = np.divmod(np.arange(self.n_cells, dtype=np.int64), ny)
        wall = ~self.free
        moved = np.empty((9, self.n_cells), dtype=np.int64)  # moved[d, cell]
        for d, (dx, dy) in enumerate(ACTIONS):
            target = np.clip(x + dx, 0, nx - 1) * ny + np.clip(y + dy, 0, ny - 1)
            moved[d] = np.where(wall[target], np.arange(self.n_cells), target)
        out = np.empty((self.n_cells, 9, 3), dtype=np.int64)
        for a in range(9):
            for k, (d, _p) in enumerate(self.outcomes(a)):
                out[:, a, k] = moved[d]
        return out

    @cached_property
    def probs(self) -> NDArray[np.float64]:
        """``probs[action, k]``: the probability of outcome k."""
        return np.array([[p for _d, p in self.outcomes(a)] for a in range(9)], dtype=np.float64)

    @cached_property
    def free(self) -> NDArray[np.bool_]:
        """Cells that are not walls."""
        mask = np.ones(self.n_cells, dtype=bool)
        for w in self.walls:
            mask[self.cell(w)] = False
        return mask

    def to_mdp(self) -> FiniteMDP:
        """The grid as a :class:`FiniteMDP`: cells are states, labels ``x`` and ``y``."""
        check_grid_size(self.size)
        n = self.n_cells
        cells = np.arange(n)
        return finite_mdp(
            successors=self.succ,
            probabilities=np.broadcast_to(self.probs, (n, *self.probs.shape)),
            start=self.cell(self.start),
            labels={"x": cells // self.size[1], "y": cells % self.size[1]},
            action_names=ACTION_NAMES,
            name=f"gridworld {self.size[0]}x{self.size[1]}",
            renderer=self,
        )

    def ansi(self, state: int) -> str:
        """The map with the agent (``@``) in cell ``state``."""
        return self.render({self.pos(state): "@"})

    def render(self, marks: dict[tuple[int, int], str] | None = None) -> str:
        """An ASCII picture (north up), in the map format of :func:`parse_ascii_map`."""
        marks = marks or {}
        lines = []
        for x in range(self.size[0] - 1, -1, -1):
            row = []
            for y in range(self.size[1]):
                if (x, y) in marks:
                    row.append(marks[(x, y)])
                elif (x, y) in self.walls:
                    row.append("#")
                elif (x, y) == self.start:
                    row.append("S")
                else:
                    row.append(".")
            lines.append("".join(row))
        return "\n".join(lines)


# -- size limit -------------------------------------------------------------------------------

#: Bytes per cell while a grid's tables are built and validated (successors and
#: probabilities, 27 entries of 8 bytes each, their checks, labels and start; measured:
#: a 2000 x 2000 grid peaks at 2.7 GB).
BYTES_PER_CELL = 768
#: The largest grid, in bytes of its tables (2 GiB: 2,796,202 cells, e.g. 1672 x 1672).
GRID_MEMORY_LIMIT = 2 * 2**30


def grid_size_problem(size: tuple[int, int]) -> str | None:
    """Why a grid of ``size`` is refused (its tables would exceed the memory limit), before
    anything is allocated; None if it fits."""
    cells = size[0] * size[1]
    need = cells * BYTES_PER_CELL
    if need <= GRID_MEMORY_LIMIT:
        return None
    return (
        f"a {size[0]:,} x {size[1]:,} grid has {cells:,} cells: its tables would need about "
        f"{format_bytes(need)}, more than the limit of {format_bytes(GRID_MEMORY_LIMIT)} "
        f"({GRID_MEMORY_LIMIT // BYTES_PER_CELL:,} cells)"
    )


def check_grid_size(size: tuple[int, int]) -> None:
    """Raise :class:`~sadsl.errors.TaskError` (T020) if the grid is too large."""
    problem = grid_size_problem(size)
    if problem is not None:
        raise TaskError.single("T020", problem, None, _SIZE_HINT)


_SIZE_HINT = "use a smaller grid (the product with the automaton grows with every cell)"


# -- the [env] table of task files ------------------------------------------------------------


def read_env(env: Mapping[str, Any], problems: Problems) -> FiniteMDP | None:
    """A grid world from ``[env]``: ``size``, ``start``, ``slip``, ``walls`` or ``map``."""
    grid = read_grid(env, problems)
    return grid.to_mdp() if grid is not None else None


def read_grid(env: Mapping[str, Any], problems: Problems) -> GridWorld | None:
    """The :class:`GridWorld` of an ``[env]`` table (None after reporting problems)."""
    ok = True
    walls: set[tuple[int, int]] = set()
    size = env.get("size")
    start = env.get("start")
    if "map" in env:
        if not isinstance(env["map"], str):
            problems.add("T004", "map", "must be a (multi-line) string")
            return None
        try:
            msize, walls, mstart = parse_ascii_map(env["map"])
        except ValueError as exc:
            problems.add("T005", "map", str(exc))
            return None
        if size is not None and (not int_pair(size) or tuple(size) != msize):
            problems.add(
                "T005",
                "size",
                f"{size} disagrees with the map's size {list(msize)}",
                "drop 'size' when a map is given",
            )
            ok = False
        size = list(msize)
        if mstart is not None:
            if start is not None and list(start) != list(mstart):
                problems.add(
                    "T005", "start", f"{start} disagrees with the map's S at {list(mstart)}"
                )
                ok = False
            start = list(mstart)
    if size is None:
        problems.add(
            "T003", None, "missing key 'size'", "size = [X_EXTENT, Y_EXTENT], e.g. [25, 25]"
        )
        return None
    if not int_pair(size) or size[0] < 1 or size[1] < 1:
        problems.add(
            "T004", "size", f"must be two positive integers, got {size!r}", "e.g. size = [25, 25]"
        )
        return None
    too_large = grid_size_problem((size[0], size[1]))
    if too_large is not None:
        problems.add("T020", "size" if "size" in env else "map", too_large, _SIZE_HINT)
        return None
    if start is None:
        problems.add("T003", None, "missing key 'start'", "start = [X, Y], or an S in the map")
        ok = False
    elif not int_pair(start):
        problems.add("T004", "start", f"must be two integers [x, y], got {start!r}")
        ok = False
    slip = collect(problems, "slip", env.get("slip", 0.1), PROBABILITY)
    ok = ok and slip is not None
    raw_walls = env.get("walls", [])
    if not isinstance(raw_walls, list) or not all(int_pair(w) for w in raw_walls):
        problems.add(
            "T004", "walls", "must be a list of [x, y] pairs", "e.g. walls = [[2, 13], [3, 13]]"
        )
        ok = False
    else:
        for w in raw_walls:
            if not (0 <= w[0] < size[0] and 0 <= w[1] < size[1]):
                problems.add("T005", "walls", f"wall {w} is outside the {size[0]}x{size[1]} grid")
                ok = False
            walls.add((w[0], w[1]))
    if start is not None and int_pair(start):
        pos = (start[0], start[1])
        if not (0 <= pos[0] < size[0] and 0 <= pos[1] < size[1]):
            problems.add("T009", "start", f"{list(pos)} is outside the {size[0]}x{size[1]} grid")
            ok = False
        elif pos in walls:
            problems.add(
                "T009", "start", f"{list(pos)} is inside a wall", "move the start or the wall"
            )
            ok = False
    if not ok or start is None or slip is None:
        return None
    return GridWorld((size[0], size[1]), (start[0], start[1]), float(slip), frozenset(walls))


ENV_TYPE = EnvType(
    name="gridworld",
    summary="the paper's slippery 8-connected grid world (labels x = row, y = column)",
    keys=frozenset({"size", "start", "slip", "walls", "map"}),
    read=read_env,
)
