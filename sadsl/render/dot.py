"""A compiled automaton as Graphviz DOT text (deterministic), and rendering it with ``dot``.

PNG is rendered at print resolution (:data:`PNG_DPI`, 300 dpi; ``dot``'s default is 96);
SVG and PDF are vector formats and do not depend on it.
"""

from __future__ import annotations

import math
import re
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import Literal

from ..compile import CompiledSpec
from ..errors import Diagnostic, SadslError
from ..support.arguments import (
    arg,
    check_choice,
    check_instance,
    check_number,
    check_path,
    check_strings,
)
from ..support.outputs import atomic_write_bytes, atomic_write_text
from .labels import dot_attrs, dot_string, html_text, number, pretty_guard

__all__ = [
    "ANNOTATIONS",
    "COMPACT_ABOVE",
    "DOT_FORMATS",
    "PNG_DPI",
    "GraphvizError",
    "GraphvizMissingError",
    "Layout",
    "draw",
    "pretty_guard",
    "to_dot",
]

#: What ``annotate`` may ask for: eta per location, Phi_sym per edge.
ANNOTATIONS = ("eta", "phi_sym")
#: Output suffixes :func:`draw` understands.
DOT_FORMATS = ("dot", "svg", "png", "pdf")
#: The resolution of PNG automata (dots per inch): print quality.
PNG_DPI = 300
#: Above this many locations, ``layout="auto"`` draws the compact layout.
COMPACT_ABOVE = 40
#: Edge colours of the compact layout, one per guard (Okabe-Ito without yellow, then Tol).
PALETTE = (
    "#0072B2",
    "#D55E00",
    "#009E73",
    "#CC79A7",
    "#E69F00",
    "#56B4E9",
    "#000000",
    "#882255",
    "#999933",
    "#332288",
)

Layout = Literal["auto", "full", "compact"]
_GREY = "gray45"


class GraphvizMissingError(SadslError):
    """The Graphviz ``dot`` program is not on PATH (it is needed for svg, png and pdf)."""

    def __init__(self, dot_path: Path | None) -> None:
        self.dot_path = dot_path
        wrote = f"; wrote {dot_path} instead" if dot_path is not None else ""
        super().__init__(
            [
                Diagnostic(
                    "error",
                    "E702",
                    f"the Graphviz 'dot' program is not on PATH{wrote}",
                    None,
                    "install Graphviz: apt-get install graphviz (or brew install graphviz)",
                )
            ]
        )


class GraphvizError(SadslError):
    """``dot`` ran but failed (its message is quoted)."""


# -- the graph -----------------------------------------------------------------------------


_LAYOUTS = ("auto", "full", "compact")
_COMPILE = "compile the spec first: sadsl.compile_spec(sadsl.load(path))"


def _check_annotate(where: str, annotate: object) -> frozenset[str]:
    return frozenset(check_strings(arg(where, "annotate"), annotate, ANNOTATIONS))


def to_dot(compiled: CompiledSpec, *, annotate: Iterable[str] = (), layout: Layout = "auto") -> str:
    """The automaton as DOT text: the same input always gives the same bytes.

    Nodes are ``n0, n1, ...`` in location order with the names as escaped labels; an
    invisible ``init`` node points at the initial location; the accepting sink is a double
    circle, the rejecting sink (and every edge into it) grey and dashed.  ``annotate`` adds
    ``"eta"`` per location and/or ``"phi_sym"`` per edge (infinity as ∞).

    ``layout="compact"`` (what ``"auto"`` picks above :data:`COMPACT_ABOVE` locations)
    puts each eta level in one column, writes self-loops (``↻``) and edges into the
    rejecting sink (``✗``) into the source node, and colours the other edges by guard
    with a legend instead of labelling them (docs/pictures.md).
    """
    where = "sadsl.to_dot"
    check_instance(arg(where, "compiled"), compiled, CompiledSpec, "a CompiledSpec", _COMPILE)
    wanted = _check_annotate(where, annotate)
    check_choice(arg(where, "layout"), layout, _LAYOUTS)
    compact = layout == "compact" or (layout == "auto" and compiled.n_locations > COMPACT_ABOVE)
    return "\n".join(_Writer(compiled, wanted, compact).lines()) + "\n"


_Edge = tuple[int, int, str, float]  # src, dst, guard text, Phi_sym


class _Writer:
    """Builds the DOT lines; one instance per call of :func:`to_dot`."""

    def __init__(self, c: CompiledSpec, annotate: frozenset[str], compact: bool) -> None:
        self.c = c
        self.eta = "eta" in annotate
        self.phi = "phi_sym" in annotate
        self.compact = compact
        self.sinks = {c.accepting} | ({c.rejecting} if c.rejecting is not None else set())
        edges: list[_Edge] = [
            (int(s), int(d), g, float(p))
            for s, d, g, p in zip(c.edge_src, c.edge_dst, c.edge_guard, c.phi_sym, strict=True)
        ]
        self.edges = edges
        self.drawn = [e for e in edges if not (compact and self._folded(e))]
        guards = [g for _s, _d, g, _p in self.drawn]
        self.guards = sorted(set(guards), key=guards.index)  # first-seen order
        self.coloured = compact and len(self.guards) <= len(PALETTE)
        self.colour = dict(zip(self.guards, PALETTE, strict=False)) if self.coloured else {}

    def _folded(self, e: _Edge) -> bool:
        """Compact layout: self-loops and edges into the rejecting sink go into the node."""
        s, d, _g, _p = e
        return s == d or d == self.c.rejecting

    def lines(self) -> list[str]:
        c = self.c
        title = c.name or "automaton"
        size, edge_size = ("9", "8") if self.compact else ("12", "10")
        graph = [("rankdir", "LR"), ("fontname", '"Helvetica"')]
        if self.compact:
            graph += [("ranksep", "0.9"), ("nodesep", "0.08"), ("newrank", "true")]
            graph += [("labelloc", "t"), ("labeljust", "l"), ("label", self._legend())]
        node = [("shape", "circle"), ("fontname", '"Helvetica"'), ("fontsize", size)]
        if self.compact:
            node.append(("margin", "0.02"))
        edge = [("fontname", '"Helvetica"'), ("fontsize", edge_size), ("arrowsize", "0.7")]
        out = [
            f"// {title}: drawn by sadsl viz; regenerate it from the spec, do not edit",
            f"digraph {dot_string(title)} {{",
            f"  graph{dot_attrs(graph)};",
            f"  node{dot_attrs(node)};",
            f"  edge{dot_attrs(edge)};",
            '  init [shape=point, style=invis, width=0, height=0, label=""];',
            f"  init -> n{c.initial};",
        ]
        out.extend(self._nodes())
        if self.compact:
            out.extend(self._ranks())
        out.extend(self._edges())
        out.append("}")
        return out

    # nodes ---------------------------------------------------------------------------------
    def _node_label(self, q: int) -> str:
        c = self.c
        lines = [c.locations[q]]
        if self.eta:
            lines.append(f"η = {number(float(c.eta[q]))}")
        if self.compact and q not in self.sinks:
            for e in self.edges:
                if e[0] == q and self._folded(e):
                    mark = "↻" if e[1] == q else "✗"
                    phi = f" ({number(e[3])})" if self.phi else ""
                    lines.append(f"{mark} {pretty_guard(e[2], None)}{phi}")
        return "\n".join(lines)

    def _nodes(self) -> list[str]:
        c = self.c
        out = []
        for q in range(c.n_locations):
            attrs = [("label", dot_string(self._node_label(q)))]
            if q == c.accepting:
                attrs.append(("shape", "doublecircle"))
            if q == c.rejecting:
                attrs += [("style", "dashed"), ("color", _GREY), ("fontcolor", _GREY)]
            out.append(f"  n{q}{dot_attrs(attrs)};")
        return out

    def _ranks(self) -> list[str]:
        """One column per eta level, ordered by invisible edges between level headers."""
        c = self.c
        levels: dict[float, list[int]] = {}
        for q in range(c.n_locations):
            levels.setdefault(float(c.eta[q]), []).append(q)
        # highest eta first; the rejecting sink's infinity last, next to the accepting sink
        order = sorted(levels, key=lambda e: (math.isinf(e), -e))
        out, heads = [], []
        for k, level in enumerate(order):
            heads.append(f"eta{k}")
            members = " ".join(f"n{q};" for q in levels[level])
            header = dot_string("η = " + number(level))
            out.append(
                f"  {{ rank=same; eta{k} [shape=plaintext, fontsize=11, label={header}]; "
                f"{members} }}"
            )
        if len(heads) > 1:
            out.append(f"  {' -> '.join(heads)} [style=invis];")
        return out

    def _legend(self) -> str:
        """The compact layout's key, as an HTML-like graph label."""
        c = self.c
        rows = [
            f'<TR><TD COLSPAN="2" ALIGN="LEFT"><B>{html_text(c.name or "automaton")}</B>'
            f" ({c.n_locations} locations, {len(self.edges)} edges)</TD></TR>"
        ]
        if self.coloured:
            for g in self.guards:
                swatch = f'BGCOLOR="{self.colour[g]}" FIXEDSIZE="TRUE" WIDTH="22" HEIGHT="10"'
                text = html_text(pretty_guard(g, None))
                rows.append(f'<TR><TD {swatch}></TD><TD ALIGN="LEFT">{text}</TD></TR>')
        elif self.guards:
            rows.append(
                f'<TR><TD COLSPAN="2" ALIGN="LEFT">{len(self.guards)} distinct guards, not drawn'
                " (sadsl compile SPEC lists them)</TD></TR>"
            )
        notes = []
        if any(e[0] == e[1] and e[0] not in self.sinks for e in self.edges):
            notes.append("↻ g: a self-loop on g")
        if c.rejecting is not None and any(
            e[1] == c.rejecting and e[0] != c.rejecting for e in self.edges
        ):
            notes.append(f"✗ g: on g, to the rejecting sink {c.locations[c.rejecting]}")
        notes.append("the sinks' true self-loops are implied")
        for note in notes:
            rows.append(f'<TR><TD COLSPAN="2" ALIGN="LEFT">{html_text(note)}</TD></TR>')
        table = '<TABLE BORDER="0" CELLBORDER="0" CELLSPACING="2">' + "".join(rows) + "</TABLE>"
        return f"<{table}>"

    # edges ---------------------------------------------------------------------------------
    def _edges(self) -> list[str]:
        c = self.c
        out = []
        for s, d, g, p in self.drawn:
            attrs: list[tuple[str, str]] = []
            label = [] if self.compact else [pretty_guard(g)]
            if self.phi:
                label.append(number(p) if self.compact else f"Φsym = {number(p)}")
            if label:
                attrs.append(("label", dot_string("\n".join(label))))
            if self.coloured:
                attrs.append(("color", dot_string(self.colour[g])))
                if self.phi:
                    attrs.append(("fontcolor", dot_string(self.colour[g])))
            if d == c.rejecting:
                attrs += [("style", "dashed"), ("color", _GREY), ("fontcolor", _GREY)]
            if self.compact and c.eta[d] >= c.eta[s]:
                attrs.append(("constraint", "false"))  # keep the eta columns in order
            out.append(f"  n{s} -> n{d}{dot_attrs(attrs)};")
        return out


# -- rendering with the dot binary -----------------------------------------------------------

_PDF_DATE = re.compile(rb"/CreationDate \(D:(\d{14})")


def _fixed_pdf_date(data: bytes) -> bytes:
    """Cairo stamps the time; pin it (same length, so the xref offsets stay valid)."""
    return _PDF_DATE.sub(b"/CreationDate (D:19700101000000", data)


def _with_dpi(text: str, dpi: int) -> str:
    """The DOT text with a ``dpi`` graph attribute (as ``dot -Gdpi=``), after the header."""
    head, graph, rest = text.split("\n", 2)
    return f"{head}\n{graph}\n  graph[dpi={dpi}];\n{rest}"


def _run_dot(text: str, fmt: str) -> bytes:
    """Lay out and render with the ``dot`` program, through the ``graphviz`` package."""
    import graphviz

    if shutil.which("dot") is None:
        raise GraphvizMissingError(None)
    try:
        data: bytes = graphviz.pipe("dot", fmt, text.encode("utf-8"), quiet=True)
    except graphviz.ExecutableNotFound:
        raise GraphvizMissingError(None) from None
    except graphviz.CalledProcessError as exc:
        stderr = exc.stderr.decode("utf-8", "replace") if isinstance(exc.stderr, bytes) else ""
        message = stderr.strip() or f"exit status {exc.returncode}"
        raise GraphvizError.single("E703", f"Graphviz dot failed: {message}") from None
    return _fixed_pdf_date(data) if fmt == "pdf" else data


def draw(
    compiled: CompiledSpec,
    path: str | Path,
    *,
    annotate: Iterable[str] = (),
    layout: Layout = "auto",
    dpi: int = PNG_DPI,
) -> Path:
    """Write the automaton to ``path``; the suffix picks the format (dot, svg, png, pdf).

    svg/png/pdf need the Graphviz ``dot`` program; without it the DOT text is written next
    to ``path`` (suffix ``.dot``) and :class:`GraphvizMissingError` is raised.  ``dpi``:
    the resolution of png output (default :data:`PNG_DPI`, 300).
    """
    where = "sadsl.draw"
    check_instance(arg(where, "compiled"), compiled, CompiledSpec, "a CompiledSpec", _COMPILE)
    target = check_path(arg(where, "path"), path)
    dpi = check_number(arg(where, "dpi"), dpi, lo=1, hi=2400, integer=True)
    fmt = target.suffix.lower().lstrip(".")
    if fmt not in DOT_FORMATS:
        raise arg(where, "path").value_problem(
            f"names {target.name!r}: an automaton is drawn as .dot, .svg, .png or .pdf (use "
            "one of these suffixes)"
        )
    text = to_dot(compiled, annotate=annotate, layout=layout)
    if fmt == "dot":
        atomic_write_text(target, text)
        return target
    try:
        data = _run_dot(_with_dpi(text, dpi) if fmt == "png" else text, fmt)
    except GraphvizMissingError:
        fallback = target.with_suffix(".dot")
        atomic_write_text(fallback, text)
        raise GraphvizMissingError(fallback) from None
    atomic_write_bytes(target, data)
    return target
