"""Seed-level estimators: bootstrap intervals over seeds, IQM, probability of improvement,
Mann-Whitney U with Holm's correction, and the spread of episodes-to-threshold.

Every estimator is scipy's (``scipy.stats``, the optional ``stats`` extra, imported
lazily); this module only chooses them and keeps them reproducible.  An interval is the
percentile bootstrap (``scipy.stats.bootstrap(method="percentile")``) over seeds: each
stratum (the seeds of one task, method and configuration) is resampled with replacement
on its own, so a pair of methods is resampled stratified by method (``paired=False``).
Every resampling draws from a ``numpy.random.Generator`` seeded from the names of what
it estimates (:func:`generator`), so an interval does not change when other tasks,
methods or configurations join the sweep.
"""

from __future__ import annotations

import math
import warnings
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

__all__ = [
    "CONFIDENCE",
    "ESTIMATORS",
    "RESAMPLES",
    "Estimate",
    "Spread",
    "bootstrap_interval",
    "difference",
    "generator",
    "holm",
    "iqm",
    "iqm_estimate",
    "mann_whitney",
    "mean_band",
    "mean_estimate",
    "probability_of_improvement",
    "spread",
    "wilson",
]

CONFIDENCE = 0.95
RESAMPLES = 10_000
Z95 = 1.959964  # the normal quantile of a two-sided 95% interval (the Wilson interval)
_ROOT_SEED = 20_240_601  # the statistics' own seed; the runs' seeds are never reused here

Statistic = Callable[..., Any]

#: The estimator behind every statistic of ``summary.json``, by the name it is stored under.
ESTIMATORS: dict[str, str] = {
    "mean": "arithmetic mean over seeds; 95% percentile bootstrap over seeds "
    "(scipy.stats.bootstrap, method='percentile', 10,000 resamples)",
    "iqm": "interquartile mean over seeds (scipy.stats.trim_mean, proportion 0.25); "
    "95% percentile bootstrap over seeds",
    "probability_of_improvement": "P(X > Y) + P(X = Y)/2 over all seed pairs (the "
    "Mann-Whitney U statistic of scipy.stats.mannwhitneyu divided by n_X n_Y); 95% "
    "percentile bootstrap, the seeds of X and of Y resampled independently",
    "mean_difference": "mean(X) - mean(Y) over seeds; 95% percentile bootstrap, the seeds "
    "of X and of Y resampled independently",
    "std_difference": "std(X) - std(Y) over seeds (ddof = 0); 95% percentile bootstrap, "
    "the seeds of X and of Y resampled independently",
    "paired_mean_difference": "mean(X) - mean(Y) over the same seeds (seed s trains every "
    "method on the same random numbers); 95% percentile bootstrap resampling seeds, each "
    "with both of its values (paired=True)",
    "paired_std_difference": "std(X) - std(Y) over the same seeds (ddof = 0); 95% percentile "
    "bootstrap resampling seeds, each with both of its values (paired=True)",
    "mann_whitney": "two-sided Mann-Whitney U test (scipy.stats.mannwhitneyu, "
    "method='auto'); p-values Holm-corrected over the pairs of one task and configuration",
    "quartiles": "median and interquartile range over seeds (linear interpolation, "
    "numpy.quantile's default); a seed that never gets there counts as +infinity",
    "curve_band": "the figures' bands: per checkpoint (at most 250 of them), the mean over "
    "seeds with a 95% percentile bootstrap over seeds (2,000 resamples, seeds resampled as "
    "whole curves); the performance profile's band likewise, per tau",
    "wilson": "Wilson score 95% interval of the successes pooled over seeds and rollouts "
    "(rollout noise only: it ignores the spread between seeds)",
}


def generator(*key: object) -> np.random.Generator:
    """A Generator determined by ``key`` alone (e.g. task, method, configuration, statistic)."""
    import numpy as np

    words = [zlib.crc32(str(k).encode("utf-8")) for k in key]
    return np.random.default_rng(np.random.SeedSequence(_ROOT_SEED, spawn_key=tuple(words)))


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its 95% interval (``nan`` when there are fewer than 2 seeds)."""

    value: float
    lo: float
    hi: float
    estimator: str

    @property
    def width(self) -> float:
        return self.hi - self.lo

    def to_dict(self) -> dict[str, Any]:
        return {
            "value": _json(self.value),
            "ci95": [_json(self.lo), _json(self.hi)],
            "estimator": self.estimator,
        }


def _json(v: float) -> float | None:
    return None if math.isnan(v) else float(v)


def _array(values: Sequence[float] | NDArray[Any]) -> NDArray[np.float64]:
    import numpy as np

    a = np.asarray(values, dtype=np.float64)
    if a.ndim != 1:
        raise ValueError(f"expected one value per seed, got an array of shape {a.shape}")
    return a


def bootstrap_interval(
    samples: Sequence[Sequence[float] | NDArray[Any]],
    statistic: Statistic,
    *,
    rng: np.random.Generator,
    n_resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
    paired: bool = False,
) -> tuple[float, float]:
    """The percentile bootstrap interval of ``statistic(*samples, axis=-1)``, each sample
    resampled with replacement on its own (``paired``: the samples' i-th values resampled
    together); ``(nan, nan)`` if a sample has < 2 values."""
    from scipy import stats

    data = tuple(_array(s) for s in samples)
    if any(len(d) < 2 for d in data):
        return math.nan, math.nan
    if all(len(set(d.tolist())) == 1 for d in data):
        value = float(statistic(*data, axis=-1))
        return value, value  # every resample is the sample itself
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.bootstrap(
            data,
            statistic,
            n_resamples=n_resamples,
            confidence_level=confidence,
            method="percentile",
            vectorized=True,
            paired=paired,
            rng=rng,
        )
    ci = res.confidence_interval
    return float(ci.low), float(ci.high)


def _mean(x: NDArray[Any], axis: int = -1) -> Any:
    return x.mean(axis=axis)


def _trimmed(x: NDArray[Any], axis: int = -1) -> Any:
    from scipy import stats

    return stats.trim_mean(x, 0.25, axis=axis)


def _poi(x: NDArray[Any], y: NDArray[Any], axis: int = -1) -> Any:
    """P(X > Y) + P(X = Y)/2 per batch row, from the ranks of the pooled sample (the
    Mann-Whitney U of X over n_X n_Y): O((n+m) log(n+m)) per row, not n m."""
    import numpy as np
    from scipy import stats

    x, y = np.moveaxis(x, axis, -1), np.moveaxis(y, axis, -1)
    n, m = x.shape[-1], y.shape[-1]
    ranks = stats.rankdata(np.concatenate([x, y], axis=-1), axis=-1)
    u = ranks[..., :n].sum(axis=-1) - n * (n + 1) / 2
    return u / (n * m)


def _mean_diff(x: NDArray[Any], y: NDArray[Any], axis: int = -1) -> Any:
    return x.mean(axis=axis) - y.mean(axis=axis)


def _std_diff(x: NDArray[Any], y: NDArray[Any], axis: int = -1) -> Any:
    return x.std(axis=axis) - y.std(axis=axis)


def mean_band(
    matrix: Sequence[Sequence[float]] | NDArray[Any],
    rng: np.random.Generator,
    *,
    n_resamples: int = 2_000,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per column of a (seeds x points) matrix, the percentile-bootstrap 95% interval of
    the mean over seeds (the seeds resampled as whole rows); one seed gives its values."""
    import numpy as np
    from scipy import stats

    m = np.asarray(matrix, dtype=np.float64)
    if m.shape[0] < 2:
        return m.mean(axis=0), m.mean(axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.bootstrap(
            (m,),
            _mean,
            n_resamples=n_resamples,
            confidence_level=CONFIDENCE,
            method="percentile",
            vectorized=True,
            axis=0,
            batch=200,
            rng=rng,
        )
    lo = np.asarray(res.confidence_interval.low, dtype=np.float64)
    hi = np.asarray(res.confidence_interval.high, dtype=np.float64)
    const = (m == m[0]).all(axis=0)  # a column every seed agrees on: no spread at all
    return np.where(const, m[0], lo), np.where(const, m[0], hi)


def mean_estimate(values: Sequence[float], rng: np.random.Generator) -> Estimate:
    """The mean over seeds with its bootstrap interval."""
    x = _array(values)
    lo, hi = bootstrap_interval((x,), _mean, rng=rng)
    return Estimate(float(x.mean()) if len(x) else math.nan, lo, hi, "mean")


def iqm(values: Sequence[float]) -> float:
    """The interquartile mean: the mean of the middle 50% (scipy.stats.trim_mean, 0.25)."""
    return float(_trimmed(_array(values))) if len(values) else math.nan


def iqm_estimate(values: Sequence[float], rng: np.random.Generator) -> Estimate:
    x = _array(values)
    lo, hi = bootstrap_interval((x,), _trimmed, rng=rng)
    return Estimate(iqm(x.tolist()), lo, hi, "iqm")


def probability_of_improvement(
    x: Sequence[float], y: Sequence[float], rng: np.random.Generator | None = None
) -> Estimate:
    """P(X > Y) + P(X = Y)/2 for one seed of X against one of Y: the Mann-Whitney U of
    X over n_X n_Y; with ``rng``, its bootstrap interval."""
    from scipy import stats

    a, b = _array(x), _array(y)
    if not len(a) or not len(b):
        return Estimate(math.nan, math.nan, math.nan, "probability_of_improvement")
    u = float(stats.mannwhitneyu(a, b, alternative="two-sided").statistic)
    value = u / (len(a) * len(b))
    lo, hi = (math.nan, math.nan) if rng is None else bootstrap_interval((a, b), _poi, rng=rng)
    return Estimate(value, lo, hi, "probability_of_improvement")


def difference(
    x: Sequence[float],
    y: Sequence[float],
    rng: np.random.Generator,
    *,
    of: str = "mean",
    paired: bool = False,
) -> Estimate:
    """mean(X) - mean(Y) (``of="mean"``) or std(X) - std(Y) (``of="std"``), with its
    interval; ``paired``: x[i] and y[i] come from the same seed and are resampled together."""
    a, b = _array(x), _array(y)
    if paired and len(a) != len(b):
        raise ValueError(
            f"a paired difference needs as many values of X as of Y ({len(a)}, {len(b)})"
        )
    fn = {"mean": _mean_diff, "std": _std_diff}[of]
    value = float(fn(a, b)) if len(a) and len(b) else math.nan
    lo, hi = bootstrap_interval((a, b), fn, rng=rng, paired=paired)
    return Estimate(value, lo, hi, ("paired_" if paired else "") + f"{of}_difference")


def mann_whitney(x: Sequence[float], y: Sequence[float]) -> float:
    """The two-sided Mann-Whitney U p-value (1.0 when every value is the same)."""
    from scipy import stats

    a, b = _array(x), _array(y)
    if not len(a) or not len(b):
        return math.nan
    if len(set(a.tolist()) | set(b.tolist())) == 1:
        return 1.0
    return float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (family-wise error over ``pvalues``); nan stays
    nan and does not count towards the family."""
    order = sorted((p, i) for i, p in enumerate(pvalues) if not math.isnan(p))
    m = len(order)
    out = [math.nan] * len(pvalues)
    running = 0.0
    for rank, (p, i) in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p))
        out[i] = running
    return out


@dataclass(frozen=True)
class Spread:
    """Episodes to a threshold over seeds: quartiles (a seed that never gets there is +inf)."""

    q1: float
    median: float
    q3: float
    reached: int
    never: int

    def to_dict(self) -> dict[str, Any]:
        def num(v: float) -> float | None:
            return None if math.isinf(v) or math.isnan(v) else v

        return {
            "median": num(self.median),
            "iqr": [num(self.q1), num(self.q3)],
            "reached": self.reached,
            "never": self.never,
            "estimator": "quartiles",
        }


def spread(hits: Sequence[int | None]) -> Spread:
    """Median and quartiles of the episodes to a threshold (linear interpolation, as
    ``numpy.quantile``'s default); ``None`` (never) is +inf, and so is any quantile that
    interpolates towards it."""
    values = sorted(math.inf if h is None else float(h) for h in hits)
    never = sum(h is None for h in hits)
    if not values:
        return Spread(math.nan, math.nan, math.nan, 0, 0)
    q = []
    for level in (0.25, 0.5, 0.75):
        pos = level * (len(values) - 1)
        lo, hi = math.floor(pos), math.ceil(pos)
        if lo == hi:
            q.append(values[lo])
        elif math.isinf(values[hi]):
            q.append(math.inf)
        else:
            q.append(values[lo] + (pos - lo) * (values[hi] - values[lo]))
    return Spread(q[0], q[1], q[2], len(values) - never, never)


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion.

    >>> [round(v, 4) for v in wilson(250, 500)]
    [0.4563, 0.5437]
    """
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))
