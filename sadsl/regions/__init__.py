"""The region algebra: predicate -> finite union of boxes, emptiness, intersection,
subtraction, distances (SEMANTICS.md D1.3-D1.6, D2.2, D6.5).

algebra.py  domains (Space), regions, predicates -> regions, vpd and set distances
_boxes.py   intervals, boxes and the kernels on them (private to this package)
"""

from .algebra import (
    MAX_BOXES,
    Box,
    Interval,
    Metric,
    Num,
    Point,
    Region,
    RegionTooComplex,
    Space,
    VarDomain,
    atom,
    atom_intervals,
    contains,
    enumerate_points,
    equivalent,
    is_empty,
    region_of,
    set_distance,
    vpd,
    witness,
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
