"""A checked HOA automaton + a predicate per atomic proposition -> a symbolic automaton.

Each label becomes a region over the spec's domain (an AP is the region of its binding) and
a guard (the label with every AP replaced by its predicate).  Then the checks of an explicit
automaton, in the terms of the HOA file, each with a valuation and the HOA state numbers:
bindings (H102-H104), determinism (H105) and completeness (H106) over the domain, and
acceptance that sadsl's terminal acceptance expresses exactly (H107-H109).

Terminal acceptance.  A state is *accepting* here when, at every valuation, it takes an edge
of the Büchi set into an accepting state (the greatest such set, computed as a fixed point):
once there, every run is accepted, so reaching it decides acceptance.  The Büchi language is
exactly "reach an accepting state" iff no run can take Büchi edges infinitely often while
staying outside them, i.e. no reachable cycle outside the accepting states has a Büchi edge
(H108); a state whose own marks put it in the set must be accepting in this sense (H107).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence

from ...errors import Diagnostic, Span
from ...ir import Binding, Expr, Or
from ...regions import Region, Space, contains, witness
from ...support.text import name_problem
from ...symbolic import SymbolicAutomaton, SymbolicEdge, format_point
from ..collector import Collector
from .labels import LabelTooComplex, alias_guards, label_expr, label_regions
from .rules import HoaGraph, Transition
from .terminal import accepting_states, reachable, terminal_problems

__all__ = ["bind_graph", "location_names"]

_MAX_OVERLAPS = 5  # H105 per state


def location_names(graph: HoaGraph) -> tuple[str, ...]:
    """The HOA state names when every state has a distinct one that is a name (no control
    character, not empty: sadsl.support.text), else ``s0``, ``s1``, ..."""
    names = graph.state_names
    usable = all(n is not None and name_problem(n) is None for n in names)
    if usable and len(set(names)) == len(names):
        return tuple(n for n in names if n is not None)
    return tuple(f"s{k}" for k in range(graph.n_states))


def _ap_text(name: str) -> str:
    return name if name.replace("_", "a").isalnum() and not name[:1].isdigit() else f'"{name}"'


class _Binder(Collector):
    def __init__(self, graph: HoaGraph, space: Space, file: str) -> None:
        super().__init__()
        self.graph = graph
        self.space = space
        self.file = file

    # -- bindings -------------------------------------------------------------------------------
    def bindings(self, bindings: Sequence[Binding], where: Span | None) -> bool:
        aps = self.graph.aps
        seen: dict[str, Span | None] = {}
        ok = True
        for b in bindings:
            if b.ap not in aps:
                close = difflib.get_close_matches(b.ap, aps, n=1, cutoff=0.6)
                listed = ", ".join(_ap_text(a) for a in aps) or "none"
                self.error(
                    "H103",
                    f"{self.file} has no atomic proposition {_ap_text(b.ap)}",
                    b.ap_span or b.span,
                    f"did you mean {_ap_text(close[0])}?"
                    if close
                    else f"its atomic propositions are: {listed}",
                )
                ok = False
            elif b.ap in seen:
                first = seen[b.ap]
                self.error(
                    "H104",
                    f"atomic proposition {_ap_text(b.ap)} is bound twice",
                    b.ap_span or b.span,
                    "bind every atomic proposition once",
                    (f"first bound at {first.location()}",) if first else (),
                )
                ok = False
            else:
                seen[b.ap] = b.ap_span or b.span
        missing = [a for a in aps if a not in seen]
        if missing:
            names = ", ".join(_ap_text(a) for a in missing)
            example = ", ".join(f"{_ap_text(a)} = PREDICATE" for a in missing[:2])
            self.error(
                "H102",
                f"atomic proposition(s) {names} of {self.file} are not bound",
                where,
                f"give every atomic proposition a meaning: ... with {example}",
            )
            ok = False
        return ok

    def letter(self, regions: Sequence[Region], point: tuple[object, ...]) -> str:
        """The AP valuation at a point, e.g. ``a & !b``."""
        parts = [
            ("" if contains(r, point) else "!") + _ap_text(a)  # type: ignore[arg-type]
            for a, r in zip(self.graph.aps, regions, strict=True)
        ]
        return " & ".join(parts) if parts else "t"

    # -- determinism and completeness ---------------------------------------------------------
    def state(self, s: int, out: Sequence[tuple[Transition, Region]], aps: list[Region]) -> bool:
        ok = True
        by_dst: dict[int, tuple[Region, Transition]] = {}
        for t, r in out:
            if t.dst in by_dst:
                by_dst[t.dst] = (by_dst[t.dst][0] | r, by_dst[t.dst][1])
            else:
                by_dst[t.dst] = (r, t)
        dsts = list(by_dst)
        overlaps = 0
        for i, a in enumerate(dsts):
            for b in dsts[i + 1 :]:
                both = by_dst[a][0] & by_dst[b][0]
                if both.empty:
                    continue
                ok = False
                overlaps += 1
                if overlaps > _MAX_OVERLAPS:
                    continue
                pt = witness(both)
                assert pt is not None
                later = by_dst[b][1]
                self.error(
                    "H105",
                    f"HOA state {s} is not deterministic: its edges to states {a} and {b} both "
                    f"apply at {format_point(self.space, pt)}",
                    later.span,
                    "bind the atomic propositions to predicates that cannot hold together "
                    "where the labels assume so, or make the labels disjoint",
                    (f"there {self.letter(aps, pt)}",),
                )
        covered = self.space.empty()
        for r, _ in by_dst.values():
            covered = covered | r
        missing = self.space.full() - covered
        if not missing.empty:
            pt = witness(missing)
            assert pt is not None
            hint = "add the missing edges, e.g. to a rejecting sink (Spot: autfilt --complete)"
            if out:
                msg = f"HOA state {s} is not complete: no edge applies at "
                msg += format_point(self.space, pt)
                hint += ", or bind the atomic propositions so that this valuation cannot happen"
                notes: tuple[str, ...] = (f"there {self.letter(aps, pt)}",)
            else:
                msg = f"HOA state {s} has no edge that applies anywhere (a dead end)"
                notes = ()
            self.error("H106", msg, self.graph.state_spans[s], hint, notes)
            ok = False
        return ok


def bind_graph(
    graph: HoaGraph,
    bindings: Sequence[Binding],
    regions: Mapping[str, Region],
    space: Space,
    where: Span | None,
    env: Mapping[str, Region],
    region_exprs: Mapping[str, Expr],
    file: str,
) -> tuple[SymbolicAutomaton | None, list[Diagnostic]]:
    """The symbolic automaton of ``graph`` under ``bindings`` (``regions``: AP -> region of
    its well-formed binding), or None, and every diagnostic."""
    b = _Binder(graph, space, file)
    if not b.bindings(bindings, where) or set(regions) != set(graph.aps):
        return None, b.diags
    exprs = {x.ap: x.expr for x in bindings}
    aps = [regions[a] for a in graph.aps]
    try:
        t_regions = label_regions(graph, aps, space)
    except LabelTooComplex as err:
        b.error(err.code, f"a label is too complex: {err}", err.span, "simplify the bindings")
        return None, b.diags
    out: dict[int, list[tuple[Transition, Region]]] = {s: [] for s in range(graph.n_states)}
    for t, r in zip(graph.transitions, t_regions, strict=True):
        out[t.src].append((t, r))
    ok = all([b.state(s, out[s], aps) for s in range(graph.n_states)])
    live = [(t, r) for t, r in zip(graph.transitions, t_regions, strict=True) if not r.empty]
    acc = accepting_states(graph, live, space)
    reach = reachable(graph, live)
    problems = terminal_problems(graph, live, acc, reach, space)
    b.diags.extend(problems)
    ok &= not problems
    if ok and not (acc & reach):
        none = graph.acceptance == "none"
        b.error(
            "H109",
            "the acceptance condition is 'f': no run is accepted"
            if none
            else "no accepting state is reachable from the initial state: the task can never "
            "be accepted",
            graph.acceptance_span,
            "mark the goal states accepting ({0} with 'Acceptance: 1 Inf(0)')",
        )
        ok = False
    for s in range(graph.n_states):
        if s not in reach:
            b.warn(
                "H110",
                f"HOA state {s} is unreachable from the initial state {graph.initial}",
                graph.state_spans[s],
                "remove it, or check the edges leading to it",
            )
    if ok and graph.initial in acc:
        b.warn(
            "H111",
            f"the initial HOA state {graph.initial} is accepting: every run is accepted",
            graph.start_span,
            "the task is trivial; check the acceptance marks",
        )
    if not ok:
        return None, b.diags
    names = location_names(graph)
    merged: dict[tuple[int, int], tuple[Expr, Region, Span | None]] = {}
    alias_exprs = alias_guards(graph, exprs)
    by_index = [exprs[a] for a in graph.aps]
    for t, r in live:
        g = label_expr(t.label, by_index, alias_exprs)
        key = (t.src, t.dst)
        if key in merged:
            g0, r0, s0 = merged[key]
            merged[key] = (Or(g0, g), r0 | r, s0)
        else:
            merged[key] = (g, r, t.span)
    edges = tuple(
        SymbolicEdge(src, dst, g, r, sp) for (src, dst), (g, r, sp) in sorted(merged.items())
    )
    auto = SymbolicAutomaton(
        space, names, graph.initial, frozenset(acc), edges, dict(env), dict(region_exprs)
    )
    return auto, b.diags
