"""Learning-curve plots in the paper's style: acceptance of the learned policy vs episode.

Left: the paper's estimate (greedy rollouts pooled over seeds, Wilson 95% band); right:
the exact acceptance probability (mean over seeds, min-max band).  p* is the dashed line.
matplotlib's object-oriented API only (no pyplot state); output is byte-stable.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..render.figures import save_figure
from ..rl.methods import methods
from .report import Report, pooled

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["COLORS", "plot_task", "save_figure"]  # save_figure: from sadsl.render.figures

COLORS = {"symbolic": "#1f77b4", "sparse": "#7f7f7f", "lavaei": "#d62728", "taumdp": "#2ca02c"}


def plot_task(report: Report, task: str) -> Figure:
    """One figure per task, one line per method."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 3.8), layout="constrained")
    ax_s, ax_e = fig.subplots(1, 2, sharey=True)
    rows = [s for s in report.summaries if s.task == task]
    p_star = rows[0].p_star if rows else 1.0
    for s in rows:
        p = pooled([r for r in report.runs if r.task == task and r.method == s.method])
        color = COLORS.get(s.method)
        label = methods()[s.method].label if s.method in methods() else s.method
        ax_s.plot(p["episode"], p["sampled"], color=color, lw=1.2, label=label)
        ax_s.fill_between(
            p["episode"], p["wilson_lo"], p["wilson_hi"], color=color, alpha=0.2, lw=0
        )
        ax_e.plot(p["episode"], p["exact_mean"], color=color, lw=1.2, label=label)
        ax_e.fill_between(
            p["episode"], p["exact_min"], p["exact_max"], color=color, alpha=0.15, lw=0
        )
    for ax, title in (
        (ax_s, "sampled (pooled over seeds, Wilson 95%)"),
        (ax_e, "exact (mean over seeds, min-max)"),
    ):
        ax.axhline(p_star, color="black", ls="--", lw=0.8, label=f"p* = {p_star:.4f}")
        ax.set_xlabel("training episode")
        ax.set_title(title, fontsize=10)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    ax_s.set_ylabel("P(accept) of the learned policy")
    ax_e.legend(loc="lower right", fontsize=8)
    fig.suptitle(task)
    return fig
