"""Every semantic diagnostic of a spec, collected in one pass, each with a span and a hint.

``analyse(spec)`` returns all diagnostics and, when there is no error, the checked
:class:`~sadsl.symbolic.SymbolicAutomaton` (for a ``formula`` body: the translated one).
The checks are split by concern: ``declarations`` (names, numbers, regions),
``automaton`` (determinism, completeness, terminal acceptance), ``formula``, ``imported``
(``automaton from "FILE.hoa"``, read with ``read_hoa``: path -> (text, file name)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import Diagnostic, Span, SpecError
from ..ir import Automaton, AutomatonImport, Formula, Spec
from ..regions import Region, Space
from ..support.perf import paused_gc
from ..symbolic import SymbolicAutomaton
from .base import MAX_NUMBER
from .imported import HoaReader, ImportChecks
from .names import name_diagnostics

__all__ = ["MAX_NUMBER", "Analysis", "analyse", "checked_automaton"]


@dataclass(frozen=True)
class Analysis:
    """The outcome of checking a spec."""

    diagnostics: tuple[Diagnostic, ...]
    automaton: SymbolicAutomaton | None
    space: Space | None

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if d.severity == "error")

    @property
    def ok(self) -> bool:
        return not self.errors


_RECENT: list[tuple[Spec, object, object, Analysis]] = []  # the last analyses, by identity
_KEEP = 4


def analyse(
    spec: Spec,
    translate: Callable[[Formula, Space, dict[str, Region]], Automaton] | None = None,
    *,
    read_hoa: HoaReader | None = None,
) -> Analysis:
    """Check ``spec`` completely; see the module docstring.

    The IR is immutable, so the analysis of the very same spec object is reused: loading
    a spec and then compiling it checks it once.
    """
    from ..logic.limits import current_max_locations

    # The default translation depends on the size limit in force (location_limit).
    how = (translate, None if translate is not None else current_max_locations())
    for seen, done_how, reader, result in _RECENT:
        if seen is spec and done_how == how and reader is read_hoa:
            return result
    with paused_gc():
        result = _analyse(spec, translate, read_hoa)
    if not isinstance(spec.body, AutomatonImport):  # the imported file may change
        _RECENT.insert(0, (spec, how, read_hoa, result))
        del _RECENT[_KEEP:]
    return result


def _analyse(
    spec: Spec,
    translate: Callable[[Formula, Space, dict[str, Region]], Automaton] | None,
    read_hoa: HoaReader | None,
) -> Analysis:
    c = ImportChecks(spec)
    c.diags.extend(name_diagnostics(spec))
    space = c.variables()
    env = c.regions(space)
    c.unused_regions()
    result: SymbolicAutomaton | None = None
    body = spec.body
    if body is None:
        c.error(
            "E309",
            "the spec has neither an automaton nor a formula",
            _end_span(spec),
            "add an 'automaton { ... }' block or a 'formula' line",
        )
    elif isinstance(body, Automaton):
        result = c.automaton(body, space, env)
    elif isinstance(body, AutomatonImport):
        result = c.imported(body, space, env, read_hoa)
    else:
        result = c.formula(body, space, env, translate)
    own = spec.span.source if spec.span is not None else None
    diags = tuple(
        sorted(c.diags, key=lambda d: (d.span is not None and d.span.source is not own, *_order(d)))
    )
    return Analysis(diags, result if not c.has_errors else None, space)


def _end_span(spec: Spec) -> Span | None:
    source = spec.span.source if spec.span is not None else None
    if source is None:
        return spec.span
    line, column = source.end()
    return Span(line, column, line, column + 1, source)


def _order(d: Diagnostic) -> tuple[int, int, int]:
    if d.span is None:
        return (1 << 30, 0, 0)
    return (d.span.line, d.span.column, 0 if d.severity == "error" else 1)


def checked_automaton(spec: Spec) -> SymbolicAutomaton:
    """The checked automaton of ``spec``; raises :class:`SpecError` listing every error."""
    result = analyse(spec)
    if result.automaton is None:
        raise SpecError([d for d in result.diagnostics if d.severity == "error"])
    return result.automaton
