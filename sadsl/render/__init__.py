"""Pictures of compiled specs: Graphviz automata (``to_dot``, ``draw``), Phi heatmaps, and
the notebook displays (:mod:`sadsl.render.notebook`).

Importing this package registers the notebook displays and loads nothing heavy; the
drawing modules (numpy, Graphviz, matplotlib) load on first use (PEP 562).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..support.lazy import lazy_attributes
from .notebook import compiled_bundle, compiled_text, run_html, spec_markdown

if TYPE_CHECKING:
    from .dot import (
        ANNOTATIONS,
        COMPACT_ABOVE,
        DOT_FORMATS,
        PNG_DPI,
        GraphvizError,
        GraphvizMissingError,
        Layout,
        draw,
        to_dot,
    )
    from .heatmap import (
        FIGURE_FORMATS,
        MatplotlibMissingError,
        grid_axes,
        live_locations,
        plot_potential,
        save_figure,
    )
    from .labels import pretty_guard

__all__ = [
    "ANNOTATIONS",
    "COMPACT_ABOVE",
    "DOT_FORMATS",
    "FIGURE_FORMATS",
    "PNG_DPI",
    "GraphvizError",
    "GraphvizMissingError",
    "Layout",
    "MatplotlibMissingError",
    "compiled_bundle",
    "compiled_text",
    "draw",
    "grid_axes",
    "live_locations",
    "plot_potential",
    "pretty_guard",
    "run_html",
    "save_figure",
    "spec_markdown",
    "to_dot",
]

_DOT = "ANNOTATIONS COMPACT_ABOVE DOT_FORMATS PNG_DPI GraphvizError GraphvizMissingError"
_DOT += " Layout draw to_dot"
_HEATMAP = "FIGURE_FORMATS MatplotlibMissingError grid_axes live_locations plot_potential"
_HEATMAP += " save_figure"
# name -> module that defines it, loaded on first attribute access
_LAZY = {
    **dict.fromkeys(_DOT.split(), "sadsl.render.dot"),
    **dict.fromkeys(_HEATMAP.split(), "sadsl.render.heatmap"),
    "pretty_guard": "sadsl.render.labels",
}

__getattr__ = lazy_attributes(__name__, _LAZY, globals())
