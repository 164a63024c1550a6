"""E111: every name of a spec is a name (non-empty, no control character).

The rule is :func:`sadsl.support.text.name_problem`, the one the compiled-file loader
applies (C007): a quoted name such as ``region "a\\tb"`` or ``region ""`` is refused here,
at its position, instead of compiling into a file that cannot be read back.
"""

from __future__ import annotations

from collections.abc import Iterator

from ..errors import Diagnostic, Span
from ..ir import Automaton, AutomatonImport, Spec
from ..support.text import name_problem
from ..syntax.printer import format_name

__all__ = ["name_diagnostics"]


def _names(spec: Spec) -> Iterator[tuple[str, str, Span | None]]:
    if spec.name is not None:
        yield "spec", spec.name, spec.name_span or spec.span
    for v in spec.variables:
        yield "variable", v.name, v.span
    for r in spec.regions:
        yield "region", r.name, r.span
    body = spec.body
    if isinstance(body, Automaton):
        for names, spans in (
            (body.initial, body.initial_spans),
            (body.accepting, body.accepting_spans),
            (body.locations or (), body.location_spans),
        ):
            for i, n in enumerate(names):
                yield "location", n, spans[i] if i < len(spans) else body.span
        for e in body.edges:
            yield "location", e.src, e.src_span or e.span
            yield "location", e.dst, e.dst_span or e.span
    elif isinstance(body, AutomatonImport):
        for b in body.bindings:
            yield "atomic proposition", b.ap, b.ap_span or b.span


def name_diagnostics(spec: Spec) -> list[Diagnostic]:
    """E111 for each distinct bad name, at its first use."""
    out: list[Diagnostic] = []
    seen: set[str] = set()
    for kind, name, span in _names(spec):
        problem = name_problem(name)
        if problem is None or name in seen:
            continue
        seen.add(name)
        out.append(
            Diagnostic(
                "error",
                "E111",
                f"the {kind} name {format_name(name)} {problem}",
                span,
                "a name is one line of printable text: use letters, digits and '_' "
                "(or quote any other printable characters)",
            )
        )
    return out
