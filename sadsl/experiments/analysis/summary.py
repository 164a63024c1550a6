"""The one writer of a sweep's summary: ``summary.json`` and ``summary.md``.

With the seed-level statistics (:mod:`.seedstats`, scipy) both hold every group's
intervals, every pair of methods and every claim's verdict; without them, the groups
and a table without intervals.  ``summary.md`` is a sequence of blocks (the title, the
wall time, the introduction, the verdict table, then per task its tables) separated by
one blank line.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from .aggregate import MethodSummary, Report
from .metrics import THRESHOLDS
from .statistics import wilson

if TYPE_CHECKING:
    from .claims import Claim
    from .seedstats import Analysis
    from .statistics import Estimate, Spread
    from .verdicts import Verdict

__all__ = ["SUMMARY_FORMAT", "summary_document", "summary_markdown"]

SUMMARY_FORMAT = "sadsl-summary/2"  # an object of groups (and pairs, claims); /1 was a list


def summary_document(
    report: Report, analysis: Analysis | None = None, verdicts: Sequence[Verdict] = ()
) -> dict[str, Any]:
    """``summary.json``: every group, and with ``analysis`` its statistics (value,
    interval, estimator), every pair of methods, every claim's verdict and the
    estimators by name."""
    if analysis is None:
        return {"format": SUMMARY_FORMAT, "groups": [s.to_dict() for s in report.summaries]}
    from .statistics import ESTIMATORS

    groups = []
    for s in report.summaries:
        g = analysis.groups[s.task, s.method, s.configuration]
        groups.append({**s.to_dict(), "statistics": g.to_dict()})
    return {
        "format": SUMMARY_FORMAT,
        "estimators": ESTIMATORS,
        "groups": groups,
        "pairs": [p.to_dict() for p in analysis.pairs],
        "claims": [v.to_dict() for v in verdicts],
    }


_LEVELS = [f"{level:g} p*" for level in THRESHOLDS]  # "0.9 p*", "0.99 p*"

_PLAIN_INTRO = (
    "Episodes until the exact acceptance probability of the greedy policy first reaches "
    f'{" and ".join(_LEVELS)}: median over seeds (min-max); "never" when at most half of '
    "the seeds get there. Final: exact acceptance (mean over seeds) and the pooled sampled "
    "estimate with its Wilson 95% interval. AUC: area under the exact curve, normalised."
)

_INTRO = (
    "Every statistic is over seeds (one value per training run); intervals are 95% "
    "percentile-bootstrap intervals over seeds (scipy.stats.bootstrap, 10,000 resamples). "
    "A group's own statistics resample its seeds; a difference between two methods of a "
    "configuration (mean X - Y, std X - Y) is paired by seed: seed s trained both, and a "
    "resample draws seeds, each with both of its values; P(X > Y) is resampled stratified "
    "by method. Each row and each verdict names its configuration (docs/experiments.md, "
    '"Configurations"). **final exact**: the exact acceptance '
    "probability of the final greedy policy, mean over seeds. **IQM**: its interquartile "
    "mean. **AUC**: the area under the exact curve over the episode span, mean over seeds. "
    + ", ".join(f"**to {level:g} p\\***" for level in THRESHOLDS)
    + ": the first checkpoint whose exact acceptance reaches "
    "that level, median [interquartile range] over seeds, a seed that never gets there "
    "counting as infinitely many episodes. **sampled**: the paper's estimate, greedy "
    "rollouts pooled over seeds, with its Wilson 95% interval: rollout noise only, not "
    "the spread between seeds. Pairs: P(X > Y) is the probability that a seed of X ends "
    "higher than a seed of Y (ties count half); the Mann-Whitney p-values are Holm-"
    "corrected over the pairs of a task and configuration. Estimators: `summary.json`."
)


def summary_markdown(
    report: Report,
    analysis: Analysis | None = None,
    verdicts: Sequence[Verdict] = (),
    wall_seconds: float | None = None,
    images: bool = True,
) -> str:
    """``summary.md``: the verdict table, then per task its groups (with their seed-level
    intervals and the pairs of methods when ``analysis`` is given)."""
    blocks = ["# Experiment summary"]
    if wall_seconds is not None:
        blocks.append(f"Sweep wall time: {wall_seconds:.1f} s.")
    blocks.append(_PLAIN_INTRO if analysis is None else _INTRO)
    if verdicts:
        blocks.append(_claims_table(verdicts, report.configurations()))
    for task in report.tasks:
        rows = [s for s in report.summaries if s.task == task]
        blocks += [f"## {task}", f"p* = {rows[0].p_star:.6f}"]
        if analysis is None:
            if images:
                blocks.append(f"![{task}]({task}.png)")
            blocks.append(_plain_table(rows))
        else:
            if images:
                blocks.append(f"![{task}]({task}.png) ![{task} profile]({task}_profile.png)")
            blocks.append(_groups_table(rows, analysis))
            pairs = _pairs_table(analysis, task)
            blocks += [pairs] if pairs else []
        blocks += _tau_notes(rows, configurations=analysis is not None)
    return "\n\n".join(blocks) + "\n"


def _sampled(s: MethodSummary) -> str:
    """The pooled sampled estimate of the final checkpoint with its Wilson interval."""
    lo, hi = wilson(s.final_successes, s.final_rollouts)
    return f"{s.final_successes / max(s.final_rollouts, 1):.3f} [{lo:.3f}, {hi:.3f}]"


def _plain_table(rows: list[MethodSummary]) -> str:
    head = ["configuration", "method", "seeds", *(f"to {x}" for x in _LEVELS), "final exact"]
    head += ["final sampled (95% CI)", "AUC", "wall s", "steps/s"]
    lines = [_row(head), "|---" * len(head) + "|"]
    for s in rows:
        cells = [s.configuration, s.method, str(len(s.seeds))]
        cells += [s.reach_text(level) for level in THRESHOLDS]
        cells += [f"{statistics.fmean(s.final_exact):.3f}", _sampled(s)]
        cells += [f"{statistics.fmean(s.auc):.3f}", f"{s.wall_seconds:.1f}"]
        lines.append(_row([*cells, f"{s.steps_per_second:,.0f}"]))
    return "\n".join(lines)


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _ci(e: Estimate, digits: int = 3) -> str:
    if math.isnan(e.lo):
        return f"{e.value:.{digits}f}"
    return f"{e.value:.{digits}f} [{e.lo:.{digits}f}, {e.hi:.{digits}f}]"


def _reach(sp: Spread) -> str:
    n = sp.reached + sp.never
    if math.isinf(sp.median):
        return f"never ({sp.reached}/{n} seeds reach)"
    q3 = "never" if math.isinf(sp.q3) else f"{sp.q3:.0f}"
    text = f"{sp.median:.0f} [{sp.q1:.0f}, {q3}]"
    return text + (f", {sp.never}/{n} never" if sp.never else "")


def _groups_table(rows: list[MethodSummary], analysis: Analysis) -> str:
    head = ["configuration", "method", "seeds", "final exact", "IQM", "AUC"]
    head += [f"to {x}" for x in _LEVELS]
    head += ["sampled (Wilson 95%, rollout noise)", "wall s", "steps/s"]
    lines = [_row(head), "|---" * len(head) + "|"]
    for s in rows:
        g = analysis.groups[s.task, s.method, s.configuration]
        lines.append(
            f"| {s.configuration} | {s.method} | {len(s.seeds)} | {_ci(g.final)} | "
            f"{_ci(g.final_iqm)} | {_ci(g.auc)} | "
            + " | ".join(_reach(g.reach[lvl]) for lvl in THRESHOLDS)
            + f" | {_sampled(s)} | {s.wall_seconds:.1f} | {s.steps_per_second:,.0f} |"
        )
    return "\n".join(lines)


def _pairs_table(analysis: Analysis, task: str) -> str:
    pairs = [p for p in analysis.pairs if p.task == task]
    if not pairs:
        return ""
    lines = [
        "| configuration | X vs Y | P(X > Y), final | mean X − Y, final "
        "| Mann-Whitney p | Holm p |",
        "|---|---|---|---|---|---|",
    ]
    for p in pairs:
        lines.append(
            f"| {p.configuration} | {p.a} vs {p.b} | {_ci(p.improvement, 2)} | "
            f"{_ci(p.difference)} | {p.p_value:.2g} | {p.p_holm:.2g} |"
        )
    return "\n".join(lines)


def _claims_table(verdicts: Sequence[Verdict], configs: list[str]) -> str:
    lines = [
        "## The paper's claims",
        "",
        "Each claim is decided from the seed-level intervals (docs/experiments.md, "
        '"How verdicts are computed"): **holds**, **fails** (the data show the opposite), '
        "**inconclusive**, or not run.",
        "",
        "| task | claim (source) | comparison | " + " | ".join(configs) + " |",
        "|---|---|---|" + "---|" * len(configs),
    ]
    rows: dict[Claim, dict[str, Verdict]] = {}
    for v in verdicts:
        rows.setdefault(v.claim, {})[v.configuration] = v
    for c, by_config in rows.items():
        cells = []
        for config in configs:
            got = by_config.get(config)
            cells.append("—" if got is None else f"**{got.verdict}**: {got.evidence}")
        lines.append(
            f"| {c.task} | “{c.text}” ({c.source}) | {c.comparison()} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


def _tau_notes(rows: list[MethodSummary], configurations: bool) -> list[str]:
    """The tau-MDP's state counts under a task's table (per configuration, if asked)."""
    out: list[str] = []
    for s in rows:
        if s.extra.get("reachable_states") is not None:
            where = f" ({s.configuration})" if configurations else ""
            out.append(
                f"tau-MDP{where}: tau = {s.extra.get('tau')}, reachable states "
                f"{s.extra['reachable_states']:,}, "
                f"visited {s.extra.get('visited_states', 0):,}."
            )
    return out
