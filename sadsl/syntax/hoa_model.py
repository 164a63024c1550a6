"""A parsed HOA v1 file as frozen dataclasses: headers, label expressions, states and edges.

This is what :func:`sadsl.syntax.hoa.parse_hoa` builds, one node per grammar rule
(grammar/hoa.lark), with source spans; nothing is validated here.  The rules of the format
(one ``Acceptance:``, state numbers in range, ...) are checked by :mod:`sadsl.checks.hoa.read`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TypeAlias

from ..errors import SourceFile, Span

__all__ = [
    "AccAnd",
    "AccConst",
    "AccOr",
    "AccSet",
    "Acceptance",
    "HeaderItem",
    "HoaAP",
    "HoaAccName",
    "HoaAcceptance",
    "HoaAlias",
    "HoaAutomaton",
    "HoaEdge",
    "HoaFile",
    "HoaName",
    "HoaOther",
    "HoaProperties",
    "HoaStart",
    "HoaState",
    "HoaStates",
    "HoaTool",
    "Label",
    "LabelAP",
    "LabelAlias",
    "LabelAnd",
    "LabelConst",
    "LabelNot",
    "LabelOr",
]


def _span() -> Span | None:
    return field(default=None, compare=False, repr=False)


# -- label expressions -------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class LabelConst:
    """``t`` or ``f``."""

    value: bool
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class LabelAP:
    """An atomic proposition, by its number on the ``AP:`` line."""

    index: int
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class LabelAlias:
    """``@name``: a label expression defined by an ``Alias:`` header."""

    name: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class LabelNot:
    arg: Label
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class LabelAnd:
    left: Label
    right: Label
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class LabelOr:
    left: Label
    right: Label
    span: Span | None = _span()


Label: TypeAlias = LabelConst | LabelAP | LabelAlias | LabelNot | LabelAnd | LabelOr


# -- acceptance conditions ---------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class AccConst:
    """``t`` (every run accepts) or ``f`` (none does)."""

    value: bool
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class AccSet:
    """``Inf(k)``, ``Fin(!k)``, ...: ``kind`` is the identifier as written."""

    kind: str
    negated: bool
    number: int
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class AccAnd:
    left: Acceptance
    right: Acceptance
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class AccOr:
    left: Acceptance
    right: Acceptance
    span: Span | None = _span()


Acceptance: TypeAlias = AccConst | AccSet | AccAnd | AccOr


# -- header items --------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class HoaStates:
    count: int
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaStart:
    """``Start: 0`` (``states`` has one entry) or the conjunction ``Start: 0&2``."""

    states: tuple[int, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaAP:
    count: int
    names: tuple[str, ...]
    span: Span | None = _span()
    name_spans: tuple[Span | None, ...] = field(default=(), compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class HoaAlias:
    name: str
    expr: Label
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaAcceptance:
    count: int
    condition: Acceptance
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaAccName:
    name: str
    params: tuple[str, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaTool:
    name: str
    version: str | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaName:
    name: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaProperties:
    """``properties: a !b``; a negated property (HOA v1.1) keeps its ``!``."""

    names: tuple[str, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaOther:
    """Any other header item: its name (without the colon) and its values, as written."""

    name: str
    values: tuple[str, ...]
    span: Span | None = _span()


HeaderItem: TypeAlias = (
    HoaStates
    | HoaStart
    | HoaAP
    | HoaAlias
    | HoaAcceptance
    | HoaAccName
    | HoaTool
    | HoaName
    | HoaProperties
    | HoaOther
)


# -- the body ----------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class HoaEdge:
    """``[label] dst {marks}``; ``targets`` has several entries for universal branching."""

    label: Label | None
    targets: tuple[int, ...]
    marks: tuple[int, ...] | None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaState:
    """``State: [label] n "name" {marks}`` and its edges; ``span`` covers the state line."""

    number: int
    label: Label | None
    name: str | None
    marks: tuple[int, ...] | None
    edges: tuple[HoaEdge, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaAutomaton:
    """One automaton: ``HOA: version``, its header items in order, ``--BODY--``, the states."""

    version: str
    headers: tuple[HeaderItem, ...]
    states: tuple[HoaState, ...]
    span: Span | None = _span()
    version_span: Span | None = _span()
    end_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class HoaFile:
    """A whole file: a stream of automata (the format allows several)."""

    automata: tuple[HoaAutomaton, ...]
    source: SourceFile | None = field(default=None, compare=False, repr=False)
