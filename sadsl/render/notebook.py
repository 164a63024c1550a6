"""How sadsl's values look in Jupyter: specs as canonical source, automata as SVG.

* ``Spec``: ``_repr_markdown_`` is the canonical source (:func:`sadsl.format_spec`) in a
  code block; ``repr`` is one short line (:mod:`sadsl.ir`).
* ``CompiledSpec``: ``_repr_mimebundle_`` is the automaton drawn by Graphviz as SVG
  (:func:`sadsl.to_dot`, through the ``graphviz`` package) with a text listing of the
  locations and edges as ``text/plain``; without the ``dot`` program, the text only.
* A training result (``sadsl.train``'s ``RunRecord``): :func:`run_html`, its summary and
  learning curve as HTML (an SVG polyline, no matplotlib), registered with IPython's HTML
  formatter by type name, so the experiments layer needs no display code.

``import sadsl`` registers them (:mod:`sadsl.support.display`, and IPython's formatter when
sadsl is imported inside IPython); the pictures are made on first display, so importing
stays light.
"""

from __future__ import annotations

import html
import math
import shutil
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ..support.display import register

if TYPE_CHECKING:
    from ..compile import CompiledSpec
    from ..ir import Spec

__all__ = ["compiled_bundle", "compiled_text", "run_html", "spec_markdown"]


def spec_markdown(spec: Spec) -> str:
    """The canonical source of ``spec`` as a Markdown code block."""
    from ..syntax import format_spec

    return "```\n" + format_spec(spec).rstrip("\n") + "\n```"


def compiled_text(compiled: CompiledSpec) -> str:
    """The locations and edges of a compiled automaton as text."""
    names = compiled.locations
    rej = compiled.rejecting
    head = (
        f"CompiledSpec {compiled.name or '(unnamed)'}: {compiled.n_locations} locations, "
        f"{len(compiled.edge_src)} edges; initial {names[compiled.initial]}, "
        f"accepting {names[compiled.accepting]}"
        + (f", rejecting {names[rej]}" if rej is not None else "")
    )
    edges = [
        f"  {names[int(s)]} -> {names[int(d)]} on {g}"
        for s, d, g in zip(compiled.edge_src, compiled.edge_dst, compiled.edge_guard, strict=True)
    ]
    return "\n".join([head, *edges])


def compiled_bundle(compiled: CompiledSpec) -> dict[str, str]:
    """``{"image/svg+xml": ..., "text/plain": ...}``; the text only without ``dot``."""
    text = compiled_text(compiled)
    if shutil.which("dot") is None:
        return {"text/plain": text}
    import graphviz

    from .dot import to_dot

    try:
        svg = graphviz.Source(to_dot(compiled)).pipe(format="svg").decode("utf-8")
    except (graphviz.ExecutableNotFound, graphviz.CalledProcessError):
        return {"text/plain": text}
    return {"image/svg+xml": svg, "text/plain": text}


def _curve_svg(xs: Sequence[float], ys: Sequence[float], width: int = 360) -> str:
    height = 120
    points = [(x, y) for x, y in zip(xs, ys, strict=False) if math.isfinite(y)]
    if not points:
        return ""
    x0, x1 = min(x for x, _ in points), max(x for x, _ in points)
    span = (x1 - x0) or 1.0
    line = " ".join(
        f"{8 + (x - x0) / span * (width - 16):.1f},{height - 8 - y * (height - 16):.1f}"
        for x, y in points
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}">'
        f'<rect x="8" y="8" width="{width - 16}" height="{height - 16}" fill="none" '
        f'stroke="#ccc"/><polyline points="{line}" fill="none" stroke="#0072B2" '
        'stroke-width="2"/></svg>'
    )


def run_html(record: Any) -> str:
    """A run's summary (a table) and its exact-acceptance curve (0 to 1) as HTML.

    ``record`` has ``summary() -> dict`` and ``curve: {"episode": [...],
    "exact_acceptance": [...]}`` (``sadsl.RunRecord``)."""
    summary: Mapping[str, Any] = record.summary()
    rows = "".join(
        f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
        f"<td>{html.escape(str(v))}</td></tr>"
        for k, v in summary.items()
    )
    curve = record.curve
    svg = _curve_svg(curve.get("episode", []), curve.get("exact_acceptance", []))
    caption = "exact acceptance per checkpoint" if svg else ""
    return f"<div><table>{rows}</table><div>{svg}</div><small>{caption}</small></div>"


def register_ipython() -> bool:
    """Register :func:`run_html` for ``RunRecord`` with the running IPython shell (by type
    name: nothing is imported); False outside IPython."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    if shell is None:
        return False
    html_formatter = shell.display_formatter.formatters["text/html"]
    html_formatter.for_type_by_name("sadsl.experiments.run", "RunRecord", run_html)
    return True


register("spec", spec_markdown)
register("compiled", compiled_bundle)
register_ipython()
