"""Saving matplotlib figures byte-stably (fixed metadata and SVG hash salt), atomically."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from ..support.outputs import atomic_write_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIGURE_FORMATS", "save_figure"]

FIGURE_FORMATS = ("png", "svg", "pdf")
_METADATA: dict[str, dict[str, str | None]] = {
    "png": {"Software": "sadsl"},
    "svg": {"Date": None, "Creator": "sadsl"},
    "pdf": {"CreationDate": None, "ModDate": None, "Creator": "sadsl", "Producer": "sadsl"},
}


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Save ``fig`` as png, svg or pdf (from the suffix): the same figure gives the same bytes."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in FIGURE_FORMATS:
        raise ValueError(f"cannot save a figure as {target.name!r} (use .png, .svg or .pdf)")
    if fig.canvas is None or not hasattr(fig.canvas, "print_figure"):
        FigureCanvasAgg(fig)
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "sadsl", "svg.id": "sadsl", "pdf.compression": 6}):
        fig.savefig(buf, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
    atomic_write_bytes(target, buf.getvalue())
    return target
