"""When Büchi acceptance is terminal acceptance: the accepting states and the problems (H107, H108).

See :mod:`sadsl.interop.hoa_bind` for the reasoning.  ``live`` lists the transitions whose
region is non-empty, each with its region.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import Diagnostic
from ..regions import Region, Space, contains, witness
from ..symbolic import format_point
from .hoa_rules import HoaGraph, Transition

__all__ = ["accepting_states", "reachable", "terminal_problems"]

_MAX_REPORTS = 5

Live = Sequence[tuple[Transition, Region]]


def accepting_states(graph: HoaGraph, live: Live, space: Space) -> set[int]:
    """The greatest set of states that, at every valuation, take a Büchi edge into the set."""
    acc = set(range(graph.n_states))
    changed = True
    while changed:
        changed = False
        for s in sorted(acc):
            cover = space.empty()
            for t, r in live:
                if t.src == s and t.accepting and t.dst in acc:
                    cover = cover | r
            if not (space.full() - cover).empty:
                acc.discard(s)
                changed = True
    return acc


def reachable(
    graph: HoaGraph,
    live: Live,
    start: int | None = None,
    avoid: frozenset[int] | set[int] = frozenset(),
) -> set[int]:
    """The states reachable from ``start`` (default: the initial state), not entering ``avoid``."""
    first = graph.initial if start is None else start
    seen = {first}
    stack = [first]
    while stack:
        s = stack.pop()
        for t, _ in live:
            if t.src == s and t.dst not in seen and t.dst not in avoid:
                seen.add(t.dst)
                stack.append(t.dst)
    return seen


def terminal_problems(
    graph: HoaGraph, live: Live, acc: set[int], reach: set[int], space: Space
) -> list[Diagnostic]:
    """Accepting states that can be left (H107), Büchi edges on cycles that avoid them (H108)."""
    out: list[Diagnostic] = []
    for s in sorted(graph.marked_states - acc):
        leaving = [(t, r) for t, r in live if t.src == s and t.dst not in acc]
        if not leaving:
            continue  # only incomplete: reported as H106
        t, r = min(leaving, key=lambda tr: tr[0].dst in graph.marked_states)
        pt = witness(r)
        assert pt is not None
        out.append(
            Diagnostic(
                "error",
                "H107",
                f"HOA state {s} is accepting but can be left: at {format_point(space, pt)} it "
                f"moves to state {t.dst}, which is not accepting",
                graph.state_spans[s],
                "sadsl needs terminal acceptance: an accepting state may only lead to "
                f"accepting states (e.g. a sink: 'State: {s} {{0}} [t] {s}')",
                (f"the edge is at {t.span.location()}",) if t.span else (),
            )
        )
    reported = 0
    for t, r in live:
        if not t.accepting or t.src in acc or t.src in graph.marked_states or t.src not in reach:
            continue
        if t.dst in acc or t.src not in reachable(graph, live, t.dst, acc):
            continue  # taken at most once on any run
        reported += 1
        if reported > _MAX_REPORTS:
            break
        pt = witness(r)
        assert pt is not None and contains(r, pt)
        out.append(
            Diagnostic(
                "error",
                "H108",
                f"the Büchi edge {t.src} -> {t.dst} lies on a cycle that avoids the accepting "
                "states: a run can take it infinitely often without ever being accepted for good",
                t.span,
                "sadsl reads guarantee (co-safety) objectives: Büchi edges must lead into a set "
                "of states that is never left, where every edge is a Büchi edge",
                (f"it is taken at {format_point(space, pt)}",),
            )
        )
    return out
