"""HOA label expressions -> regions of the domain and sadsl guards, under AP bindings.

An atomic proposition stands for the region (and the predicate) it is bound to; ``!``,
``&`` and ``|`` are complement, intersection and union.  Aliases are evaluated once each, in
definition order (an alias only uses earlier ones), so shared subformulas cost nothing and
the recursion depth stays that of one label (at most 200, the reader's limit).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ...errors import Span
from ...ir import And, BoolConst, Expr, Or, negated
from ...regions import Region, RegionTooComplex, Space
from ...syntax.hoa_model import Label, LabelAlias, LabelAnd, LabelAP, LabelConst, LabelNot, LabelOr
from .rules import HoaGraph

__all__ = ["LabelTooComplex", "alias_guards", "label_expr", "label_region", "label_regions"]


class LabelTooComplex(ValueError):
    """A label's region needs more boxes than the region algebra allows."""

    def __init__(self, message: str, span: Span | None, code: str = "E501") -> None:
        super().__init__(message)
        self.span = span
        self.code = code


def label_region(
    label: Label, aps: Sequence[Region], aliases: Mapping[str, Region], space: Space
) -> Region:
    """The region where ``label`` holds when AP i holds exactly on ``aps[i]``."""
    match label:
        case LabelConst(value):
            return space.full() if value else space.empty()
        case LabelAP(index):
            return aps[index]
        case LabelAlias(name):
            return aliases[name]
        case LabelNot(arg):
            return space.full() - label_region(arg, aps, aliases, space)
        case LabelAnd() | LabelOr():
            parts = [label_region(x, aps, aliases, space) for x in _chain(label)]
            out = parts[0]
            for r in parts[1:]:
                out = out & r if isinstance(label, LabelAnd) else out | r
            return out
    raise TypeError(label)  # pragma: no cover


def _chain(label: LabelAnd | LabelOr) -> list[Label]:
    """The operands of a chain of one operator, ``[0 | 1 | 2 | ...]``, left to right,
    without recursion (the parser builds it left-deep; nesting is bounded, chains not)."""
    kind = type(label)
    rights: list[Label] = []
    node: Label = label
    while isinstance(node, kind):
        rights.append(node.right)
        node = node.left
    return [node, *reversed(rights)]


def label_regions(graph: HoaGraph, aps: Sequence[Region], space: Space) -> list[Region]:
    """The region of every transition of ``graph``, in order."""
    aliases: dict[str, Region] = {}
    try:
        for name, expr in graph.aliases:
            span = expr.span
            aliases[name] = label_region(expr, aps, aliases, space)
        out = []
        for t in graph.transitions:
            span = t.span
            out.append(label_region(t.label, aps, aliases, space))
    except RegionTooComplex as err:
        raise LabelTooComplex(str(err), span, err.code) from None
    return out


def label_expr(label: Label, aps: Sequence[Expr], aliases: Mapping[str, Expr]) -> Expr:
    """The guard of ``label``: AP i replaced by ``aps[i]`` (a predicate)."""
    match label:
        case LabelConst(value):
            return BoolConst(value)
        case LabelAP(index):
            return aps[index]
        case LabelAlias(name):
            return aliases[name]
        case LabelNot(arg):
            return negated(label_expr(arg, aps, aliases))  # !(x >= 3) is x < 3, exactly
        case LabelAnd() | LabelOr():
            parts = [label_expr(x, aps, aliases) for x in _chain(label)]
            out = parts[0]
            for e in parts[1:]:
                out = And(out, e) if isinstance(label, LabelAnd) else Or(out, e)
            return out
    raise TypeError(label)  # pragma: no cover


def alias_guards(graph: HoaGraph, exprs: Mapping[str, Expr]) -> dict[str, Expr]:
    """Every alias as a guard, given the predicate bound to each AP (by name)."""
    by_index = [exprs[a] for a in graph.aps]
    out: dict[str, Expr] = {}
    for name, expr in graph.aliases:
        out[name] = label_expr(expr, by_index, out)
    return out
