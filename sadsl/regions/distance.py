"""Distances to regions: the valuation-to-predicate distance vpd and the set distance
between two regions, in the l1 or the l-infinity metric (SEMANTICS.md D2.2).
"""

from __future__ import annotations

import math
from typing import Literal

from ._boxes import Interval, Num
from .algebra import Point, Region

__all__ = ["Metric", "set_distance", "vpd"]

Metric = Literal["l1", "linf"]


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
