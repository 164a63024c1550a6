"""Boxes: products of intervals, and the kernels of the region algebra over them.

A box has one :class:`Interval` per declared variable; int intervals are closed integer
ranges, real intervals keep open or closed ends.  :mod:`sadsl.regions.algebra` builds regions
(finite unions of boxes) and the public algebra on these kernels.  Numbers are ``int``
or :class:`fractions.Fraction`, never floats.

>>> whole, middle = (Interval(0, 5), Interval(0, 5)), (Interval(2, 3), Interval(0, 5))
>>> [(b[0].lo, b[0].hi) for b in _box_minus(whole, middle, ("int", "int"))]
[(0, 1), (4, 5)]
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TypeAlias

__all__ = [
    "MAX_BOXES",
    "MAX_BOX_WORK",
    "Box",
    "Interval",
    "Num",
    "RegionTooComplex",
    "meet_boxes",
    "meet_sweep",
    "too_much_work",
]

Num: TypeAlias = int | Fraction
MAX_BOXES = 20_000
#: The most box comparisons one intersection or subtraction of regions over several
#: variables may make (it is quadratic there; over one variable it sorts and sweeps).
MAX_BOX_WORK = 2_000_000  # about 20 s of comparisons


class RegionTooComplex(ValueError):
    """A predicate needs more than MAX_BOXES boxes (e.g. a huge checkerboard of ``!=``):
    ``code`` E501; or more than MAX_BOX_WORK comparisons of boxes: ``code`` E502."""

    def __init__(self, message: str, code: str = "E501") -> None:
        super().__init__(message)
        self.code = code


def too_much_work(work: int) -> RegionTooComplex:
    """E502: ``work`` box comparisons are more than MAX_BOX_WORK."""
    return RegionTooComplex(
        f"combining its regions needs {work:,} comparisons of boxes, more than the limit "
        f"of {MAX_BOX_WORK:,}",
        "E502",
    )


def _num(value: Num | Fraction) -> Num:
    if isinstance(value, Fraction) and value.denominator == 1:
        return int(value.numerator)
    return value


@dataclass(frozen=True, slots=True)
class Interval:
    """``lo..hi`` with open or closed ends; int intervals are always closed."""

    lo: Num
    hi: Num
    lo_open: bool = False
    hi_open: bool = False

    @property
    def empty(self) -> bool:
        return self.lo > self.hi or (self.lo == self.hi and (self.lo_open or self.hi_open))

    def meet(self, other: Interval) -> Interval:
        if self.lo > other.lo:
            lo, lo_open = self.lo, self.lo_open
        elif other.lo > self.lo:
            lo, lo_open = other.lo, other.lo_open
        else:
            lo, lo_open = self.lo, self.lo_open or other.lo_open
        if self.hi < other.hi:
            hi, hi_open = self.hi, self.hi_open
        elif other.hi < self.hi:
            hi, hi_open = other.hi, other.hi_open
        else:
            hi, hi_open = self.hi, self.hi_open or other.hi_open
        return Interval(lo, hi, lo_open, hi_open)

    def contains(self, v: Num) -> bool:
        if v < self.lo or v > self.hi:
            return False
        if v == self.lo and self.lo_open:
            return False
        return not (v == self.hi and self.hi_open)

    def subset_of(self, other: Interval) -> bool:
        if self.lo < other.lo or self.hi > other.hi:
            return self.empty
        if self.lo == other.lo and other.lo_open and not self.lo_open:
            return self.empty
        if self.hi == other.hi and other.hi_open and not self.hi_open:
            return self.empty
        return True

    def pick(self) -> Num:
        """A member of a non-empty interval (the smallest one when it exists)."""
        if not self.lo_open:
            return self.lo
        if not self.hi_open:
            return self.hi
        return _num(Fraction(self.lo + self.hi, 2))


Box: TypeAlias = tuple[Interval, ...]


def _box_empty(box: Box) -> bool:
    return any(i.empty for i in box)


def _box_meet(a: Box, b: Box) -> Box | None:
    out = []
    for x, y in zip(a, b, strict=True):
        m = x.meet(y)
        if m.empty:
            return None
        out.append(m)
    return tuple(out)


def _box_subset(a: Box, b: Box) -> bool:
    # A plain loop: this is the hottest function of the checks, and all() costs 2x here.
    for x, y in zip(a, b, strict=True):  # noqa: SIM110
        if not x.subset_of(y):
            return False
    return True


def _below(i: Interval, cut: Interval, kind: str) -> Interval:
    """The part of ``i`` strictly below ``cut``."""
    if kind == "int":
        return Interval(i.lo, min(i.hi, cut.lo - 1))
    return i.meet(Interval(i.lo, cut.lo, i.lo_open, not cut.lo_open))


def _above(i: Interval, cut: Interval, kind: str) -> Interval:
    """The part of ``i`` strictly above ``cut``."""
    if kind == "int":
        return Interval(max(i.lo, cut.hi + 1), i.hi)
    return i.meet(Interval(cut.hi, i.hi, not cut.hi_open, i.hi_open))


def _box_minus(r: Box, g: Box, kinds: Sequence[str]) -> list[Box]:
    """``r \\ g`` as at most 2n disjoint boxes (SEMANTICS.md D6.5)."""
    if _box_meet(r, g) is None:
        return [r]
    out: list[Box] = []
    prefix: list[Interval] = []
    for i, (ri, gi) in enumerate(zip(r, g, strict=True)):
        rest = r[i + 1 :]
        for part in (_below(ri, gi, kinds[i]), _above(ri, gi, kinds[i])):
            if not part.empty:
                out.append((*prefix, part, *rest))
        prefix.append(ri.meet(gi))
    return out


def _simplify(boxes: Iterable[Box], kinds: Sequence[str]) -> tuple[Box, ...]:
    """Drop empty, duplicate and (for short lists) contained boxes; merge neighbours."""
    if not isinstance(boxes, list | tuple):
        boxes = list(boxes)
    if len(boxes) <= 1:
        return tuple(b for b in boxes if not _box_empty(b))
    seen: dict[Box, None] = {}
    for b in boxes:
        if not _box_empty(b):
            seen[b] = None
    out = list(seen)
    if len(out) > MAX_BOXES:
        raise RegionTooComplex(f"region needs more than {MAX_BOXES} boxes")
    if 1 < len(out) <= 64:
        # Boxes are deduplicated and non-empty, so mutual containment means equality.
        keep = []
        for i, b in enumerate(out):
            for j, c in enumerate(out):
                if j != i and _box_subset(b, c):
                    break
            else:
                keep.append(b)
        out = keep
        out = _merge_neighbours(out, kinds)
    return tuple(out)


def _adjacent(a: Interval, b: Interval, kind: str) -> Interval | None:
    """The union of two intervals when it is one interval (touching or overlapping)."""
    if a.lo > b.lo or (a.lo == b.lo and a.lo_open and not b.lo_open):
        a, b = b, a
    if kind == "int":
        if b.lo > a.hi + 1:
            return None
    elif b.lo > a.hi or (b.lo == a.hi and a.hi_open and b.lo_open):
        return None
    if b.hi > a.hi or (b.hi == a.hi and a.hi_open and not b.hi_open):
        return Interval(a.lo, b.hi, a.lo_open, b.hi_open)
    return a


def _merge_neighbours(boxes: list[Box], kinds: Sequence[str]) -> list[Box]:
    changed = True
    while changed and len(boxes) > 1:
        changed = False
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                a, b = boxes[i], boxes[j]
                diff = [k for k in range(len(a)) if a[k] != b[k]]
                if len(diff) != 1:
                    continue
                k = diff[0]
                joined = _adjacent(a[k], b[k], kinds[k])
                if joined is None:
                    continue
                boxes[i] = (*a[:k], joined, *a[k + 1 :])
                del boxes[j]
                changed = True
                break
            if changed:
                break
    return boxes


def _boxes_meet(a: Box, b: Box) -> bool:
    """Whether two boxes share a point (``_box_meet(a, b) is not None``, without building it)."""
    for x, y in zip(a, b, strict=True):
        if x.lo > y.lo:
            lo, lo_open = x.lo, x.lo_open
        elif y.lo > x.lo:
            lo, lo_open = y.lo, y.lo_open
        else:
            lo, lo_open = x.lo, x.lo_open or y.lo_open
        if x.hi < y.hi:
            hi, hi_open = x.hi, x.hi_open
        elif y.hi < x.hi:
            hi, hi_open = y.hi, y.hi_open
        else:
            hi, hi_open = x.hi, x.hi_open or y.hi_open
        if lo > hi or (lo == hi and (lo_open or hi_open)):
            return False
    return True


# Above this much work, A - B splits each piece of A only by the boxes of B that meet it
# (below it: the one-box-of-B-at-a-time loop, whose box lists the golden files show).
_SEQUENTIAL_WORK = 4096


def _subtract_many(
    boxes: Sequence[Box], cut: Sequence[Box], kinds: Sequence[str]
) -> tuple[Box, ...]:
    """The union of ``boxes`` minus the union of ``cut``, in near-linear time for sparse cuts.

    Each piece is split by the first cut box that meets it; its parts then only look at
    the remaining cut boxes that meet *them*, so a box is compared with the cut boxes
    near it instead of all of them.  Raises RegionTooComplex beyond MAX_BOXES boxes.
    """
    if len(kinds) == 1:
        return _subtract_sweep(boxes, cut, kinds[0])
    out: dict[Box, None] = {}
    work = 0
    for r in boxes:
        work += len(cut)
        stack: list[tuple[Box, list[Box]]] = [(r, [g for g in cut if _boxes_meet(r, g)])]
        while stack:
            if work > MAX_BOX_WORK:
                raise too_much_work(work)
            piece, near = stack.pop()
            if not near:
                if not _box_empty(piece):
                    out[piece] = None
                    if len(out) > MAX_BOXES:
                        raise RegionTooComplex(f"region needs more than {MAX_BOXES} boxes")
                continue
            g, rest = near[0], near[1:]
            for part in reversed(_box_minus(piece, g, kinds)):
                work += len(rest)
                stack.append((part, [h for h in rest if _boxes_meet(part, h)]))
    return _simplify(list(out), kinds)


# -- one variable: sort and sweep ------------------------------------------------------------


def _lower(i: Interval) -> tuple[Num, bool]:
    return (i.lo, i.lo_open)  # a closed end starts before an open one at the same value


def _union_1d(boxes: Sequence[Box], kind: str) -> list[Interval]:
    """The union of one-variable boxes as sorted, disjoint, non-touching intervals."""
    out: list[Interval] = []
    for i in sorted((b[0] for b in boxes if not b[0].empty), key=_lower):
        if out:
            joined = _adjacent(out[-1], i, kind)
            if joined is not None:
                out[-1] = joined
                continue
        out.append(i)
    return out


def _subtract_sweep(boxes: Sequence[Box], cut: Sequence[Box], kind: str) -> tuple[Box, ...]:
    """``boxes - cut`` over one variable in O(n log n): both sorted and merged, then one
    sweep (a region of 2,000 intervals took a minute with the quadratic loop)."""
    a, b = _union_1d(boxes, kind), _union_1d(cut, kind)
    out: list[Box] = []
    j = 0
    for piece in a:
        cur: Interval | None = piece
        while j < len(b) and b[j].hi <= piece.lo and not _boxes_meet((b[j],), (piece,)):
            j += 1  # b[j] lies below this piece, hence below every later one
        k = j
        while cur is not None and k < len(b) and _boxes_meet((cur,), (b[k],)):
            below = _below(cur, b[k], kind)
            if not below.empty:
                out.append((below,))
            above = _above(cur, b[k], kind)
            cur = None if above.empty else above
            k += 1
        if cur is not None:
            out.append((cur,))
    if len(out) > MAX_BOXES:
        raise RegionTooComplex(f"region needs more than {MAX_BOXES} boxes")
    return tuple(out)


def meet_sweep(boxes: Sequence[Box], other: Sequence[Box], kind: str) -> tuple[Box, ...]:
    """The intersection of two unions of one-variable boxes in O(n log n)."""
    a, b = _union_1d(boxes, kind), _union_1d(other, kind)
    out: list[Box] = []
    i = j = 0
    while i < len(a) and j < len(b):
        m = a[i].meet(b[j])
        if not m.empty:
            out.append((m,))
        # drop the interval that ends first: it meets nothing further on
        if (a[i].hi, not a[i].hi_open) <= (b[j].hi, not b[j].hi_open):
            i += 1
        else:
            j += 1
    return tuple(out)


def meet_boxes(a: Sequence[Box], b: Sequence[Box], kinds: Sequence[str]) -> tuple[Box, ...]:
    """The intersection of two unions of boxes: every pair (E502 past MAX_BOX_WORK pairs),
    or over one variable, past a few thousand pairs, :func:`meet_sweep`."""
    work = len(a) * len(b)
    if work > _SEQUENTIAL_WORK and len(kinds) == 1:
        return meet_sweep(a, b, kinds[0])
    if work > MAX_BOX_WORK:
        raise too_much_work(work)
    out = []
    for x in a:
        for y in b:
            m = _box_meet(x, y)
            if m is not None:
                out.append(m)
    return _simplify(out, kinds)
