"""When Büchi acceptance is terminal acceptance: the accepting states and the problems (H107, H108).

See :mod:`sadsl.checks.hoa.bind` for the reasoning.  ``live`` lists the transitions whose
region is non-empty, each with its region.  Every pass is linear in the transitions (a
worklist, one depth-first search, strongly connected components): the 20,001-state chain
that ``sadsl export`` writes for a 10,000-location spec reads back in seconds.
"""

from __future__ import annotations

from collections.abc import Sequence

from ...errors import Diagnostic
from ...regions import Region, Space, contains, witness
from ...symbolic import format_point
from .rules import HoaGraph, Transition

__all__ = ["accepting_states", "reachable", "terminal_problems"]

_MAX_REPORTS = 5

Live = Sequence[tuple[Transition, Region]]


def _by_source(live: Live) -> dict[int, list[tuple[Transition, Region]]]:
    out: dict[int, list[tuple[Transition, Region]]] = {}
    for t, r in live:
        out.setdefault(t.src, []).append((t, r))
    return out


def accepting_states(graph: HoaGraph, live: Live, space: Space) -> set[int]:
    """The greatest set of states that, at every valuation, take a Büchi edge into the set.

    A worklist: a state is checked again only when a state its Büchi edges lead to left
    the set (the greatest fixpoint is unique, so the order does not matter).
    """
    out = _by_source(live)
    preds: dict[int, set[int]] = {}
    for t, _ in live:
        if t.accepting:
            preds.setdefault(t.dst, set()).add(t.src)
    acc = set(range(graph.n_states))
    work = list(range(graph.n_states - 1, -1, -1))
    queued = set(work)
    while work:
        s = work.pop()
        queued.discard(s)
        if s not in acc:
            continue
        cover = space.empty()
        for t, r in out.get(s, ()):
            if t.accepting and t.dst in acc:
                cover = cover | r
        if not (space.full() - cover).empty:
            acc.discard(s)
            for p in preds.get(s, ()):
                if p in acc and p not in queued:
                    queued.add(p)
                    work.append(p)
    return acc


def reachable(
    graph: HoaGraph,
    live: Live,
    start: int | None = None,
    avoid: frozenset[int] | set[int] = frozenset(),
) -> set[int]:
    """The states reachable from ``start`` (default: the initial state), not entering ``avoid``."""
    succ: dict[int, list[int]] = {}
    for t, _ in live:
        succ.setdefault(t.src, []).append(t.dst)
    first = graph.initial if start is None else start
    seen = {first}
    stack = [first]
    while stack:
        s = stack.pop()
        for d in succ.get(s, ()):
            if d not in seen and d not in avoid:
                seen.add(d)
                stack.append(d)
    return seen


def _components(live: Live, avoid: set[int]) -> dict[int, int]:
    """The strongly connected component of every state outside ``avoid``, on the edges
    between such states (iterative Tarjan: no recursion on a 20,000-state chain)."""
    succ: dict[int, list[int]] = {}
    nodes: dict[int, None] = {}
    for t, _ in live:
        if t.src not in avoid and t.dst not in avoid:
            succ.setdefault(t.src, []).append(t.dst)
            nodes[t.src] = nodes[t.dst] = None
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    comp: dict[int, int] = {}
    on_stack: list[int] = []
    for root in nodes:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        on_stack.append(root)
        frames = [(root, iter(succ.get(root, ())))]
        while frames:
            v, it = frames[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    on_stack.append(w)
                    frames.append((w, iter(succ.get(w, ()))))
                elif w not in comp:
                    low[v] = min(low[v], index[w])
                continue
            frames.pop()
            if frames:
                u = frames[-1][0]
                low[u] = min(low[u], low[v])
            if low[v] == index[v]:
                while True:
                    w = on_stack.pop()
                    comp[w] = v
                    if w == v:
                        break
    return comp


def terminal_problems(
    graph: HoaGraph, live: Live, acc: set[int], reach: set[int], space: Space
) -> list[Diagnostic]:
    """Accepting states that can be left (H107), Büchi edges on cycles that avoid them (H108)."""
    out: list[Diagnostic] = []
    by_src = _by_source(live)
    for s in sorted(graph.marked_states - acc):
        leaving = [(t, r) for t, r in by_src.get(s, ()) if t.dst not in acc]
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
    comp: dict[int, int] | None = None
    for t, r in live:
        if not t.accepting or t.src in acc or t.src in graph.marked_states or t.src not in reach:
            continue
        if t.dst in acc:
            continue
        if comp is None:
            comp = _components(live, acc)
        if comp.get(t.src) != comp.get(t.dst):
            continue  # not on a cycle that avoids acc: taken at most once on any run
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
