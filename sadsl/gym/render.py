"""Pictures of a finite MDP's state with a spec's automaton: ``rgb_array`` and ``ansi``.

The map is laid out by the labelling: ``x``/``y`` (the grid world, north up), ``row``/``col``
(FrozenLake, CliffWalking) or ``taxi_row``/``taxi_col`` (Taxi, the other labels held at
the current state's values); any other MDP is drawn as one row of states.  Each cell
shows where the automaton goes from the current location on entering it (the spec's
regions as they matter now):

=============================  ==========  =====
cell                           colour      text
=============================  ==========  =====
a wall (a state never reached)  dark grey   ``#``
enters the accepting sink       green       ``+``
the env ends the episode there  dark blue   ``O`` (a failure: not accepted)
enters the rejecting sink       red         ``x``
moves to another location       amber       ``a``, ``b``, ... (the caption names them)
keeps the location              light       ``.``
the agent                       black disc  ``@``
=============================  ==========  =====

The caption gives the time, the location and the potential (the spec wrapper's).
``gymnasium.wrappers.RecordVideo`` records the ``rgb_array`` frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..compile import CompiledSpec
from ..rl.envs import FiniteMDP
from ..rl.product import spec_on_states

__all__ = ["Layout", "Picture", "layout_of"]

# (row label, column label, the first row is drawn at the top)
_AXES = (("x", "y", False), ("row", "col", True), ("taxi_row", "taxi_col", True))
_COLOURS = {
    "#": (70, 70, 70),
    "O": (40, 70, 140),
    "+": (100, 190, 100),
    "x": (220, 90, 80),
    "a": (240, 180, 60),
    ".": (238, 238, 238),
}
_GRID_LINE = (200, 200, 200)
_CAPTION_HEIGHT = 18
_CAPTION_WIDTH = 480


@dataclass(frozen=True)
class Layout:
    """Where each state is drawn: ``rows x cols`` cells, ``row[s]``, ``col[s]`` and the
    labels that are not coordinates (a cell shows the state that agrees on them)."""

    rows: int
    cols: int
    row: NDArray[np.int64]
    col: NDArray[np.int64]
    others: NDArray[np.float64]  # [s, other labels]

    def states_like(self, state: int) -> NDArray[np.int64]:
        """``[rows, cols]``: the state drawn in each cell when the agent is in ``state``
        (-1: none)."""
        grid = np.full((self.rows, self.cols), -1, dtype=np.int64)
        same = np.all(self.others == self.others[state], axis=1)
        picked = np.flatnonzero(same)[::-1]  # the lowest state wins a shared cell
        grid[self.row[picked], self.col[picked]] = picked
        return grid


def layout_of(mdp: FiniteMDP) -> Layout:
    """The :class:`Layout` of ``mdp`` (module docstring)."""
    names = mdp.label_names
    for r, c, top_down in _AXES:
        if r in names and c in names:
            rv = mdp.label(r).astype(np.int64)
            cv = mdp.label(c).astype(np.int64)
            rv, cv = rv - rv.min(), cv - cv.min()
            rows = int(rv.max()) + 1
            keep = [i for i, n in enumerate(names) if n not in (r, c, "state")]
            return Layout(
                rows,
                int(cv.max()) + 1,
                rv if top_down else rows - 1 - rv,
                cv,
                mdp.labels[:, keep],
            )
    n = mdp.n_states
    return Layout(1, n, np.zeros(n, dtype=np.int64), np.arange(n), np.zeros((n, 0)))


class Picture:
    """Draws one finite MDP's states, with or without a spec (see the module docstring)."""

    def __init__(self, mdp: FiniteMDP) -> None:
        self.mdp = mdp
        self.layout = layout_of(mdp)
        self._tables: dict[int, tuple[CompiledSpec, NDArray[np.int64]]] = {}

    def symbols(
        self, state: int, compiled: CompiledSpec | None = None, location: int | None = None
    ) -> tuple[list[list[str]], dict[str, str]]:
        """The symbol of every cell and the names of the lettered locations."""
        grid = self.layout.states_like(state)
        delta = self._delta(compiled) if compiled is not None else None
        letters: dict[int, str] = {}
        out: list[list[str]] = []
        for r in range(self.layout.rows):
            line = []
            for c in range(self.layout.cols):
                s = int(grid[r, c])
                line.append(self._symbol(s, compiled, delta, location, letters))
            out.append(line)
        assert compiled is not None or not letters
        names = {ch: compiled.locations[q] for q, ch in letters.items()} if compiled else {}
        return out, names

    def _symbol(
        self,
        s: int,
        compiled: CompiledSpec | None,
        delta: NDArray[np.int64] | None,
        location: int | None,
        letters: dict[int, str],
    ) -> str:
        if s < 0 or not self.mdp.reachable[s]:
            return "#"
        if compiled is None or delta is None or location is None:
            return "O" if self.mdp.terminal[s] else "."
        q2 = int(delta[location, s])
        if q2 == compiled.accepting:
            return "+"
        if self.mdp.terminal[s]:
            return "O"
        if q2 == compiled.rejecting:
            return "x"
        if q2 == location:
            return "."
        if q2 not in letters:
            letters[q2] = chr(ord("a") + len(letters) % 26)
        return letters[q2]

    def _delta(self, compiled: CompiledSpec) -> NDArray[np.int64]:
        cached = self._tables.get(id(compiled))
        if cached is None or cached[0] is not compiled:
            cached = (compiled, spec_on_states(compiled, self.mdp)[0])
            self._tables[id(compiled)] = cached
        return cached[1]

    def caption(self, names: dict[str, str], caption: str | None) -> str:
        parts = [caption] if caption else []
        parts += [f"{ch} -> {name}" for ch, name in sorted(names.items())]
        return "  ".join(parts)

    def draw(
        self,
        mode: str,
        state: int,
        compiled: CompiledSpec | None = None,
        location: int | None = None,
        caption: str | None = None,
    ) -> str | NDArray[np.uint8]:
        """The map with the agent at ``state`` and the regions seen from ``location``:
        ``"ansi"``, text (one line per row, the agent ``@``, then the caption); else an
        ``(H, W, 3)`` uint8 image with the caption below it."""
        cells, names = self.symbols(state, compiled, location)
        r, c = int(self.layout.row[state]), int(self.layout.col[state])
        below = self.caption(names, caption)
        if mode == "ansi":
            cells[r][c] = "@"
            text = "\n".join("".join(line) for line in cells)
            return text + ("\n" + below if below else "") + "\n"
        return _with_caption(self._image(cells, r, c), below)

    def _image(self, cells: list[list[str]], r: int, c: int) -> NDArray[np.uint8]:
        """The cells as coloured squares, the agent a black disc in cell ``(r, c)``."""
        rows, cols = self.layout.rows, self.layout.cols
        size = max(6, min(32, 512 // max(rows, cols)))
        lut = np.array(list(_COLOURS.values()), dtype=np.uint8)
        index = {ch: i for i, ch in enumerate(_COLOURS)}
        codes = np.array([[index.get(ch, index["a"]) for ch in line] for line in cells])
        image = np.repeat(np.repeat(lut[codes], size, axis=0), size, axis=1)
        image[::size, :] = _GRID_LINE
        image[:, ::size] = _GRID_LINE
        yy, xx = np.mgrid[0:size, 0:size]
        centre = (size - 1) / 2
        disc = (yy - centre) ** 2 + (xx - centre) ** 2 <= (size * 0.33) ** 2
        block = image[r * size : (r + 1) * size, c * size : (c + 1) * size]
        block[disc] = (0, 0, 0)
        out: NDArray[np.uint8] = image
        return out


def _with_caption(image: NDArray[np.uint8], text: str) -> NDArray[np.uint8]:
    """``image`` with a white strip below it holding ``text`` (Pillow's default font)."""
    from PIL import Image, ImageDraw

    height, width = image.shape[:2]
    width = max(width, _CAPTION_WIDTH)  # constant per map: video frames keep one size
    canvas = Image.new("RGB", (width, height + _CAPTION_HEIGHT), (255, 255, 255))
    canvas.paste(Image.fromarray(image), (0, 0))
    ImageDraw.Draw(canvas).text((4, height + 3), text, fill=(0, 0, 0))
    out: Any = np.asarray(canvas, dtype=np.uint8)
    return np.ascontiguousarray(out)
