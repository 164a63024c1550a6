"""The report's figures: what they draw is the data (performance profile by counting,
the exact band is the seed-level interval), one colour and line style per method, the
legend outside the axes, one column wide at 200 dpi."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")
pytest.importorskip("matplotlib")

from test_verdicts import _write

from sadsl.experiments.analysis.aggregate import Report, build_report
from sadsl.experiments.analysis.plots import (
    COLORS,
    LINESTYLES,
    plot_profile,
    plot_sampled,
    plot_task,
)
from sadsl.experiments.analysis.statistics import generator, mean_band


@pytest.fixture
def report(tmp_path: Path) -> Report:
    _write(tmp_path, "toy", "symbolic", [1.0, 0.9, 0.8, 0.3], reach_at=[11, 21, 31, 41])
    _write(tmp_path, "toy", "sparse", [0.0, 0.2, 0.5, 0.6])
    _write(tmp_path, "toy", "symbolic", [0.5, 0.5, 0.7, 0.9], config="paper")
    _write(tmp_path, "toy", "sparse", [0.1, 0.2, 0.1, 0.2], config="paper")
    return build_report(tmp_path)


def test_the_profile_is_the_fraction_of_seeds_above_tau(report: Report) -> None:
    fig = plot_profile(report, "toy")
    ax_exact = fig.axes[0]
    symbolic = ax_exact.lines[0]
    taus, frac = np.asarray(symbolic.get_xdata()), np.asarray(symbolic.get_ydata())
    finals = np.asarray([1.0, 0.9, 0.8, 0.3])
    for tau in (0.0, 0.25, 0.5, 0.85, 0.95):
        i = int(np.argmin(abs(taus - tau)))
        assert frac[i] == pytest.approx(np.mean(finals > taus[i]))
    assert frac[-1] == pytest.approx(0.25)  # tau = 1: the one seed that attains p*


def test_the_exact_band_is_the_seed_level_interval(report: Report) -> None:
    fig = plot_task(report, "toy")
    ax = fig.axes[0]
    band = ax.collections[0].get_paths()[0].vertices  # fill_between of symbolic
    runs = report.group("toy", "symbolic", "exact")
    exact = np.asarray([r.curve["exact_acceptance"] for r in runs])
    lo, hi = mean_band(exact, generator("toy", "symbolic", "exact", "curve band"))
    assert set(np.round(band[:, 1], 12)) <= set(np.round(np.concatenate([lo, hi]), 12))
    assert not np.allclose(lo, exact.min(axis=0))  # not the min-max band of before


def test_styles_layout_and_size(report: Report) -> None:
    for plot in (plot_task, plot_sampled, plot_profile):
        fig = plot(report, "toy")
        assert len(fig.axes) == 2  # one panel per configuration
        assert fig.get_size_inches()[0] == pytest.approx(3.4)
        (legend,) = fig.legends  # the legend belongs to the figure, outside the axes
        assert not any(ax.get_legend() for ax in fig.axes)
        lines = {
            ln.get_label(): ln for ln in fig.axes[0].lines if not ln.get_label().startswith("_")
        }
        styles = {(ln.get_color().lower(), str(ln.get_linestyle())) for ln in lines.values()}
        assert len(styles) == len(lines) == 2
        assert {c.lower() for c, _ in styles} == {
            COLORS["symbolic"].lower(),
            COLORS["sparse"].lower(),
        }
        texts = [t.get_text() for t in legend.get_texts()]
        assert any("band" in t for t in texts)
    assert LINESTYLES["symbolic"] != LINESTYLES["sparse"]
    texts = [t.get_text() for t in plot_sampled(report, "toy").legends[0].get_texts()]
    assert "band: Wilson 95%, rollout noise" in texts
