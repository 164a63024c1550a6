"""Pictures of compiled specs: Graphviz automata (``to_dot``, ``render``) and Phi heatmaps."""

from .dot import (
    ANNOTATIONS,
    COMPACT_ABOVE,
    DOT_FORMATS,
    PNG_DPI,
    GraphvizError,
    GraphvizMissingError,
    Layout,
    render,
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
    "grid_axes",
    "live_locations",
    "plot_potential",
    "pretty_guard",
    "render",
    "save_figure",
    "to_dot",
]
