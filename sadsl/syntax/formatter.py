"""IR (and, when known, its source layout) -> canonical ``.sa`` text.

``format_spec(spec)`` prints one statement per line, the fewest parentheses that keep
each expression's tree, and one blank line between groups of declarations (spec name,
variables, regions, body).  Statements keep their source order when the IR has spans
(``parse`` gives them); a spec built in Python is printed in that group order.

Given the :class:`~sadsl.syntax.layout.Layout` of the source, comments are kept:

* a comment on a line of its own goes with the statement below it (or, after the last
  statement of a block, before its ``}``; after the last statement of the file, at the
  end), indented like that statement;
* a comment after code stays at the end of that statement's line, after two spaces;
* a comment inside a statement wrapped over several lines goes on its own line just
  before the statement (the statement is printed on one line);
* a blank line next to a comment is kept (one at most); other blank lines inside a
  group are dropped.

``parse(format_spec(spec)) == spec`` for every spec, formatting is idempotent, and the
comments come out in their source order.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import Span
from ..ir import Automaton, AutomatonImport, Edge, Formula, Spec, Variable
from .layout import Comment, Layout
from .printer import format_expr, format_guard, format_name, format_number

__all__ = ["format_source", "format_spec"]

Pos = tuple[int, int]  # (line, column) in the source


@dataclass
class _Stmt:
    """One printed line: its text, group and source extent (if known), and its comments."""

    text: str
    group: str  # spec, var, region, body (top level); auto (inside the automaton)
    start: Pos | None = None
    end_line: int | None = None
    leading: list[Comment] = field(default_factory=list)
    inner: list[Comment] = field(default_factory=list)  # from inside a wrapped statement
    trailing: Comment | None = None


def _extent(first: Span | None, last: Span | None) -> tuple[Pos | None, int | None]:
    if first is None or first.source is None:
        return None, None
    end = last.end_line if last is not None and last.source is not None else first.end_line
    return (first.line, first.column), end


def _variables(variables: tuple[Variable, ...]) -> list[_Stmt]:
    """Variables declared together (``var x, y : ...``) stay together."""
    out: list[_Stmt] = []
    run: list[Variable] = []

    def flush() -> None:
        if not run:
            return
        v = run[0]
        names = ", ".join(format_name(w.name) for w in run)
        text = f"var {names} : {v.kind} [{format_number(v.lo)}, {format_number(v.hi)}]"
        start, end = _extent(v.span, v.domain_span)
        out.append(_Stmt(text, "var", start, end))
        run.clear()

    for v in variables:
        same = (
            run
            and v.domain_span is not None
            and v.domain_span == run[0].domain_span
            and (v.kind, v.lo, v.hi) == (run[0].kind, run[0].lo, run[0].hi)
        )
        if not same:
            flush()
        run.append(v)
    flush()
    return out


def _name_lines(
    keyword: str, names: tuple[str, ...], spans: tuple[Span | None, ...]
) -> list[_Stmt]:
    """``initial``/``accepting``/``locations`` lines: one per source statement if known."""
    if not names:
        return []
    if len(spans) != len(names) or any(s is None or s.source is None for s in spans):
        return [_Stmt(f"{keyword} {', '.join(format_name(n) for n in names)}", "auto")]
    out: list[_Stmt] = []
    by_line: dict[int, list[tuple[str, Span]]] = {}
    for n, s in zip(names, spans, strict=True):
        assert s is not None
        by_line.setdefault(s.line, []).append((n, s))
    for line in sorted(by_line):
        group = by_line[line]
        text = f"{keyword} {', '.join(format_name(n) for n, _ in group)}"
        first = group[0][1]
        out.append(_Stmt(text, "auto", (line, first.column), line))
    return out


def _edge(e: Edge) -> _Stmt:
    text = f"{format_name(e.src)} -> {format_name(e.dst)} on {format_guard(e.guard)}"
    start, end = _extent(e.src_span or e.span, e.span)
    return _Stmt(text, "auto", start, end)


def _automaton(a: Automaton, braces: list[Pos]) -> list[_Stmt]:
    header = _Stmt("automaton {", "body", *_extent(a.span, a.span))
    inner = [
        *_name_lines("initial", a.initial, a.initial_spans),
        *_name_lines("accepting", a.accepting, a.accepting_spans),
        *_name_lines("locations", a.locations or (), a.location_spans),
        *(_edge(e) for e in a.edges),
    ]
    if all(s.start is not None for s in inner):
        inner.sort(key=lambda s: s.start or (0, 0))
    close = _Stmt("}", "close")
    if header.start is not None:  # the first '}' after the header closes the automaton
        after = [b for b in braces if b > header.start]
        if after:
            close.start, close.end_line = after[0], after[0][0]
    return [header, *inner, close]


_LINE = 100  # an import whose bindings do not fit on one line gets one binding per line


def _quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _import(a: AutomatonImport) -> str:
    """``automaton from "FILE.hoa" with AP = PREDICATE, ...`` (one or more lines)."""
    head = f"automaton from {_quoted(a.path)}"
    binds = [f"{format_name(b.ap)} = {format_expr(b.expr)}" for b in a.bindings]
    one = f"{head} with {', '.join(binds)}" if binds else head
    if len(one) <= _LINE:
        return one
    return "\n".join([f"{head} with", *(f"  {b}," for b in binds[:-1]), f"  {binds[-1]}"])


def _units(spec: Spec, layout: Layout) -> list[list[_Stmt]]:
    """The top-level units (a unit is one statement, or the automaton's statements)."""
    units: list[list[_Stmt]] = []
    if spec.name is not None:
        start, end = _extent(spec.name_span, spec.name_span)
        units.append([_Stmt(f"spec {format_name(spec.name)}", "spec", start, end)])
    units.extend([s] for s in _variables(spec.variables))
    for r in spec.regions:
        text = f"region {format_name(r.name)} = {format_expr(r.expr)}"
        units.append([_Stmt(text, "region", *_extent(r.span, r.expr.span))])
    if isinstance(spec.body, Automaton):
        units.append(_automaton(spec.body, list(layout.closing_braces)))
    elif isinstance(spec.body, Formula):
        f = spec.body
        start, end = _extent(f.expr.span or f.span, f.expr.span or f.span)
        units.append([_Stmt(f"formula {format_expr(f.expr)}", "body", start, end)])
    elif isinstance(spec.body, AutomatonImport):
        start, end = _extent(spec.body.span, spec.body.span)
        units.append([_Stmt(_import(spec.body), "body", start, end)])
    if all(u[0].start is not None for u in units):
        units.sort(key=lambda u: u[0].start or (0, 0))
    return units


def _attach(statements: list[_Stmt], comments: tuple[Comment, ...]) -> list[Comment]:
    """Give each comment to its statement; returns the comments left for the file's end."""
    placed = sorted((s for s in statements if s.start is not None), key=lambda s: s.start or (0, 0))
    tail: list[Comment] = []
    i = 0  # placed[i] is the first statement starting after the current comment
    for c in comments:
        while i < len(placed) and (placed[i].start or (0, 0)) < (c.line, c.column):
            i += 1
        # Statements do not share lines (but for 'automaton {' and what follows it on its
        # line, where the later one wins), so only the latest one can cover the comment.
        host = placed[i - 1] if i else None
        if host is not None and (host.end_line or 0) < c.line:
            host = None
        if host is not None and not (c.own_line and host.end_line == c.line):
            if not c.own_line and host.end_line == c.line and host.trailing is None:
                host.trailing = c
            else:
                host.inner.append(c)
        elif i < len(placed):
            placed[i].leading.append(c)
        else:
            tail.append(c)
    return tail


def format_spec(spec: Spec, layout: Layout | None = None) -> str:
    """The canonical text of ``spec``; with the source's ``layout``, its comments too."""
    units = _units(spec, layout or Layout())
    statements = [s for u in units for s in u]
    tail = _attach(statements, layout.comments) if layout is not None else []
    blanks = layout.blank_lines if layout is not None else frozenset()
    out: list[str] = []
    opened = False  # the last line printed opens the automaton block

    def blank() -> None:
        if out and out[-1] != "" and not opened:
            out.append("")

    def emit(line: str) -> None:
        nonlocal opened
        out.append(line)
        opened = False

    previous_group: str | None = None
    for unit in units:
        if previous_group is not None and unit[0].group != previous_group:
            blank()
        previous_group = unit[0].group
        for s in unit:
            inside = s.group in ("auto", "close")  # comments in the block are indented
            margin = "  " if inside else ""
            for c in s.leading:
                if c.blank_before:
                    blank()
                emit(margin + c.text)
            # A blank line between a statement and the comments above it stays.
            if s.leading and s.group != "close" and s.start and s.start[0] - 1 in blanks:
                blank()
            for c in s.inner:
                emit(margin + c.text)
            line = ("  " if s.group == "auto" else "") + s.text
            emit(line if s.trailing is None else f"{line}  {s.trailing.text}")
            opened = s.text == "automaton {" and s.trailing is None
    for c in tail:
        if c.blank_before:
            blank()
        emit(c.text)
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n" if out else ""


def format_source(text: str, filename: str = "<input>") -> str:
    """``text`` in canonical form, with its comments (syntax errors raise as ``parse``)."""
    from .parser import parse_with_layout

    spec, layout = parse_with_layout(text, filename)
    return format_spec(spec, layout)
