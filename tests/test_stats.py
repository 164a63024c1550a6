"""Seed-level estimators against brute force: every bootstrap resample of 3-4 seeds
enumerated, Holm's step-down procedure by hand, quartiles against numpy."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

pytest.importorskip("scipy")

from sadsl.experiments.analysis import statistics as stats


def _exact_bootstrap(samples: list[list[float]], statistic: object) -> np.ndarray:
    """The statistic on every resample (with replacement, each sample on its own), each
    equally likely: the exact bootstrap distribution."""
    per_sample = [list(itertools.product(s, repeat=len(s))) for s in samples]
    values = [
        float(statistic(*(np.asarray(r) for r in combo), axis=-1))  # type: ignore[operator]
        for combo in itertools.product(*per_sample)
    ]
    return np.sort(np.asarray(values))


def _within_exact_quantiles(got: float, exact: np.ndarray, level: float) -> bool:
    """``got`` lies between the exact distribution's quantiles at level -+ 0.015 (a
    Monte Carlo bootstrap of 10,000 resamples is that close with overwhelming odds)."""
    lo = np.quantile(exact, max(0.0, level - 0.015), method="inverted_cdf")
    hi = np.quantile(exact, min(1.0, level + 0.015), method="inverted_cdf")
    return bool(lo - 1e-12 <= got <= hi + 1e-12)


@pytest.mark.parametrize(
    "values",
    [[0.1, 0.5, 0.9], [0.0, 0.2, 0.25, 1.0], [0.93, 0.94, 0.99, 0.3], [1.0, 1.0, 0.0]],
)
@pytest.mark.parametrize("name", ["mean", "iqm"])
def test_one_sample_interval_matches_the_exhaustive_bootstrap(
    values: list[float], name: str
) -> None:
    fn = stats._mean if name == "mean" else stats._trimmed
    est = (stats.mean_estimate if name == "mean" else stats.iqm_estimate)(
        values, stats.generator("test", name, *values)
    )
    exact = _exact_bootstrap([values], fn)
    assert _within_exact_quantiles(est.lo, exact, 0.025), (est, exact)
    assert _within_exact_quantiles(est.hi, exact, 0.975), (est, exact)
    assert est.lo <= est.value <= est.hi or name == "iqm"
    assert est.value == pytest.approx(float(fn(np.asarray(values))))


@pytest.mark.parametrize(
    ("x", "y"),
    [
        ([0.9, 0.8, 1.0], [0.1, 0.85, 0.2]),
        ([0.5, 0.5, 0.6, 0.4], [0.5, 0.3, 0.7]),
        ([1.0, 1.0, 1.0], [0.0, 1.0, 0.5]),
    ],
)
def test_two_sample_intervals_match_the_exhaustive_bootstrap(
    x: list[float], y: list[float]
) -> None:
    rng = stats.generator("test-pair", *x, *y)
    poi = stats.probability_of_improvement(x, y, rng)
    exact = _exact_bootstrap([x, y], stats._poi)
    assert _within_exact_quantiles(poi.lo, exact, 0.025)
    assert _within_exact_quantiles(poi.hi, exact, 0.975)
    # the point estimate: P(X > Y) + P(X = Y) / 2 over all pairs, by counting
    pairs = list(itertools.product(x, y))
    assert poi.value == pytest.approx(sum((a > b) + 0.5 * (a == b) for a, b in pairs) / len(pairs))
    diff = stats.difference(x, y, stats.generator("test-diff", *x, *y))
    exact = _exact_bootstrap([x, y], stats._mean_diff)
    assert _within_exact_quantiles(diff.lo, exact, 0.025)
    assert _within_exact_quantiles(diff.hi, exact, 0.975)
    assert diff.value == pytest.approx(np.mean(x) - np.mean(y))


@pytest.mark.parametrize(
    ("x", "y"), [([0.1, 0.9, 0.5, 0.3], [0.12, 0.88, 0.5, 0.2]), ([1.0, 0.0, 0.0], [0.9, 0.2, 0.0])]
)
@pytest.mark.parametrize("of", ["mean", "std"])
def test_paired_differences_match_the_exhaustive_joint_bootstrap(
    x: list[float], y: list[float], of: str
) -> None:
    est = stats.difference(x, y, stats.generator("paired", of, *x), of=of, paired=True)
    fn = stats._mean_diff if of == "mean" else stats._std_diff
    n = len(x)
    exact = np.sort(
        [
            float(fn(np.asarray(x)[list(idx)], np.asarray(y)[list(idx)]))
            for idx in itertools.product(range(n), repeat=n)
        ]
    )
    assert _within_exact_quantiles(est.lo, exact, 0.025)
    assert _within_exact_quantiles(est.hi, exact, 0.975)
    assert est.estimator == f"paired_{of}_difference"
    with pytest.raises(ValueError, match="paired"):
        stats.difference(x, y[:-1], stats.generator("x"), paired=True)


@pytest.mark.parametrize("seed", range(5))
def test_the_vectorised_improvement_counts_every_pair(seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = rng.integers(0, 4, (7, 5)).astype(float)  # many ties
    y = rng.integers(0, 4, (7, 3)).astype(float)
    y[0, 0] = -np.inf
    x[1, 1] = np.inf
    got = stats._poi(x, y)
    for row in range(7):
        pairs = list(itertools.product(x[row], y[row]))
        want = sum((a > b) + 0.5 * (a == b) for a, b in pairs) / len(pairs)
        assert got[row] == pytest.approx(want)


def test_intervals_are_reproducible_and_keyed() -> None:
    values = np.random.default_rng(7).random(25).tolist()
    a = stats.mean_estimate(values, stats.generator("reach", "sparse", "exact", "final"))
    b = stats.mean_estimate(values, stats.generator("reach", "sparse", "exact", "final"))
    c = stats.mean_estimate(values, stats.generator("reach", "sparse", "paper", "final"))
    assert a == b
    assert (a.lo, a.hi) != (c.lo, c.hi)


def test_degenerate_samples() -> None:
    rng = stats.generator("degenerate")
    assert stats.mean_estimate([1.0, 1.0, 1.0], rng).to_dict()["ci95"] == [1.0, 1.0]
    one = stats.mean_estimate([0.5], rng)
    assert one.value == 0.5 and math.isnan(one.lo) and one.to_dict()["ci95"] == [None, None]
    assert stats.probability_of_improvement([0.0] * 4, [0.0] * 4, rng).value == 0.5
    assert stats.mann_whitney([0.0] * 4, [0.0] * 4) == 1.0


def _holm_by_hand(p: list[float], alpha: float) -> set[int]:
    """Holm's procedure as stated: reject the smallest p-values while p_(k) <= alpha/(m-k)."""
    order = sorted(range(len(p)), key=lambda i: p[i])
    rejected: set[int] = set()
    for k, i in enumerate(order):
        if p[i] > alpha / (len(p) - k):
            break
        rejected.add(i)
    return rejected


@pytest.mark.parametrize("seed", range(20))
def test_holm_rejects_what_the_step_down_procedure_rejects(seed: int) -> None:
    rng = np.random.default_rng(seed)
    p = (rng.random(int(rng.integers(1, 8))) ** 3).tolist()
    adjusted = stats.holm(p)
    assert all(a >= q - 1e-15 and a <= 1.0 for a, q in zip(adjusted, p, strict=True))
    for alpha in (0.01, 0.05, 0.1, 0.5):
        assert {i for i, a in enumerate(adjusted) if a <= alpha} == _holm_by_hand(p, alpha)


def test_holm_known_values_and_nan() -> None:
    assert stats.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    out = stats.holm([0.02, math.nan])
    assert out[0] == 0.02 and math.isnan(out[1])


def test_mann_whitney_separates_a_clear_difference() -> None:
    hi, lo = [0.9 + 0.001 * i for i in range(10)], [0.1 + 0.001 * i for i in range(10)]
    assert stats.mann_whitney(hi, lo) < 1e-3
    assert stats.mann_whitney(hi, hi) == pytest.approx(1.0)


@pytest.mark.parametrize("seed", range(10))
def test_spread_matches_numpy_on_finite_and_infinite_values(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 12))
    hits: list[int | None] = [int(v) for v in rng.integers(1, 500, n)]
    s = stats.spread(hits)
    assert (s.q1, s.median, s.q3) == pytest.approx(np.quantile(hits, [0.25, 0.5, 0.75]))
    assert (s.reached, s.never) == (n, 0)
    hits[0] = None  # one never: as +inf (numpy with a huge stand-in, huge results = inf)
    values = np.asarray([1e18 if h is None else h for h in hits], dtype=float)
    s = stats.spread(hits)
    want = [math.inf if w > 1e17 else w for w in np.quantile(values, [0.25, 0.5, 0.75])]
    assert [s.q1, s.median, s.q3] == pytest.approx(want)
    assert s.never == 1


def test_spread_to_dict_writes_never_as_null() -> None:
    d = stats.spread([None, None, 10]).to_dict()
    assert d["median"] is None and d["never"] == 2 and d["reached"] == 1
