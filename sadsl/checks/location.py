"""Checks of one location: determinism, completeness and terminal acceptance (E305-E307)."""

from __future__ import annotations

from ..errors import Span
from ..ir import LocName
from ..regions import Region, Space, witness
from ..symbolic import SymbolicEdge, format_point
from ..syntax.printer import format_name, format_negation
from .base import _MAX_OVERLAPS, _did_you_mean, _q
from .declarations import DeclarationChecks

__all__ = ["LocationChecks"]


def _conjunct(text: str) -> str:
    """Parenthesise a negation that would not bind as one conjunct."""
    return f"({text})" if (" | " in text or " -> " in text) and not text.startswith("!(") else text


class LocationChecks(DeclarationChecks):
    """The checks of each location of an automaton, on its merged symbolic edges."""

    def location(
        self,
        q: int,
        name: LocName,
        names: list[LocName],
        by_src: dict[int, list[SymbolicEdge]],
        explicit: list[tuple[int, Region, SymbolicEdge]],
        has_else: bool,
        index: dict[LocName, int],
        accepting: frozenset[int],
        space: Space,
        span: Span | None,
        has_edges: bool,
    ) -> bool:
        """Determinism, completeness and terminal acceptance of one location.

        An ``else`` region is disjoint from the explicit guards and completes the location
        by construction, so only explicit guards are compared, and a location with an
        ``else`` is complete.
        """
        ok = True
        out = by_src.get(q, [])
        overlaps = 0
        for i in range(len(explicit)):
            for j in range(i + 1, len(explicit)):
                a_r, b_r = explicit[i][1], explicit[j][1]
                both = self.meets.get((id(a_r), id(b_r)))
                if both is None:
                    both = self.meets[id(a_r), id(b_r)] = a_r & b_r
                if both.empty:
                    continue
                overlaps += 1
                ok = False
                if overlaps > _MAX_OVERLAPS:
                    continue
                pt = witness(both)
                assert pt is not None
                first, second = explicit[i][2], explicit[j][2]
                a, b = names[first.dst], names[second.dst]
                self.error(
                    "E305",
                    f"location {_q(name)} is not deterministic: the guards of "
                    f"{format_name(name)} -> {format_name(a)} and "
                    f"{format_name(name)} -> {format_name(b)} overlap",
                    second.span,
                    f"make them disjoint, e.g. add '& {_conjunct(format_negation(first.guard))}' "
                    f"to the guard of {format_name(name)} -> {format_name(b)}",
                    (f"both hold at {format_point(space, pt)}",),
                )
        if overlaps > _MAX_OVERLAPS:
            self.error(
                "E305",
                f"location {_q(name)} has {overlaps - _MAX_OVERLAPS} more overlapping "
                "pair(s) of guards",
                explicit[0][2].span,
                "only the first few overlaps of a location are shown",
            )
        missing = space.empty()
        if not has_else and not space.empty_domain:
            key = tuple(id(e.region) for e in out)
            got = self.missing.get(key)
            if got is None:
                got = space.full()
                for e in out:
                    got = got - e.region
                self.missing[key] = got
            missing = got
        if not missing.empty:
            pt = witness(missing)
            assert pt is not None
            if has_edges:
                what = "is not complete"
                stay = f"{format_name(name)} -> {format_name(name)} on else"
                hint = f"add '{stay}' to stay put otherwise"
            else:
                what = "has no outgoing edge"
                alt = _did_you_mean(name, [n for n in names if n != name and by_src.get(index[n])])
                hint = (
                    f"{alt} (otherwise give {format_name(name)} edges, e.g. "
                    f"'{format_name(name)} -> {format_name(name)} on true')"
                    if alt
                    else f"give it edges, e.g. '{format_name(name)} -> {format_name(name)} on true'"
                )
            self.error(
                "E306",
                f"location {_q(name)} {what}: no guard holds at {format_point(space, pt)}",
                span,
                hint,
            )
            ok = False
        if q in accepting:
            for e in out:
                if e.dst in accepting:
                    continue
                pt = witness(e.region)
                assert pt is not None
                self.error(
                    "E307",
                    f"edge {format_name(name)} -> {format_name(names[e.dst])} leaves the "
                    "accepting set (the automaton must be terminally accepting)",
                    e.span,
                    f"accepting locations are sinks: e.g. '{format_name(name)} -> "
                    f"{format_name(name)} on true'",
                    (f"it is taken at {format_point(space, pt)}",),
                )
                ok = False
        return ok
