"""The region algebra: predicate -> finite union of boxes, emptiness, intersection,
subtraction, distances (SEMANTICS.md D1.3-D1.6, D2.2, D6.5).

>>> space = Space.of([("x", "int", 0, 5), ("y", "int", 0, 5)])
>>> a = atom(space, "x", ">=", 4) & atom(space, "y", ">=", 4)
>>> vpd((0, 0), a)
8
>>> witness(~a)
(0, 0)

algebra.py     domains (Space) and regions, with their operations and queries
predicates.py  predicates -> regions
distance.py    vpd and set distances
_boxes.py      intervals, boxes and the kernels on them (private to this package)
"""

from ._boxes import MAX_BOXES, Box, Interval, Num, RegionTooComplex
from .algebra import (
    Point,
    Region,
    Space,
    VarDomain,
    contains,
    enumerate_points,
    equivalent,
    is_empty,
    witness,
)
from .distance import Metric, set_distance, vpd
from .predicates import atom, atom_intervals, region_of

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
