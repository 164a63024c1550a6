"""The sweep's figures, sized for one column of a paper (3.4 in wide, 8 pt text).

Per task, one panel per configuration (stacked):

* ``plot_task``: the exact acceptance probability of the greedy policy, mean over seeds,
  with the seed-level 95% bootstrap band (:func:`.statistics.mean_band`);
* ``plot_sampled``: the paper's estimate (greedy rollouts pooled over seeds) with its
  Wilson 95% band, labelled as what it is: rollout noise only;
* ``plot_profile``: the performance profile of the final exact acceptance (the fraction
  of seeds whose final acceptance exceeds τ·p*, with its bootstrap band).

Methods keep one Okabe-Ito colour and one line style everywhere; the legend sits below
the panels, outside the data; p* is a grey dashed line.  matplotlib's object-oriented
API only (no pyplot state); output is byte-stable.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

from ...render.figures import save_figure
from ...rl.methods import methods
from .aggregate import MethodSummary, Report, pooled

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["COLORS", "LINESTYLES", "plot_profile", "plot_sampled", "plot_task", "save_figure"]

# Okabe & Ito (2008), the colour-blind-safe palette of the automaton pictures.
COLORS = {"symbolic": "#0072B2", "sparse": "#D55E00", "lavaei": "#009E73", "taumdp": "#E69F00"}
LINESTYLES: dict[str, Any] = {
    "symbolic": "-",
    "sparse": "--",
    "lavaei": "-.",
    "taumdp": ":",
}
_SPARE = [("#CC79A7", (0, (5, 1, 1, 1))), ("#56B4E9", (0, (1, 1))), ("#000000", (0, (8, 2)))]
_WIDTH, _ROW = 3.4, 1.9  # inches: one column; one panel
_BAND_POINTS = 250  # checkpoints at which the seed-level band is computed


def _style(method: str) -> tuple[str, Any]:
    if method in COLORS:
        return COLORS[method], LINESTYLES[method]
    names = sorted(m for m in methods() if m not in COLORS)
    i = names.index(method) if method in names else 0
    return _SPARE[i % len(_SPARE)]


def _label(method: str) -> str:
    return methods()[method].label if method in methods() else method


def _panels(report: Report, task: str) -> tuple[Figure, list[tuple[str, Axes]]]:
    from matplotlib.figure import Figure

    configs = report.configurations(task)
    fig = Figure(figsize=(_WIDTH, _ROW * len(configs) + 0.75), layout="constrained")
    axes = fig.subplots(len(configs), 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(zip(configs, axes, strict=True))


def _finish(
    fig: Figure,
    panels: list[tuple[str, Axes]],
    task: str,
    p_star: float | None,
    what: str,
    band: str,
    *,
    xlabel: str = "training episode",
    ylabel: str = "P(accept)",
) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    for config, ax in panels:
        if p_star is not None:
            ax.axhline(p_star, color="0.45", ls=(0, (4, 2)), lw=0.7)
        ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.set_title(f"{task} ({config}): {what}", fontsize=8, loc="left")
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.25, lw=0.5)
    panels[-1][1].set_xlabel(xlabel, fontsize=8)
    handles, labels = panels[0][1].get_legend_handles_labels()
    if p_star is not None:
        handles.append(Line2D([], [], color="0.45", ls=(0, (4, 2)), lw=0.7))
        labels.append(f"p* = {p_star:.4f}")
    handles.append(Patch(color="0.6", alpha=0.4, lw=0))
    labels.append(band)
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=7, frameon=False)


def _groups(
    report: Report, task: str, panels: list[tuple[str, Axes]]
) -> Iterator[tuple[Axes, MethodSummary, str, Any]]:
    """Each group of ``task`` with the panel of its configuration, its colour and style."""
    for config, ax in panels:
        for s in report.summaries:
            if (s.task, s.configuration) == (task, config):
                yield ax, s, *_style(s.method)


def _p_star(report: Report, task: str) -> float:
    """The task's p* (that of its last group; 1 when it has none)."""
    return next((s.p_star for s in reversed(report.summaries) if s.task == task), 1.0)


def plot_task(report: Report, task: str) -> Figure:
    """The exact curves with their seed-level 95% bootstrap bands."""
    import numpy as np

    from .statistics import generator, mean_band

    fig, panels = _panels(report, task)
    for ax, s, color, ls in _groups(report, task, panels):
        runs = report.group(task, s.method, s.configuration)
        n = min(len(r.curve["episode"]) for r in runs)
        exact = np.asarray([r.curve["exact_acceptance"][:n] for r in runs])
        episodes = np.asarray(runs[0].curve["episode"][:n])
        idx = np.unique(np.linspace(0, n - 1, min(n, _BAND_POINTS)).round().astype(int))
        rng = generator(task, s.method, s.configuration, "curve band")
        lo, hi = mean_band(exact[:, idx], rng)
        ax.plot(episodes, exact.mean(axis=0), color=color, ls=ls, lw=1.1, label=_label(s.method))
        ax.fill_between(episodes[idx], lo, hi, color=color, alpha=0.18, lw=0)
    p_star = _p_star(report, task)
    _finish(fig, panels, task, p_star, "exact acceptance", "band: 95% CI over seeds")
    return fig


def plot_sampled(report: Report, task: str) -> Figure:
    """The paper's sampled estimate with its Wilson band (rollout noise only)."""
    fig, panels = _panels(report, task)
    for ax, s, color, ls in _groups(report, task, panels):
        p = pooled(report.group(task, s.method, s.configuration))
        ax.plot(p["episode"], p["sampled"], color=color, ls=ls, lw=1.0, label=_label(s.method))
        ax.fill_between(p["episode"], p["wilson_lo"], p["wilson_hi"], color=color, alpha=0.18, lw=0)
    p_star = _p_star(report, task)
    _finish(fig, panels, task, p_star, "sampled estimate", "band: Wilson 95%, rollout noise")
    return fig


def plot_profile(report: Report, task: str) -> Figure:
    """Performance profiles: the fraction of seeds whose final exact acceptance exceeds
    τ·p*, against τ, with its seed-level 95% bootstrap band."""
    import numpy as np

    from .statistics import generator, mean_band

    fig, panels = _panels(report, task)
    taus = np.linspace(0.0, 1.0, 201)
    for ax, s, color, ls in _groups(report, task, panels):
        scores = np.asarray(s.final_exact) / s.p_star
        above = (scores[:, None] > taus[None, :] - 1e-12).astype(float)
        above[:, -1] = scores >= 1.0 - 1e-9  # tau = 1: the seeds that attain p*
        lo, hi = mean_band(above, generator(task, s.method, s.configuration, "profile band"))
        ax.step(
            taus,
            above.mean(axis=0),
            where="post",
            color=color,
            ls=ls,
            lw=1.1,
            label=_label(s.method),
        )
        ax.fill_between(taus, lo, hi, step="post", color=color, alpha=0.15, lw=0)
    _finish(
        fig,
        panels,
        task,
        None,
        "profile of the final policy",
        "band: 95% CI over seeds",
        xlabel="τ (final exact acceptance / p*)",
        ylabel="seeds > τ",
    )
    return fig
