"""Heatmaps of Phi(s, q), one panel per location, as in the paper's Fig. 1 (right)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..compile import CompiledSpec
from ..errors import SadslError
from ..support.arguments import arg, check_index, check_instance
from .figures import FIGURE_FORMATS, save_figure
from .panels import PanelGrid
from .plane import Plane, plane

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "FIGURE_FORMATS",
    "MatplotlibMissingError",
    "grid_axes",
    "live_locations",
    "plot_potential",
    "save_figure",
]

#: Output suffixes :func:`save_figure` writes.
#: Region outline colours, in declaration order; each outline has a black halo.
REGION_COLOURS = ("#D55E00", "#FFFFFF", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#009E73")
_WALL = "#3a3a3a"
#: Fixed metadata per format, so that the same figure always gives the same bytes.

Cell = tuple[int, int]


class MatplotlibMissingError(SadslError):
    """Heatmaps need matplotlib, which is not installed."""


def _matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise MatplotlibMissingError.single(
            "E705",
            "potential heatmaps need matplotlib, which is not installed",
            None,
            "pip install 'sadsl[plot]'",
        ) from None


def grid_axes(compiled: CompiledSpec) -> tuple[int, int]:
    """(row variable, column variable) indices of a two-variable spec: ``x`` is the row
    when the names are x and y (see :func:`sadsl.render.plane.plane` for more variables)."""
    p = plane(compiled)
    return p.row, p.col


def live_locations(compiled: CompiledSpec) -> tuple[int, ...]:
    """The locations that are neither sink: Phi is 0 on the accepting one by definition."""
    return tuple(
        q for q in range(compiled.n_locations) if q not in (compiled.accepting, compiled.rejecting)
    )


_WHERE = "sadsl.plot_potential"


def _pick(compiled: CompiledSpec, locations: Iterable[str | int] | None) -> list[int]:
    if locations is None:
        return list(live_locations(compiled))
    a = arg(_WHERE, "locations")
    if isinstance(locations, str | bytes) or not isinstance(locations, Iterable):
        raise a.type_problem("a list of location names or indices", locations)
    out = []
    for loc in locations:
        if isinstance(loc, str):
            if loc not in compiled.locations:
                import difflib

                close = difflib.get_close_matches(loc, compiled.locations, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise a.value_problem(f"has no location named {loc!r}{hint}")
            out.append(compiled.location_index(loc))
        else:
            out.append(check_index(a, loc, compiled.n_locations, "location index"))
    if not out:
        raise a.value_problem("is empty: no locations to draw")
    return out


def _iterable_of_cells(name: str, value: object) -> None:
    if value is not None and (isinstance(value, str | bytes) or not isinstance(value, Iterable)):
        raise arg(_WHERE, name).type_problem("a list of cells (x, y)", value)


def _tex_safe(text: str) -> str:
    return text.replace("$", r"\$")


def _cells(
    cells: Iterable[Sequence[int]] | None, what: str, lo: Sequence[int], hi: Sequence[int]
) -> list[Cell]:
    out = []
    a = arg(_WHERE, what + ("" if what == "start" else "s"))
    for cell in cells or ():
        if (
            isinstance(cell, str | bytes)
            or not isinstance(cell, Sequence)
            or len(cell) != 2
            or not all(isinstance(c, int | np.integer) and not isinstance(c, bool) for c in cell)
        ):
            raise a.type_problem("a cell (x, y) of two integers", cell)
        x, y = int(cell[0]), int(cell[1])
        if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
            raise a.value_problem(
                f"has the cell {(x, y)}, which lies outside the spec's domain "
                f"[{lo[0]}, {hi[0]}] x [{lo[1]}, {hi[1]}]"
            )
        out.append((x, y))
    return sorted(set(out))


def plot_potential(
    compiled: CompiledSpec,
    *,
    walls: Iterable[Sequence[int]] | None = None,
    start: Sequence[int] | None = None,
    locations: Iterable[str | int] | None = None,
    axes: Sequence[str] | None = None,
    at: Mapping[str, int] | None = None,
) -> Figure:
    """Phi(s, q) on the grid, one panel per location (default: every non-sink one).

    The row variable (``x``) grows upwards (NORTH up) and the column variable (``y``) to
    the right; regions are outlined, ``walls`` (cells ``(x, y)``) filled dark and ``start``
    starred.  Panels share one colour scale.  A spec over more than two int variables is
    drawn on the plane of ``axes`` (default: its first two) with the others held at the
    values ``at`` gives.  Raises :class:`~sadsl.errors.NotApplicableError` unless the spec
    has int variables and dense tables.
    """
    check_instance(
        arg(_WHERE, "compiled"),
        compiled,
        CompiledSpec,
        "a CompiledSpec",
        "compile the spec first: sadsl.compile_spec(sadsl.load(path))",
    )
    _iterable_of_cells("walls", walls)
    view = plane(compiled, axes, at)
    row, col = view.row, view.col
    _matplotlib()
    qs = _pick(compiled, locations)
    var = compiled.space.variables
    lo = (int(var[row].lo), int(var[col].lo))
    hi = (int(var[row].hi), int(var[col].hi))
    wall_cells = _cells(walls, "wall", lo, hi)
    start_cell = _cells([start], "start", lo, hi)[0] if start is not None else None
    assert compiled.potential is not None
    cut = view.index(compiled)
    tables = [compiled.potential[q][cut] for q in qs]
    if row > col:
        tables = [t.T for t in tables]
    return _draw(compiled, qs, tables, lo, hi, wall_cells, start_cell, view)


def _draw(
    compiled: CompiledSpec,
    qs: list[int],
    tables: list[NDArray[np.float64]],
    lo: tuple[int, int],
    hi: tuple[int, int],
    walls: list[Cell],
    start: Cell | None,
    view: Plane,
) -> Figure:
    from matplotlib import colormaps
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    grid = PanelGrid.of(len(qs), (hi[0] - lo[0] + 1, hi[1] - lo[1] + 1))
    fig = Figure(figsize=grid.size)
    finite = [t[np.isfinite(t)] for t in tables]
    vmax = max((float(f.max()) for f in finite if f.size), default=1.0) or 1.0
    norm = Normalize(vmin=0.0, vmax=vmax)
    cmap = colormaps["viridis"].with_extremes(bad="#bbbbbb")
    extent = (lo[1] - 0.5, hi[1] + 0.5, lo[0] - 0.5, hi[0] + 0.5)
    regions = list(compiled.automaton.regions.items())
    image: Any = None
    for k, q in enumerate(qs):
        ax = fig.add_axes(grid.panel(k), label=f"potential:{compiled.locations[q]}")
        image = ax.imshow(
            np.ma.masked_invalid(tables[k]),
            origin="lower",
            cmap=cmap,
            norm=norm,
            extent=extent,
            interpolation="nearest",
            aspect="auto",
        )
        eta = float(compiled.eta[q])
        eta_text = "∞" if math.isinf(eta) else str(int(eta))
        title = f"{compiled.locations[q]}   η = {eta_text}"
        ax.set_title(_tex_safe(title), fontsize=grid.title_size, pad=3)
        for i, (_name, region) in enumerate(regions):
            shown = [b for b in map(view.project, region.boxes) if b is not None]
            _outline(ax, shown, REGION_COLOURS[i % len(REGION_COLOURS)], grid.small)
        if walls:
            _fill_cells(ax, walls)
        if start is not None:
            ax.plot(
                [start[1]],
                [start[0]],
                marker="*",
                markersize=6 if grid.small else 12,
                color="white",
                markeredgecolor="black",
                linestyle="none",
                gid="start",
            )
        first, lowest = grid.first_col(k), grid.lowest(k)
        for axis, outer in ((ax.xaxis, lowest), (ax.yaxis, first)):
            if grid.small and not outer:
                axis.set_ticks([])  # hundreds of tiny panels: ticks on the outer ones only
            else:
                axis.set_major_locator(MaxNLocator(4 if grid.small else 6, integer=True))
        ax.tick_params(labelsize=grid.tick_size, length=2, labelleft=first, labelbottom=lowest)
        if first:
            label = _tex_safe(view.names[view.row]) + " (north ↑)"
            ax.set_ylabel(label, fontsize=grid.tick_size + 1)
        if lowest:
            label = _tex_safe(view.names[view.col]) + " (east →)"
            ax.set_xlabel(label, fontsize=grid.tick_size + 1)
    bar = fig.colorbar(image, cax=fig.add_axes(grid.colour_bar(), label="colorbar"))
    bar.set_label("Φ(s, q)")
    bar.ax.tick_params(labelsize=8)
    _legend(fig, regions, bool(walls), start is not None)
    name = compiled.name or "the automaton"
    title = f"Φ(s, q) of {name}" + (f", {view.caption}" if view.caption else "")
    fig.suptitle(_tex_safe(title), y=1 - 0.12 / grid.size[1], va="top")
    return fig


def _legend(fig: Figure, regions: list[tuple[str, Any]], walls: bool, start: bool) -> None:
    from matplotlib.lines import Line2D

    handles = [
        Line2D(
            [],
            [],
            color=REGION_COLOURS[i % len(REGION_COLOURS)],
            linewidth=2,
            label=name,
            path_effects=_halo(2),
        )
        for i, (name, _r) in enumerate(regions)
    ]
    if walls:
        handles.append(Line2D([], [], color=_WALL, linewidth=6, label="wall"))
    if start:
        handles.append(
            Line2D(
                [],
                [],
                linestyle="none",
                marker="*",
                color="white",
                markeredgecolor="black",
                markersize=10,
                label="start",
            )
        )
    if handles:
        legend = fig.legend(
            handles=handles,
            loc="lower center",
            bbox_to_anchor=(0.5, 0.0),
            ncols=min(len(handles), 8),
            frameon=False,
            fontsize=9,
        )
        for text in legend.get_texts():
            text.set_text(_tex_safe(text.get_text()))


def _halo(width: float) -> list[Any]:
    from matplotlib.patheffects import Normal, Stroke

    return [Stroke(linewidth=width + 1.6, foreground="black"), Normal()]


def _outline(ax: Any, boxes: Sequence[Sequence[Any]], colour: str, small: bool) -> None:
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    rects = [
        Rectangle(
            (float(y.lo) - 0.5, float(x.lo) - 0.5),
            float(y.hi - y.lo) + 1.0,
            float(x.hi - x.lo) + 1.0,
        )
        for x, y in boxes
    ]
    width = 1.0 if small else 1.8
    outlines = PatchCollection(
        rects, facecolor="none", edgecolor=colour, linewidth=width, gid="region"
    )
    outlines.set_path_effects(_halo(width))
    ax.add_collection(outlines)


def _fill_cells(ax: Any, cells: list[Cell]) -> None:
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    rects = [Rectangle((y - 0.5, x - 0.5), 1.0, 1.0) for x, y in cells]
    ax.add_collection(PatchCollection(rects, facecolor=_WALL, edgecolor="none", gid="walls"))
