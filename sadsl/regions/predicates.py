"""Predicates -> regions: an atom ``var op value`` is a union of intervals of the variable's
domain, and a predicate's connectives are the region algebra's operations
(SEMANTICS.md D1.3-D1.6).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from fractions import Fraction

from ..ir import (
    And,
    BoolConst,
    CmpOp,
    Compare,
    Expr,
    Implies,
    Not,
    Or,
    RegionRef,
    var_op,
)
from ._boxes import Interval, Num, _num, _simplify
from .algebra import Region, Space, VarDomain

__all__ = ["atom", "atom_intervals", "region_of"]


def _floor(k: Fraction) -> int:
    return math.floor(k)


def _ceil(k: Fraction) -> int:
    return math.ceil(k)


def atom_intervals(dom: VarDomain, op: CmpOp, value: Num | Fraction) -> list[Interval]:
    """The non-empty intervals of ``dom`` where ``var op value`` holds (SEMANTICS.md D1.4)."""
    k = value if isinstance(value, Fraction) else Fraction(value)
    full = dom.interval
    parts: list[Interval]
    if dom.kind == "int":
        if op == "<":
            parts = [Interval(full.lo, _ceil(k) - 1)]
        elif op == "<=":
            parts = [Interval(full.lo, _floor(k))]
        elif op == ">":
            parts = [Interval(_floor(k) + 1, full.hi)]
        elif op == ">=":
            parts = [Interval(_ceil(k), full.hi)]
        elif op == "==":
            parts = [Interval(int(k), int(k))] if k.denominator == 1 else []
        else:
            parts = [Interval(full.lo, _ceil(k) - 1), Interval(_floor(k) + 1, full.hi)]
    else:
        kk = _num(k)
        if op == "<":
            parts = [Interval(full.lo, kk, False, True)]
        elif op == "<=":
            parts = [Interval(full.lo, kk)]
        elif op == ">":
            parts = [Interval(kk, full.hi, True, False)]
        elif op == ">=":
            parts = [Interval(kk, full.hi)]
        elif op == "==":
            parts = [Interval(kk, kk)]
        else:
            parts = [Interval(full.lo, kk, False, True), Interval(kk, full.hi, True, False)]
    out = []
    for p in parts:
        m = p.meet(full)
        if not m.empty:
            out.append(m)
    return out


def atom(space: Space, var: str, op: CmpOp, value: Num | Fraction) -> Region:
    """The region of ``var op value`` inside the domain (SEMANTICS.md D1.4)."""
    i = space.index(var)
    if space.empty_domain:
        return space.empty()
    base = space.full_box
    parts = atom_intervals(space.variables[i], op, value)
    return Region(space, tuple((*base[:i], m, *base[i + 1 :]) for m in parts))


_LONG_UNION = 16  # a chain of more | than this is joined at once, not one by one


def _or_operands(expr: Or) -> list[Expr]:
    """The operands of the maximal tree of ``|`` at ``expr``, left to right."""
    out: list[Expr] = []
    stack: list[Expr] = [expr]
    while stack:
        e = stack.pop()
        if isinstance(e, Or):
            stack += [e.right, e.left]
        else:
            out.append(e)
    return out


def region_of(expr: Expr, space: Space, env: Mapping[str, Region]) -> Region:
    """The region of a temporal-free predicate; region names are looked up in ``env``.

    Evaluated without recursion (a flat chain of thousands of ``&`` is a deep tree), in
    the order of the recursive definition: ``a & b`` skips ``b`` when ``a`` is empty.  A
    chain of more than _LONG_UNION ``|`` is joined in one step (linear, not quadratic).
    """
    values: list[Region] = []  # operand results, innermost last
    # (node, stage): 0 = to evaluate; 1 = its first operand is on ``values``; 2 = all are;
    # -k: the k operands of a long chain of | are, to be joined at once.
    stack: list[tuple[Expr, int]] = [(expr, 0)]
    while stack:
        e, stage = stack.pop()
        if stage < 0:
            parts = values[stage:]
            del values[stage:]
            boxes = [b for r in parts for b in r.boxes]
            values.append(Region(space, _simplify(boxes, space.kinds)))
            continue
        if stage == 0 and isinstance(e, Or):
            operands = _or_operands(e)
            if len(operands) > _LONG_UNION:
                stack.append((e, -len(operands)))
                stack.extend((o, 0) for o in reversed(operands))
                continue
        match e:
            case BoolConst(value):
                values.append(space.full() if value else space.empty())
            case Compare(var, _, value):
                values.append(atom(space, var, var_op(e), value))
            case RegionRef(name):
                values.append(env[name])
            case Not(arg):
                if stage == 0:
                    stack += [(e, 2), (arg, 0)]
                else:
                    values.append(~values.pop())
            case And(left, right) | Or(left, right) | Implies(left, right):
                if stage == 0:
                    stack += [(e, 1), (left, 0)]
                elif stage == 1:
                    if not (isinstance(e, And) and values[-1].empty):
                        stack += [(e, 2), (right, 0)]
                else:
                    b, a = values.pop(), values.pop()
                    if isinstance(e, And):
                        values.append(a & b)
                    elif isinstance(e, Or):
                        values.append(a | b)
                    else:
                        values.append(~a | b)
            case _:
                raise TypeError(f"temporal operator in a predicate: {type(e).__name__}")
    return values.pop()


# -- distances (SEMANTICS.md D1.6, D2.2) ---------------------------------------------------
