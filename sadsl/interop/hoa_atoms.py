"""The atomic propositions of an automaton for export, and the letters they make possible.

The atomic propositions are the automaton's atomic predicates: the regions, when every guard
is a Boolean combination of regions (and constants); otherwise the comparisons, with every
region expanded into its definition.  A comparison and its complement are one proposition
(``x < 3`` is ``!(x >= 3)``), written with ``>=``, ``>`` or ``==``.  A *letter* is a valuation
of the propositions that some point of the domain has; it is found, with a point that has it,
by splitting the domain by each proposition's region in turn (empty cells are dropped).

>>> from sadsl.ir import And, Compare, Not
>>> atoms, pos = atoms_of([And(Compare("x", "<", 3), Not(Compare("x", ">=", 5)))], {})
>>> [(n, p) for n, p in zip(atoms, pos)]
[('x >= 3', False), ('x >= 5', True)]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..ir import And, BoolConst, CmpOp, Compare, Expr, Implies, Not, Or, RegionRef, var_op
from ..regions import Point, Region, Space, witness
from ..syntax.printer import format_expr

__all__ = [
    "MAX_EXPORT_LETTERS",
    "ExportTooLarge",
    "ap_name",
    "atom_exprs",
    "atoms_of",
    "canonical",
    "letters",
]

MAX_EXPORT_LETTERS = 4096
_POSITIVE: dict[CmpOp, tuple[CmpOp, bool]] = {
    ">=": (">=", True),
    ">": (">", True),
    "==": ("==", True),
    "<": (">=", False),
    "<=": (">", False),
    "!=": ("==", False),
}


class ExportTooLarge(ValueError):
    """The propositions have more possible valuations than an export enumerates."""


def _leaves(expr: Expr) -> list[Expr]:
    out: list[Expr] = []
    stack = [expr]
    while stack:
        e = stack.pop()
        match e:
            case Not(arg):
                stack.append(arg)
            case And(l, r) | Or(l, r) | Implies(l, r):
                stack.extend((r, l))
            case BoolConst():
                pass
            case _:
                out.append(e)
    return out


def _expand(expr: Expr, regions: Mapping[str, Expr]) -> list[Compare]:
    out: list[Compare] = []
    seen: set[str] = set()
    stack = _leaves(expr)[::-1]
    while stack:
        e = stack.pop()
        if isinstance(e, Compare):
            out.append(e)
        elif isinstance(e, RegionRef) and e.name not in seen:
            seen.add(e.name)
            stack.extend(_leaves(regions[e.name])[::-1])
    return out


def canonical(c: Compare) -> tuple[Compare, bool]:
    """``(positive comparison, polarity)``: ``x < 3`` -> ``(x >= 3, False)``."""
    op, positive = _POSITIVE[var_op(c)]
    return Compare(c.var, op, c.value), positive


def atoms_of(guards: Sequence[Expr], regions: Mapping[str, Expr]) -> tuple[list[str], list[bool]]:
    """The propositions' names, and for the doctest: whether each was first seen positive."""
    exprs, positive = atom_exprs(guards, regions)
    return [format_expr(e) for e in exprs], positive


def atom_exprs(
    guards: Sequence[Expr], regions: Mapping[str, Expr]
) -> tuple[list[Expr], list[bool]]:
    """The propositions, as predicates, in order of first occurrence (see the module docstring)."""
    leaves = [leaf for g in guards for leaf in _leaves(g)]
    out: dict[Expr, bool] = {}
    if all(isinstance(leaf, RegionRef) for leaf in leaves):
        for leaf in leaves:
            out.setdefault(RegionRef(leaf.name) if isinstance(leaf, RegionRef) else leaf, True)
        return list(out), list(out.values())
    for g in guards:
        for c in _expand(g, regions):
            atom, pol = canonical(c)
            out.setdefault(atom, pol)
    return list(out), list(out.values())


def ap_name(expr: Expr) -> str:
    """The proposition's name in the HOA file: the region's name, or the comparison's text."""
    return expr.name if isinstance(expr, RegionRef) else format_expr(expr)


def letters(regions: Sequence[Region], space: Space) -> list[tuple[int, Point]]:
    """Every possible valuation of the propositions (bit i: proposition i holds), with a point."""
    cells: list[tuple[int, Region]] = [(0, space.full())] if not space.full().empty else []
    for i, r in enumerate(regions):
        nxt: list[tuple[int, Region]] = []
        for mask, cell in cells:
            inside, outside = cell & r, cell - r
            if not inside.empty:
                nxt.append((mask | 1 << i, inside))
            if not outside.empty:
                nxt.append((mask, outside))
        cells = nxt
        if len(cells) > MAX_EXPORT_LETTERS:
            raise ExportTooLarge(
                f"the {len(regions)} atomic propositions have more than {MAX_EXPORT_LETTERS} "
                "possible valuations"
            )
    out = []
    for mask, cell in cells:
        pt = witness(cell)
        assert pt is not None
        out.append((mask, pt))
    return out
