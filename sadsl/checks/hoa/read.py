"""The rules of the HOA v1 format, and the subset sadsl reads: a parsed file -> a :class:`HoaGraph`.

Every problem is reported at once (H007-H022), each at its line in the HOA file.  sadsl reads
one automaton with one initial state, no universal branching, and a Büchi (``Inf(k)``), ``t``
or ``f`` acceptance condition; everything else the format allows is named in an error.  The
result has one :class:`Transition` per edge, with its label made explicit (a state label, or
the implicit label of the i-th edge) and its Büchi mark resolved (a state's marks belong to
all its outgoing edges).  Aliases stay as references into :attr:`HoaGraph.aliases`, which
lists them in definition order, so that shared subformulas are evaluated once.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from ...errors import Diagnostic, SourceFile, Span, SpecError
from ...support.text import name_problem
from ...syntax.hoa_model import (
    AccAnd,
    AccConst,
    Acceptance,
    AccOr,
    AccSet,
    HoaAcceptance,
    HoaAccName,
    HoaAlias,
    HoaAP,
    HoaAutomaton,
    HoaFile,
    HoaName,
    HoaOther,
    HoaProperties,
    HoaStart,
)
from ...syntax.printer import format_name
from .rules import AcceptanceKind, HoaGraph, LabelRules, Transition

__all__ = ["AcceptanceKind", "HoaGraph", "Transition", "acc_text", "read_graph", "unquote"]

_REPEATABLE = (HoaStart, HoaAlias, HoaProperties)
_HEADER_TEXT = {
    "HoaStates": "States:",
    "HoaStart": "Start:",
    "HoaAP": "AP:",
    "HoaAlias": "Alias:",
    "HoaAcceptance": "Acceptance:",
    "HoaAccName": "acc-name:",
    "HoaTool": "tool:",
    "HoaName": "name:",
    "HoaProperties": "properties:",
}


def unquote(value: str) -> str:
    """A header value as meant: a quoted string without its quotes and escapes."""
    if len(value) >= 2 and value.startswith('"') and value.endswith('"'):
        return re.sub(r"\\(.)", r"\1", value[1:-1], flags=re.DOTALL)
    return value


def acc_text(cond: Acceptance) -> str:
    """An acceptance condition as written in HOA (fully parenthesised where nested)."""
    match cond:
        case AccConst(value):
            return "t" if value else "f"
        case AccSet(kind, negated, number):
            return f"{kind}({'!' if negated else ''}{number})"
        case AccAnd(left, right):
            return f"({acc_text(left)} & {acc_text(right)})"
        case AccOr(left, right):
            return f"({acc_text(left)} | {acc_text(right)})"
    raise TypeError(cond)  # pragma: no cover


def _acc_sets(cond: Acceptance) -> Iterator[AccSet]:
    stack = [cond]
    while stack:
        c = stack.pop()
        if isinstance(c, AccSet):
            yield c
        elif isinstance(c, AccAnd | AccOr):
            stack.extend((c.right, c.left))


class _Reader(LabelRules):
    """Collects the diagnostics of one automaton while building its graph."""

    def __init__(self, auto: HoaAutomaton, source: SourceFile | None) -> None:
        super().__init__()
        self.auto = auto
        self.source = source

    # -- headers --------------------------------------------------------------------------------
    def headers(self) -> None:
        seen: dict[str, Span | None] = {}
        for item in self.auto.headers:
            if isinstance(item, _REPEATABLE):
                continue
            key = item.name if isinstance(item, HoaOther) else type(item).__name__
            text = f"{item.name}:" if isinstance(item, HoaOther) else _HEADER_TEXT[key]
            if key in seen:
                first = seen[key]
                self.error(
                    "H009",
                    f"header '{text}' is given twice",
                    item.span,
                    "keep one; only 'Start:', 'Alias:' and 'properties:' may repeat",
                    (f"first given at {first.location()}",) if first else (),
                )
            else:
                seen[key] = item.span
            if isinstance(item, HoaOther) and item.name[:1].isupper():
                self.error(
                    "H011",
                    f"unsupported header '{item.name}:'",
                    item.span,
                    "a header whose name starts with an upper-case letter changes the "
                    "automaton's meaning; sadsl reads HOA:, States:, Start:, AP:, Alias: and "
                    "Acceptance: (and ignores lower-case headers)",
                )
        version = self.auto.version
        if version != "v1" and not version.startswith("v1."):
            self.error(
                "H008",
                f"unsupported HOA version '{version}'",
                self.auto.version_span,
                "sadsl reads version 1 of the format: 'HOA: v1'",
            )

    def aps(self) -> tuple[tuple[str, ...], Span | None]:
        items = [h for h in self.auto.headers if isinstance(h, HoaAP)]
        if not items:
            return (), None
        ap = items[0]
        if ap.count != len(ap.names):
            self.error(
                "H012",
                f"'AP:' declares {ap.count} atomic proposition(s) but names {len(ap.names)}",
                ap.span,
                f"write the number of names that follow: 'AP: {len(ap.names)} ...'",
            )
        first: dict[str, int] = {}
        for i, name in enumerate(ap.names):
            problem = name_problem(name)
            if problem is not None:
                spans = ap.name_spans or (None,) * len(ap.names)
                self.error(
                    "H012",
                    f"atomic proposition {i}'s name {format_name(name)} {problem}",
                    spans[i] if i < len(spans) else ap.span,
                    "name it with printable text: bindings refer to it by name",
                )
            if name in first:
                spans = ap.name_spans or (None,) * len(ap.names)
                self.error(
                    "H012",
                    f'atomic proposition "{name}" is named twice (numbers {first[name]} and {i})',
                    spans[i] if i < len(spans) else ap.span,
                    "give every atomic proposition its own name (bindings refer to them by name)",
                )
            first.setdefault(name, i)
        return ap.names, ap.span

    def acceptance(self) -> tuple[AcceptanceKind, int, Span | None, int]:
        """(kind, Büchi set, span, number of sets); reports what sadsl cannot read."""
        items = [h for h in self.auto.headers if isinstance(h, HoaAcceptance)]
        names = [h for h in self.auto.headers if isinstance(h, HoaAccName)]
        acc_name = names[0] if names else None
        if not items:
            self.error(
                "H010",
                "the header has no 'Acceptance:' line (it is mandatory)",
                self.auto.version_span,
                "add 'acc-name: Buchi' and 'Acceptance: 1 Inf(0)', and mark the accepting "
                "states with {0}",
            )
            return "none", 0, None, -1  # -1: no sets to check marks against
        acc = items[0]
        for s in _acc_sets(acc.condition):
            if s.kind not in ("Inf", "Fin"):
                self.error(
                    "H019",
                    f"unknown acceptance primitive '{s.kind}'",
                    s.span,
                    "HOA v1 acceptance conditions are built from Inf(n) and Fin(n)",
                )
            elif s.number >= acc.count:
                self.set_out_of_range(s.number, acc.count, s.span)
        kind, number = self._supported(acc, acc_name)
        if acc_name is not None and kind is not None:
            self._acc_name_matches(acc_name, acc, kind)
        return (kind or "none"), number, acc.span, acc.count

    def _supported(
        self, acc: HoaAcceptance, acc_name: HoaAccName | None
    ) -> tuple[AcceptanceKind | None, int]:
        cond = acc.condition
        if isinstance(cond, AccConst):
            return ("all" if cond.value else "none"), 0
        if isinstance(cond, AccSet) and cond.kind == "Inf" and not cond.negated:
            return "buchi", cond.number
        if isinstance(cond, AccSet) and cond.kind not in ("Inf", "Fin"):
            return None, 0  # reported as an unknown primitive
        if isinstance(cond, AccSet) and cond.kind == "Fin":
            what = "a Fin condition (co-Büchi-like: a set visited finitely often)"
        elif isinstance(cond, AccSet):
            what = "a complemented set (Inf(!n))"
        else:
            what = "a combination of acceptance sets (generalized Büchi, Rabin, Streett, parity...)"
        named = f" (acc-name: {' '.join((acc_name.name, *acc_name.params))})" if acc_name else ""
        self.error(
            "H019",
            f"unsupported acceptance condition '{acc_text(cond)}'{named}: {what}",
            acc.span,
            "sadsl reads Büchi automata ('Acceptance: 1 Inf(0)') whose accepting states are "
            "sinks, and 't' or 'f'; e.g. ask Spot for a deterministic Büchi automaton: "
            "ltl2tgba -D -B",
        )
        return None, 0

    def _acc_name_matches(
        self, acc_name: HoaAccName, acc: HoaAcceptance, kind: AcceptanceKind
    ) -> None:
        canonical = {"Buchi": ("buchi", "1 Inf(0)"), "all": ("all", "0 t"), "none": ("none", "0 f")}
        if acc_name.name not in canonical or acc_name.params:
            return
        want_kind, text = canonical[acc_name.name]
        ok = kind == want_kind and (kind != "buchi" or acc.count == 1)
        if kind == "buchi" and isinstance(acc.condition, AccSet) and acc.condition.number != 0:
            ok = False
        if not ok:
            self.error(
                "H021",
                f"'acc-name: {acc_name.name}' does not match 'Acceptance: {acc.count} "
                f"{acc_text(acc.condition)}'",
                acc_name.span,
                f"with acc-name {acc_name.name}, write 'Acceptance: {text}' (or drop acc-name)",
            )

    def set_out_of_range(self, number: int, count: int, span: Span | None) -> None:
        declared = "no set" if count == 0 else f"sets 0..{count - 1}"
        self.error(
            "H020",
            f"acceptance set {number} is not declared ('Acceptance: {count}' declares {declared})",
            span,
            "number the sets from 0 and declare how many there are on the 'Acceptance:' line",
        )

    def start(self) -> tuple[int | None, Span | None]:
        starts = [h for h in self.auto.headers if isinstance(h, HoaStart)]
        if not starts:
            self.error(
                "H015",
                "no 'Start:' line: the automaton has no initial state",
                self.auto.version_span,
                "add 'Start: 0'",
            )
            return None, None
        for s in starts:
            if len(s.states) > 1:
                self.alternation("the initial state is", s.states, s.span, "; start in one state")
        if len(starts) > 1:
            listed = ", ".join("&".join(map(str, s.states)) for s in starts)
            self.error(
                "H016",
                f"several initial states ({listed}): sadsl reads automata with one initial state",
                starts[1].span,
                "determinise the automaton (e.g. Spot: autfilt -D) so that it has one 'Start:'",
            )
        return starts[0].states[0], starts[0].span


def _position(d: Diagnostic) -> tuple[int, int]:
    return (d.span.line, d.span.column) if d.span is not None else (1 << 30, 0)


def read_graph(hoa: HoaFile) -> HoaGraph:
    """The one automaton of ``hoa``, checked; raises SpecError listing every problem."""
    if len(hoa.automata) > 1:
        second = hoa.automata[1]
        raise SpecError(
            [
                Diagnostic(
                    "error",
                    "H007",
                    f"the file holds {len(hoa.automata)} automata; sadsl reads one",
                    second.version_span,
                    "keep one automaton per file",
                )
            ]
        )
    reader = _Reader(hoa.automata[0], hoa.source)
    reader.headers()
    aps, ap_span = reader.aps()
    kind, number, acc_span, n_sets = reader.acceptance()
    initial, start_span = reader.start()
    aliases = reader.aliases(reader.auto.headers, len(aps))
    n_states, names, spans = reader.states(initial, start_span)
    transitions, marked = reader.transitions(
        len(aps), kind, number, n_sets, [name for name, _ in aliases]
    )
    reader.label_size(transitions, aliases)
    if reader.diags:
        raise SpecError(sorted(reader.diags, key=_position))
    assert initial is not None
    return HoaGraph(
        name=next((h.name for h in reader.auto.headers if isinstance(h, HoaName)), None),
        aps=aps,
        aliases=aliases,
        n_states=n_states,
        state_names=names,
        state_spans=spans,
        initial=initial,
        transitions=tuple(transitions),
        acceptance=kind,
        marked_states=frozenset(marked),
        acceptance_span=acc_span,
        start_span=start_span,
        ap_span=ap_span,
        source=hoa.source,
    )
