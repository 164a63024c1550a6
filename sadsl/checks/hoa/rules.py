"""The body rules of the HOA format: aliases, state numbers, labels, edges (H013-H022).

:class:`LabelRules` is the base of the reader in :mod:`sadsl.checks.hoa.read`; it also
defines the checked result, :class:`HoaGraph`, and its :class:`Transition` records.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Literal

from ...errors import SourceFile, Span
from ...syntax import hoa_model as hm
from ..collector import Collector

__all__ = ["MAX_LABEL_NODES", "AcceptanceKind", "HoaGraph", "LabelRules", "Transition"]

AcceptanceKind = Literal["buchi", "all", "none"]
MAX_LABEL_NODES = 100_000  # label nodes once aliases are expanded, over the whole file
_MAX_REPORTS = 5  # of one kind of state-number problem


@dataclass(frozen=True, slots=True)
class Transition:
    """``src -> dst`` on ``label``; ``accepting``: the edge is in the Büchi set."""

    src: int
    dst: int
    label: hm.Label
    accepting: bool
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class HoaGraph:
    """One HOA automaton within the subset sadsl reads (see :mod:`sadsl.checks.hoa.read`)."""

    name: str | None
    aps: tuple[str, ...]
    aliases: tuple[tuple[str, hm.Label], ...]
    n_states: int
    state_names: tuple[str | None, ...]
    state_spans: tuple[Span | None, ...]
    initial: int
    transitions: tuple[Transition, ...]
    acceptance: AcceptanceKind
    marked_states: frozenset[int]  # states whose own {marks} put them in the Büchi set
    acceptance_span: Span | None = None
    start_span: Span | None = None
    ap_span: Span | None = None
    source: SourceFile | None = field(default=None, repr=False)


def label_nodes(label: hm.Label) -> Iterator[hm.Label]:
    """Every node of a label expression, pre-order, without recursion."""
    stack = [label]
    while stack:
        node = stack.pop()
        yield node
        match node:
            case hm.LabelNot(arg):
                stack.append(arg)
            case hm.LabelAnd(left, right) | hm.LabelOr(left, right):
                stack.extend((right, left))
            case _:
                pass


def implicit_label(i: int, n_aps: int) -> hm.Label:
    """The label of the i-th implicitly labelled edge: AP j holds iff bit j of i is set."""
    out: hm.Label | None = None
    for j in range(n_aps):
        lit: hm.Label = hm.LabelAP(j) if i >> j & 1 else hm.LabelNot(hm.LabelAP(j))
        out = lit if out is None else hm.LabelAnd(out, lit)
    return hm.LabelConst(True) if out is None else out


class LabelRules(Collector):
    """Diagnostics of the body; :attr:`auto` is the automaton being read."""

    auto: hm.HoaAutomaton

    def alternation(self, what: str, states: Sequence[int], span: Span | None, fix: str) -> None:
        """H017: ``what`` the conjunction of ``states`` (universal branching); the hint
        ends with ``fix``."""
        self.error(
            "H017",
            f"universal branching (alternation) is not supported: {what} the conjunction "
            + "&".join(map(str, states)),
            span,
            f"sadsl reads automata without alternation{fix}",
        )

    def set_out_of_range(self, number: int, count: int, span: Span | None) -> None:
        raise NotImplementedError  # pragma: no cover - defined by the reader

    # -- labels -------------------------------------------------------------------------------
    def label_ok(
        self, label: hm.Label, n_aps: int, defined: Sequence[str], later: set[str]
    ) -> None:
        for node in label_nodes(label):
            if isinstance(node, hm.LabelAP) and node.index >= n_aps:
                have = "none" if n_aps == 0 else f"0..{n_aps - 1}"
                self.error(
                    "H014",
                    f"atomic proposition {node.index} does not exist ('AP:' declares {have})",
                    node.span,
                    "labels number the atomic propositions of the 'AP:' line from 0",
                )
            elif isinstance(node, hm.LabelAlias) and node.name not in defined:
                if node.name in later:
                    msg = f"alias {node.name} is used before its 'Alias:' line"
                    hint = "define an alias before the aliases that use it"
                else:
                    msg = f"undefined alias {node.name}"
                    hint = f"define it in the header: 'Alias: {node.name} 0'"
                self.error("H013", msg, node.span, hint)

    def aliases(
        self, headers: Sequence[hm.HeaderItem], n_aps: int
    ) -> tuple[tuple[str, hm.Label], ...]:
        items = [h for h in headers if isinstance(h, hm.HoaAlias)]
        names = {a.name for a in items}
        defined: list[str] = []
        out: list[tuple[str, hm.Label]] = []
        first: dict[str, Span | None] = {}
        for a in items:
            if a.name in first:
                hint = "the format forbids redefining an alias; rename one"
                self.defined_twice("H013", f"alias {a.name}", a.span, hint, first[a.name])
                continue
            first[a.name] = a.span
            self.label_ok(a.expr, n_aps, defined, names - set(defined))
            defined.append(a.name)
            out.append((a.name, a.expr))
        return tuple(out)

    # -- states -------------------------------------------------------------------------------
    def states(
        self, initial: int | None, start_span: Span | None
    ) -> tuple[int, tuple[str | None, ...], tuple[Span | None, ...]]:
        """The number of states, their names and spans; reports bad and missing numbers."""
        header = next((h for h in self.auto.headers if isinstance(h, hm.HoaStates)), None)
        used: list[tuple[int, Span | None]] = [(s.number, s.span) for s in self.auto.states]
        used += [(t, e.span) for s in self.auto.states for e in s.edges for t in e.targets]
        if initial is not None:
            used.append((initial, start_span))
        if header is not None:
            n = header.count
            bad = [(k, sp) for k, sp in used if k >= n]
            for k, sp in bad[:_MAX_REPORTS]:
                self.error(
                    "H018",
                    f"state {k} does not exist ('States: {n}' numbers the states "
                    + ("0.." + str(n - 1) if n else "none")
                    + ")",
                    sp,
                    "number the states from 0, or correct the 'States:' line",
                )
        else:
            n = max((k for k, _ in used), default=-1) + 1
        names: list[str | None] = [None] * n
        spans: list[Span | None] = [None] * n
        seen: dict[int, Span | None] = {}
        for s in self.auto.states:
            if s.number in seen:
                hint = "give every state one 'State:' section"
                self.defined_twice("H018", f"state {s.number}", s.span, hint, seen[s.number])
                continue
            seen[s.number] = s.span
            if s.number < n:
                names[s.number], spans[s.number] = s.name, s.span
        missing = [k for k in range(n) if k not in seen]
        if missing and len(missing) <= n:
            shown = ", ".join(map(str, missing[:_MAX_REPORTS]))
            more = f" and {len(missing) - _MAX_REPORTS} more" if len(missing) > _MAX_REPORTS else ""
            where = header.span if header is not None else self.auto.end_span
            self.error(
                "H018",
                f"state(s) {shown}{more} have no 'State:' section",
                where,
                "list every state, with its edges (a state without edges is written "
                "'State: N' alone)",
            )
        return n, tuple(names), tuple(spans)

    # -- edges ----------------------------------------------------------------------------------
    def transitions(
        self, n_aps: int, kind: AcceptanceKind, number: int, n_sets: int, aliases: Sequence[str]
    ) -> tuple[list[Transition], set[int]]:
        """One transition per edge, labels made explicit; the states marked accepting."""
        out: list[Transition] = []
        marked: set[int] = set()
        defined = list(aliases)
        for s in self.auto.states:
            for marks, span in ((s.marks, s.span), *((e.marks, e.span) for e in s.edges)):
                for m in marks or ():
                    if m >= n_sets >= 0:
                        self.set_out_of_range(m, n_sets, span)
            state_acc = kind == "buchi" and number in (s.marks or ())
            if state_acc:
                marked.add(s.number)
            labelled = [e.label is not None for e in s.edges]
            if s.label is not None and any(labelled):
                self.error(
                    "H022",
                    f"state {s.number} has a state label, so its edges cannot have labels",
                    s.span,
                    "label either the state ('State: [0] 1') or every edge ('[0] 2')",
                )
                continue
            if any(labelled) and not all(labelled):
                self.error(
                    "H022",
                    f"state {s.number} mixes labelled and unlabelled edges",
                    s.edges[labelled.index(False)].span,
                    "label every edge of the state, or none of them (implicit labels)",
                )
                continue
            implicit = s.label is None and s.edges and not any(labelled)
            if implicit and (n_aps > 20 or len(s.edges) != 1 << n_aps):
                self.error(
                    "H022",
                    f"state {s.number} has {len(s.edges)} unlabelled edge(s); implicit labels "
                    f"need exactly 2^{n_aps} = {1 << min(n_aps, 20)}"
                    + ("+" if n_aps > 20 else "")
                    + " (one per valuation of the atomic propositions, in binary order)",
                    s.span,
                    "label the edges explicitly, e.g. '[0 & !1] 2'",
                )
                continue
            if s.label is not None:
                self.label_ok(s.label, n_aps, defined, set())
            for i, e in enumerate(s.edges):
                if len(e.targets) > 1:
                    self.alternation("the edge goes to", e.targets, e.span, ": one target per edge")
                    continue
                if e.label is not None:
                    self.label_ok(e.label, n_aps, defined, set())
                label = s.label or e.label or implicit_label(i, n_aps)
                accepting = kind == "all" or (
                    kind == "buchi" and (state_acc or number in (e.marks or ()))
                )
                out.append(Transition(s.number, e.targets[0], label, accepting, e.span))
        return out, marked

    def label_size(
        self, transitions: Sequence[Transition], aliases: Sequence[tuple[str, hm.Label]]
    ) -> None:
        """Guard against exponential alias nesting: the expanded labels stay small."""
        size: dict[str, int] = {}
        for name, expr in aliases:
            size[name] = sum(
                size.get(n.name, 1) if isinstance(n, hm.LabelAlias) else 1
                for n in label_nodes(expr)
            )
            size[name] = min(size[name], MAX_LABEL_NODES + 1)
        total = 0
        for t in transitions:
            total += sum(
                size.get(n.name, 1) if isinstance(n, hm.LabelAlias) else 1
                for n in label_nodes(t.label)
            )
            if total > MAX_LABEL_NODES:
                self.error(
                    "H006",
                    f"the labels are too large once aliases are expanded (more than "
                    f"{MAX_LABEL_NODES:,} nodes)",
                    t.span,
                    "use fewer nested aliases",
                )
                return
