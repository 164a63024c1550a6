"""The per-seed metrics a sweep reports and compares, with the thresholds of p* they use.

Each metric is read off one run's exact acceptance curve: the final value, the area
under the curve over the episode span, and the first checkpoint whose value reaches each
of :data:`THRESHOLDS` times p* (``episodes_to_LEVEL``; a run that never gets there counts
as infinitely many episodes where a metric is compared).

>>> first_reach([1, 5, 9], [0.2, 0.95, 1.0], 0.9)
5
>>> auc([0, 10], [0.0, 1.0])
0.5
"""

from __future__ import annotations

import itertools
import math

__all__ = ["METRICS", "THRESHOLDS", "auc", "first_reach"]

#: The fractions of p* whose first reaching the report measures (episodes to 0.9 p*, ...).
THRESHOLDS = (0.9, 0.99)

#: The per-seed metrics a comparison can use; True when higher is better.
METRICS: dict[str, bool] = {
    "final": True,  # final exact acceptance
    "auc": True,  # normalised area under the exact curve
    **{f"episodes_to_{level}": False for level in THRESHOLDS},  # never = +inf
}


def first_reach(episodes: list[float], values: list[float], level: float) -> int | None:
    """The first episode whose value reaches ``level`` (NaN values skipped), else None."""
    for e, v in zip(episodes, values, strict=True):
        if not math.isnan(v) and v >= level - 1e-12:
            return int(e)
    return None


def auc(episodes: list[float], values: list[float]) -> float:
    """Area under the acceptance curve, normalised by the episode span (1 = always 1)."""
    pts = [(e, v) for e, v in zip(episodes, values, strict=True) if not math.isnan(v)]
    if len(pts) < 2:
        return pts[0][1] if pts else float("nan")
    area = sum((e2 - e1) * (v1 + v2) / 2 for (e1, v1), (e2, v2) in itertools.pairwise(pts))
    return area / (pts[-1][0] - pts[0][0])
