"""The sweep's seed-level statistics: per (task, method, configuration) and per pair of
methods of one task and configuration, each with its interval (:mod:`.statistics`).

The per-seed values of the metrics (:mod:`.metrics`) are read from the run records of a
:class:`~.aggregate.Report`: the final exact acceptance, the normalised area under the
exact curve and the episodes to 0.9 p* and 0.99 p*.  Every interval's resampling is
seeded from its own key (task, method(s), configuration, statistic), so adding runs of
another group changes nothing.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

from . import statistics as stats
from .aggregate import MethodSummary, Report
from .metrics import METRICS, THRESHOLDS

__all__ = [
    "Analysis",
    "GroupStats",
    "PairStats",
    "aligned",
    "analyse",
    "metric_values",
    "oriented",
]


def metric_values(summary: MethodSummary, metric: str) -> list[float]:
    """One value per seed of ``metric`` (see :data:`METRICS`), higher or lower is better
    as METRICS says; episodes of a seed that never gets there are +inf."""
    if metric == "final":
        return list(summary.final_exact)
    if metric == "auc":
        return list(summary.auc)
    for level in THRESHOLDS:
        if metric == f"episodes_to_{level}":
            return [math.inf if h is None else float(h) for h in summary.reach[level]]
    raise ValueError(f"unknown metric {metric!r} (one of {', '.join(METRICS)})")


def oriented(summary: MethodSummary, metric: str) -> list[float]:
    """The values of ``metric`` with higher = better (episodes are negated)."""
    values = metric_values(summary, metric)
    return values if METRICS[metric] else [-v for v in values]


def aligned(
    a: MethodSummary, b: MethodSummary, metric: str = "final"
) -> tuple[list[float], list[float], bool]:
    """The oriented values of two groups, ordered by seed, and whether they are paired: the
    same seeds on both sides (seed s draws the same random numbers for every method)."""
    xa, xb = oriented(a, metric), oriented(b, metric)
    if sorted(a.seeds) != sorted(b.seeds) or len(set(a.seeds)) != len(a.seeds):
        return xa, xb, False
    by_a, by_b = dict(zip(a.seeds, xa, strict=True)), dict(zip(b.seeds, xb, strict=True))
    seeds = sorted(a.seeds)
    return [by_a[s] for s in seeds], [by_b[s] for s in seeds], True


@dataclass(frozen=True)
class GroupStats:
    """One (task, method, configuration) over its seeds."""

    summary: MethodSummary
    final: stats.Estimate
    final_iqm: stats.Estimate
    auc: stats.Estimate
    reach: dict[float, stats.Spread]

    @property
    def key(self) -> tuple[str, str, str]:
        s = self.summary
        return s.task, s.method, s.configuration

    def to_dict(self) -> dict[str, Any]:
        return {
            "final_exact": self.final.to_dict(),
            "final_exact_iqm": self.final_iqm.to_dict(),
            "auc": self.auc.to_dict(),
            **{f"episodes_to_{lvl}_p_star": self.reach[lvl].to_dict() for lvl in THRESHOLDS},
        }


@dataclass(frozen=True)
class PairStats:
    """Method ``a`` against method ``b`` on one task and configuration (final exact)."""

    task: str
    configuration: str
    a: str
    b: str
    improvement: stats.Estimate  # P(a > b)
    difference: stats.Estimate  # mean(a) - mean(b), paired by seed when the seeds agree
    p_value: float
    p_holm: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "configuration": self.configuration,
            "a": self.a,
            "b": self.b,
            "metric": "final",
            "probability_of_improvement": self.improvement.to_dict(),
            "mean_difference": self.difference.to_dict(),
            "mann_whitney_p": _num(self.p_value),
            "mann_whitney_p_holm": _num(self.p_holm),
        }


def _num(v: float) -> float | None:
    return None if math.isnan(v) else v


@dataclass(frozen=True)
class Analysis:
    report: Report
    groups: dict[tuple[str, str, str], GroupStats]
    pairs: list[PairStats]

    def summary(self, task: str, method: str, configuration: str) -> MethodSummary | None:
        g = self.groups.get((task, method, configuration))
        return g.summary if g is not None else None

    def methods(self, task: str, configuration: str) -> list[str]:
        return [m for (t, m, c) in self.groups if (t, c) == (task, configuration)]


def _group(s: MethodSummary) -> GroupStats:
    key = (s.task, s.method, s.configuration)
    return GroupStats(
        s,
        stats.mean_estimate(s.final_exact, stats.generator(*key, "final")),
        stats.iqm_estimate(s.final_exact, stats.generator(*key, "final_iqm")),
        stats.mean_estimate(s.auc, stats.generator(*key, "auc")),
        {lvl: stats.spread(s.reach[lvl]) for lvl in THRESHOLDS},
    )


def _difference(x: MethodSummary, y: MethodSummary, rng: Any) -> stats.Estimate:
    a, b, paired = aligned(x, y)
    return stats.difference(a, b, rng, paired=paired)


def analyse(report: Report) -> Analysis:
    """Every group's statistics, and every pair of methods of a task and configuration
    (in report order) compared on the final exact acceptance, Holm-corrected per task
    and configuration."""
    groups = {g.key: g for g in map(_group, report.summaries)}
    pairs: list[PairStats] = []
    for task in report.tasks:
        for config in report.configurations(task):
            rows = [s for s in report.summaries if (s.task, s.configuration) == (task, config)]
            family = []
            for x, y in itertools.combinations(rows, 2):
                key = (task, config, x.method, y.method)
                family.append(
                    (
                        x.method,
                        y.method,
                        stats.probability_of_improvement(
                            x.final_exact, y.final_exact, stats.generator(*key, "poi")
                        ),
                        _difference(x, y, stats.generator(*key, "diff")),
                        stats.mann_whitney(x.final_exact, y.final_exact),
                    )
                )
            adjusted = stats.holm([f[4] for f in family])
            pairs += [
                PairStats(task, config, a, b, poi, diff, p, ph)
                for (a, b, poi, diff, p), ph in zip(family, adjusted, strict=True)
            ]
    return Analysis(report, groups, pairs)
