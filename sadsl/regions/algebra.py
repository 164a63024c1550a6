"""Domains and regions: the declared variables (Space), a finite union of boxes in them
(Region, with intersection, union, subtraction, complement), and queries on regions.

A region's boxes are already intersected with the variables' domains; the box kernels are
private to this package (``_boxes.py``).  The algebra is exact: int intervals are closed
integer ranges; real intervals keep open or closed ends.  Numbers are ``int`` or
:class:`fractions.Fraction`, never floats.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Literal, TypeAlias

from ._boxes import (
    _SEQUENTIAL_WORK,
    Box,
    Interval,
    Num,
    _box_minus,
    _num,
    _simplify,
    _subtract_many,
    meet_boxes,
)

__all__ = [
    "Point",
    "Region",
    "Space",
    "VarDomain",
    "contains",
    "enumerate_points",
    "equivalent",
    "is_empty",
    "witness",
]

Point: TypeAlias = tuple[Num, ...]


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
