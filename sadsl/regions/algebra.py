"""Box algebra over bounded int/real domains (SEMANTICS.md D1.3-D1.6, D2.2, D6.5).

A predicate denotes a *region*: a finite union of boxes, each box a product of one
interval per declared variable, already intersected with the variable's domain (the
box kernels are private to this package, in ``_boxes.py``).  The algebra is exact: int
intervals are closed integer ranges; real intervals keep open or closed ends.  Numbers are
``int`` or :class:`fractions.Fraction`, never floats.

>>> space = Space.of([("x", "int", 0, 5), ("y", "int", 0, 5)])
>>> a = atom(space, "x", ">=", 4) & atom(space, "y", ">=", 4)
>>> vpd((0, 0), a)
8
>>> witness(~a)
(0, 0)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Literal, TypeAlias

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
from ._boxes import (
    _SEQUENTIAL_WORK,
    MAX_BOXES,
    Box,
    Interval,
    Num,
    RegionTooComplex,
    _box_minus,
    _num,
    _simplify,
    _subtract_many,
    meet_boxes,
)

__all__ = [
    "MAX_BOXES",
    "Box",
    "Interval",
    "Metric",
    "Num",
    "Point",
    "Region",
    "RegionTooComplex",
    "Space",
    "VarDomain",
    "atom",
    "atom_intervals",
    "contains",
    "enumerate_points",
    "equivalent",
    "is_empty",
    "region_of",
    "set_distance",
    "vpd",
    "witness",
]

Point: TypeAlias = tuple[Num, ...]
Metric = Literal["l1", "linf"]


@dataclass(frozen=True, slots=True)
class VarDomain:
    name: str
    kind: Literal["int", "real"]
    lo: Num
    hi: Num

    @property
    def interval(self) -> Interval:
        return Interval(self.lo, self.hi)


@dataclass(frozen=True)
class Space:
    """The declared variables, in declaration order; a point is a tuple in this order."""

    variables: tuple[VarDomain, ...]

    @classmethod
    def of(cls, decls: Iterable[tuple[str, str, Num, Num]]) -> Space:
        out = []
        for name, kind, lo, hi in decls:
            if kind not in ("int", "real"):
                raise ValueError(f"unknown variable kind {kind!r}")
            out.append(VarDomain(name, kind, _num(Fraction(lo)), _num(Fraction(hi))))  # type: ignore[arg-type]
        return cls(tuple(out))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    def index(self, name: str) -> int:
        for i, v in enumerate(self.variables):
            if v.name == name:
                return i
        raise KeyError(name)

    @cached_property
    def full_box(self) -> Box:
        return tuple(v.interval for v in self.variables)

    @cached_property
    def kinds(self) -> tuple[str, ...]:
        return tuple(v.kind for v in self.variables)

    @cached_property
    def empty_domain(self) -> bool:
        return any(v.interval.empty for v in self.variables)

    @cached_property
    def finite_int(self) -> bool:
        return all(v.kind == "int" for v in self.variables)

    def full(self) -> Region:
        return Region(self, () if self.empty_domain else (self.full_box,))

    def empty(self) -> Region:
        return Region(self, ())

    def point(self, values: Mapping[str, Num]) -> Point:
        return tuple(_num(Fraction(values[v.name])) for v in self.variables)

    def in_domain(self, point: Point) -> bool:
        return len(point) == len(self.variables) and all(
            v.interval.contains(p) and (v.kind == "real" or _is_integer(p))
            for v, p in zip(self.variables, point, strict=True)
        )


def _is_integer(v: Num) -> bool:
    return isinstance(v, int) or v.denominator == 1


@dataclass(frozen=True, slots=True)
class Region:
    """A finite union of boxes in ``space`` (boxes may overlap)."""

    space: Space
    boxes: tuple[Box, ...]

    def _kinds(self) -> tuple[str, ...]:
        return self.space.kinds

    def __and__(self, other: Region) -> Region:
        return Region(self.space, meet_boxes(self.boxes, other.boxes, self._kinds()))

    def __or__(self, other: Region) -> Region:
        return Region(self.space, _simplify((*self.boxes, *other.boxes), self._kinds()))

    def __sub__(self, other: Region) -> Region:
        kinds = self._kinds()
        # The loop below costs about |other| x |rest|, and rest grows by up to 2n boxes
        # per box of other.
        if len(other.boxes) * (len(self.boxes) + len(other.boxes)) > _SEQUENTIAL_WORK:
            return Region(self.space, _subtract_many(self.boxes, other.boxes, kinds))
        rest = list(self.boxes)
        for g in other.boxes:
            nxt: list[Box] = []
            for r in rest:
                nxt.extend(_box_minus(r, g, kinds))
            rest = list(_simplify(nxt, kinds))
            if not rest:
                break
        return Region(self.space, tuple(rest))

    def __invert__(self) -> Region:
        return self.space.full() - self

    @property
    def empty(self) -> bool:
        return not self.boxes


def is_empty(region: Region) -> bool:
    return region.empty


def equivalent(a: Region, b: Region) -> bool:
    """Set equality, decided by the box algebra."""
    return (a - b).empty and (b - a).empty


def witness(region: Region) -> Point | None:
    """A concrete point of a non-empty region (None when empty)."""
    if not region.boxes:
        return None
    return tuple(i.pick() for i in region.boxes[0])


def contains(region: Region, point: Point) -> bool:
    """Exact satisfaction ``point |= region`` (SEMANTICS.md D1.2); never inferred from vpd."""
    return any(all(i.contains(v) for i, v in zip(b, point, strict=True)) for b in region.boxes)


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


def _dist1(v: Num, i: Interval) -> Num:
    return max(0, i.lo - v, v - i.hi)


def _gap(a: Interval, b: Interval) -> Num:
    return max(0, b.lo - a.hi, a.lo - b.hi)


def vpd(point: Point, region: Region, metric: Metric = "l1") -> Num | float:
    """Exact value-predicate distance: the infimum distance from ``point`` to the region.

    ``inf`` when the region is empty.  ``vpd == 0`` does not imply membership (open ends).
    """
    best: Num | float = math.inf
    for box in region.boxes:
        parts = [_dist1(v, i) for v, i in zip(point, box, strict=True)]
        d = sum(parts) if metric == "l1" else max(parts, default=0)
        if d < best:
            best = d
    return best


def set_distance(a: Region, b: Region, metric: Metric = "l1") -> Num | float:
    """The infimum distance between two regions (SEMANTICS.md D2.2); inf if one is empty."""
    best: Num | float = math.inf
    for x in a.boxes:
        for y in b.boxes:
            parts = [_gap(i, j) for i, j in zip(x, y, strict=True)]
            d = sum(parts) if metric == "l1" else max(parts, default=0)
            if d < best:
                best = d
                if best == 0:
                    return 0
    return best


def enumerate_points(space: Space) -> Iterator[Point]:
    """Every point of a finite int domain, in row-major declaration order."""
    if not space.finite_int:
        raise ValueError("only int domains can be enumerated")
    ranges = [range(int(v.lo), int(v.hi) + 1) for v in space.variables]

    def rec(k: int, prefix: tuple[int, ...]) -> Iterator[Point]:
        if k == len(ranges):
            yield prefix
            return
        for value in ranges[k]:
            yield from rec(k + 1, (*prefix, value))

    yield from rec(0, ())
