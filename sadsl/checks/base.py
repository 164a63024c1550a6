"""Shared machinery of the checks: the diagnostic collector and message helpers."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from fractions import Fraction

from ..errors import Span
from ..ir import (
    Expr,
    Or,
    Spec,
)
from ..regions import (
    Region,
    Space,
)
from ..syntax.printer import format_name, format_number
from .collector import Collector

__all__ = ["MAX_NUMBER", "CheckerBase"]

MAX_NUMBER = Fraction(10) ** 15
_MAX_OVERLAPS = 5  # E305 diagnostics per location before summarising


def _merge(
    merged: dict[tuple[int, int], tuple[Expr, Region, Span | None]],
    src: int,
    dst: int,
    guard: Expr,
    region: Region,
    span: Span | None,
) -> None:
    """Parallel edges become one edge whose guard is the disjunction."""
    if (src, dst) in merged:
        g0, r0, s0 = merged[src, dst]
        merged[src, dst] = (Or(g0, guard), r0 | region, s0)
    else:
        merged[src, dst] = (guard, region, span)


def _did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _q(name: str) -> str:
    """A name for a message: 'plain' or, when it needs quoting in a spec, "quoted"."""
    text = format_name(name)
    return text if text.startswith('"') else f"'{text}'"


class CheckerBase(Collector):
    """Collects diagnostics; the check mixins add one concern each."""

    def __init__(self, spec: Spec) -> None:
        super().__init__()
        self.spec = spec
        self.bad_vars: set[str] = set()  # declared, but unusable (reported already)
        self.bad_regions: set[str] = set()
        self.space = Space(())
        # Declared names, computed once (the checks look names up once per expression).
        self.var_names = frozenset(v.name for v in spec.variables)
        self.region_names = frozenset(r.name for r in spec.regions)
        # Per automaton check: overlaps and uncovered parts, by the ids of the regions.
        self.meets: dict[tuple[int, int], Region] = {}
        self.missing: dict[tuple[int, ...], Region] = {}

    def number_ok(self, value: Fraction, span: Span | None) -> bool:
        if abs(value) > MAX_NUMBER:
            self.error(
                "E203",
                f"number {format_number(value)} is out of range",
                span,
                "numbers must lie within -10^15 .. 10^15",
            )
            return False
        return True
