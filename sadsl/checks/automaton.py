"""Checks of automata: location names, guards, the merged edges, reachability."""

from __future__ import annotations

from ..errors import Span
from ..ir import (
    Automaton,
    BoolConst,
    Edge,
    Else,
    Expr,
    LocName,
    Not,
    Or,
)
from ..regions import (
    Region,
    RegionTooComplex,
    Space,
    region_of,
)
from ..symbolic import SymbolicAutomaton, SymbolicEdge
from ..syntax.printer import format_name
from .base import _did_you_mean, _merge, _q
from .location import LocationChecks

__all__ = ["AutomatonChecks"]


class AutomatonChecks(LocationChecks):
    """Locations, guards, the merged edges and reachability of an explicit automaton."""

    def automaton(
        self,
        auto: Automaton,
        space: Space,
        env: dict[str, Region],
        *,
        warn_constants: bool = True,
    ) -> SymbolicAutomaton | None:
        ok = True
        # Locations, in order of first appearance (or as declared).
        first_span: dict[LocName, Span | None] = {}
        declared: dict[LocName, None] | None = None  # ordered set
        if auto.locations is not None:
            declared = {}
            spans = auto.location_spans or (None,) * len(auto.locations)
            for name, span in zip(auto.locations, spans, strict=False):
                if name in declared:
                    self.error(
                        "E103",
                        f"location {_q(name)} is declared twice",
                        span,
                        "remove the repeated name",
                    )
                    ok = False
                    continue
                declared[name] = None
                first_span.setdefault(name, span)

        def resolve(name: LocName, span: Span | None) -> bool:
            if declared is not None and name not in declared:
                self.error(
                    "E106",
                    f"undeclared location {_q(name)}",
                    span,
                    _did_you_mean(name, list(declared))
                    or f"add {format_name(name)} to 'locations'",
                )
                return False
            first_span.setdefault(name, span)
            return True

        init_spans = auto.initial_spans or (None,) * len(auto.initial)
        acc_spans = auto.accepting_spans or (None,) * len(auto.accepting)
        for name, span in zip(auto.initial, init_spans, strict=False):
            ok &= resolve(name, span)
        for name, span in zip(auto.accepting, acc_spans, strict=False):
            ok &= resolve(name, span)
        edge_ok: list[bool] = []
        for e in auto.edges:
            edge_ok.append(
                resolve(e.src, e.src_span or e.span) & resolve(e.dst, e.dst_span or e.span)
            )
        if not auto.initial:
            self.error(
                "E301",
                "the automaton has no initial location",
                auto.span,
                "add a line 'initial NAME'",
            )
            ok = False
        elif len(set(auto.initial)) > 1:
            self.error(
                "E302",
                "the automaton has more than one initial location: "
                + ", ".join(format_name(n) for n in dict.fromkeys(auto.initial)),
                init_spans[1] if len(init_spans) > 1 else auto.span,
                "a symbolic automaton here is deterministic: keep exactly one 'initial'",
            )
            ok = False
        if not auto.accepting:
            self.error(
                "E303",
                "the automaton has no accepting location",
                auto.span,
                "add a line 'accepting NAME'",
            )
            ok = False
        # Guards: names, temporal operators, at most one else per location.
        else_seen: set[LocName] = set()
        clean: set[int] = set()  # guard objects checked already without any diagnostic
        for idx, e in enumerate(auto.edges):
            if isinstance(e.guard, Else):
                if e.src in else_seen:
                    self.error(
                        "E304",
                        f"location {_q(e.src)} has more than one 'else' edge",
                        e.guard.span or e.span,
                        "keep one 'else'; it already covers everything the other guards miss",
                    )
                    edge_ok[idx] = False
                else_seen.add(e.src)
                continue
            if id(e.guard) in clean and not warn_constants:
                continue
            before = len(self.diags)
            good = self.expression(
                e.guard,
                f"the guard of {format_name(e.src)} -> {format_name(e.dst)}",
                temporal_ok=False,
            )
            if good and len(self.diags) == before:
                clean.add(id(e.guard))
            edge_ok[idx] &= good
            if good and warn_constants:
                self.constants(e.guard, space)
        ok &= all(edge_ok)
        names = list(first_span)
        return self.automaton_semantics(auto, space, env, names, first_span, edge_ok, ok)

    def automaton_semantics(
        self,
        auto: Automaton,
        space: Space,
        env: dict[str, Region],
        names: list[LocName],
        first_span: dict[LocName, Span | None],
        edge_ok: list[bool],
        ok: bool,
    ) -> SymbolicAutomaton | None:
        """Determinism, completeness, terminal acceptance and reachability.

        Locations with an unusable edge (already reported) are skipped, so that one bad
        name does not hide the other problems.
        """
        index = {n: i for i, n in enumerate(names)}
        skipped = {
            index[e.src]
            for e, good in zip(auto.edges, edge_ok, strict=True)
            if not good and e.src in index
        }
        merged: dict[tuple[int, int], tuple[Expr, Region, Span | None]] = {}
        explicit: dict[tuple[int, int], Region] = {}  # without the else parts
        explicit_regions: dict[int, list[Region]] = {}
        explicit_guards: dict[int, list[Expr]] = {}
        else_edges: list[Edge] = []
        current: Edge | None = None
        # A translated formula repeats a few guard objects over thousands of locations:
        # regions, else parts, overlaps and completeness are computed once per object
        # (the objects live as long as ``auto``, so their ids are stable keys).
        guard_regions: dict[int, Region] = {}
        rest_of: dict[tuple[int, ...], Region] = {}
        self.meets.clear()
        self.missing.clear()
        try:
            for e, good in zip(auto.edges, edge_ok, strict=True):
                current = e
                if not good or index[e.src] in skipped:
                    continue
                if isinstance(e.guard, Else):
                    else_edges.append(e)
                    continue
                r = guard_regions.get(id(e.guard))
                if r is None:
                    r = guard_regions[id(e.guard)] = region_of(e.guard, space, env)
                src, dst = index[e.src], index[e.dst]
                if r.empty:
                    self._never_taken(e)
                explicit_regions.setdefault(src, []).append(r)
                explicit_guards.setdefault(src, []).append(e.guard)
                explicit[src, dst] = explicit[src, dst] | r if (src, dst) in explicit else r
                _merge(merged, src, dst, e.guard, r, e.span)
            for e in else_edges:
                current = e
                src, dst = index[e.src], index[e.dst]
                covers = explicit_regions.get(src, [])
                key = tuple(id(c) for c in covers)
                r = rest_of.get(key)
                if r is None:
                    r = space.full()
                    for covered in covers:
                        r = r - covered
                    rest_of[key] = r
                guard: Expr = BoolConst(True)
                others = explicit_guards.get(src, [])
                if others:
                    disj = others[0]
                    for g in others[1:]:
                        disj = Or(disj, g)
                    guard = Not(disj)
                if r.empty:
                    self._never_taken(e)
                _merge(merged, src, dst, guard, r, e.span)
        except RegionTooComplex as err:
            span = (
                None if current is None else (getattr(current.guard, "span", None) or current.span)
            )
            self.error(
                err.code,
                f"a guard is too complex: {err}",
                span or auto.span,
                "split the guard into simpler regions",
            )
            return None
        edges = sorted(
            (
                SymbolicEdge(src, dst, g, r, sp)
                for (src, dst), (g, r, sp) in merged.items()
                if not r.empty
            ),
            key=lambda e: (e.src, e.dst),
        )
        by_src: dict[int, list[SymbolicEdge]] = {}
        for se in edges:
            by_src.setdefault(se.src, []).append(se)
        by_src_explicit: dict[int, list[tuple[int, Region, SymbolicEdge]]] = {}
        for se in edges:
            if (se.src, se.dst) in explicit:
                by_src_explicit.setdefault(se.src, []).append(
                    (se.dst, explicit[se.src, se.dst], se)
                )
        has_else = {index[e.src] for e in else_edges}
        accepting = frozenset(index[n] for n in auto.accepting if n in index)
        written: dict[int, Span | None] = {}  # the first edge written for each source
        for e in auto.edges:
            if e.src in index:
                written.setdefault(index[e.src], e.span)
        for q, name in enumerate(names):
            if q in skipped:
                continue
            span = written.get(q, first_span.get(name))
            ok &= self.location(
                q,
                name,
                names,
                by_src,
                by_src_explicit.get(q, []),
                q in has_else,
                index,
                accepting,
                space,
                span,
                q in written,
            )
        if not auto.initial or auto.initial[0] not in index:
            return None
        initial = index[auto.initial[0]]
        reach = {initial}
        frontier = [initial]
        while frontier:
            q = frontier.pop()
            for se in by_src.get(q, []):
                if se.dst not in reach:
                    reach.add(se.dst)
                    frontier.append(se.dst)
        if skipped:
            return None  # reachability is unknown past the skipped locations
        for q, name in enumerate(names):
            if q not in reach and name not in auto.initial:
                self.warn(
                    "W301",
                    f"location {_q(name)} is unreachable from the initial location",
                    first_span.get(name),
                    "remove it or add an edge leading to it",
                )
        if accepting and not (reach & accepting):
            self.error(
                "E311",
                "no accepting location is reachable from the initial location: "
                "the task can never be accepted",
                auto.span,
                "add a path of edges from the initial location to an accepting one",
            )
            ok = False
        elif initial in accepting:
            self.warn(
                "W304",
                f"the initial location {_q(names[initial])} is accepting: every run is accepted",
                auto.initial_spans[0] if auto.initial_spans else auto.span,
                "the task is trivial; check 'initial' and 'accepting'",
            )
        if not ok:
            return None
        exprs = {r.name: r.expr for r in self.spec.regions if r.name in env}
        return SymbolicAutomaton(space, tuple(names), initial, accepting, tuple(edges), env, exprs)

    def _never_taken(self, e: Edge) -> None:
        """W302: the guard of ``e`` (or its ``else``) is empty within the declared domain."""
        if isinstance(e.guard, Else):
            msg = (
                f"the 'else' of {format_name(e.src)} is empty: the other guards "
                "already cover the whole domain"
            )
            hint = "remove the 'else' edge"
        else:
            msg = (
                f"the guard of {format_name(e.src)} -> {format_name(e.dst)} is empty "
                "within the declared domain; the edge is never taken"
            )
            hint = "check the guard's constants and regions"
        self.warn("W302", msg, e.guard.span or e.span, hint)
