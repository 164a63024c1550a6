"""The sweep's results from its run files: seed-level statistics, the claims' verdicts,
``summary.json``, ``summary.md`` and the figures.

This is the one place where the report is aggregated: :func:`write_results` builds the
:class:`~.report.Report`, analyses it (:mod:`.seedstats`, needs scipy: the ``stats``
extra), decides the claims (:mod:`.claims`, :mod:`.verdicts`) and writes every file.
Without scipy it writes the tables and a summary without intervals, and says so.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...support.outputs import atomic_write_text
from .aggregate import (
    SUMMARY_FORMAT,
    THRESHOLDS,
    Report,
    build_report,
    summary_markdown,
    tau_lines,
    write_tables,
)
from .statistics import wilson

if TYPE_CHECKING:
    from .claims import Claim
    from .seedstats import Analysis
    from .statistics import Estimate, Spread
    from .verdicts import Verdict

__all__ = ["results_document", "results_markdown", "write_results"]

Note = Callable[[str], None]


def results_document(report: Report, analysis: Analysis, verdicts: list[Verdict]) -> dict[str, Any]:
    """``summary.json``: every group with its statistics (value, interval, estimator),
    every pair of methods, every claim's verdict, and the estimators by name."""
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
    "**to 0.9 p\\***, **to 0.99 p\\***: the first checkpoint whose exact acceptance reaches "
    "that level, median [interquartile range] over seeds, a seed that never gets there "
    "counting as infinitely many episodes. **sampled**: the paper's estimate, greedy "
    "rollouts pooled over seeds, with its Wilson 95% interval: rollout noise only, not "
    "the spread between seeds. Pairs: P(X > Y) is the probability that a seed of X ends "
    "higher than a seed of Y (ties count half); the Mann-Whitney p-values are Holm-"
    "corrected over the pairs of a task and configuration. Estimators: `summary.json`."
)


def _claims_table(verdicts: list[Verdict], configs: list[str]) -> list[str]:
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
    return lines


def results_markdown(
    report: Report,
    analysis: Analysis,
    verdicts: list[Verdict],
    wall_seconds: float | None = None,
    images: bool = True,
) -> str:
    """``summary.md``: the verdict table, then per task the statistics and the pairs."""
    lines = ["# Experiment summary", ""]
    if wall_seconds is not None:
        lines += [f"Sweep wall time: {wall_seconds:.1f} s.", ""]
    lines += [_INTRO, ""]
    if verdicts:
        lines += [*_claims_table(verdicts, report.configurations()), ""]
    for task in report.tasks:
        rows = [s for s in report.summaries if s.task == task]
        lines += [f"## {task}", "", f"p* = {rows[0].p_star:.6f}", ""]
        if images:
            lines += [f"![{task}]({task}.png) ![{task} profile]({task}_profile.png)", ""]
        lines += [
            "| configuration | method | seeds | final exact | IQM | AUC | to 0.9 p* "
            "| to 0.99 p* | sampled (Wilson 95%, rollout noise) | wall s | steps/s |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for s in rows:
            g = analysis.groups[s.task, s.method, s.configuration]
            lo, hi = wilson(s.final_successes, s.final_rollouts)
            lines.append(
                f"| {s.configuration} | {s.method} | {len(s.seeds)} | {_ci(g.final)} | "
                f"{_ci(g.final_iqm)} | {_ci(g.auc)} | "
                + " | ".join(_reach(g.reach[lvl]) for lvl in THRESHOLDS)
                + f" | {s.final_successes / max(s.final_rollouts, 1):.3f} [{lo:.3f}, {hi:.3f}]"
                f" | {s.wall_seconds:.1f} | {s.steps_per_second:,.0f} |"
            )
        pairs = [p for p in analysis.pairs if p.task == task]
        if pairs:
            lines += [
                "",
                "| configuration | X vs Y | P(X > Y), final | mean X − Y, final "
                "| Mann-Whitney p | Holm p |",
                "|---|---|---|---|---|---|",
            ]
            for p in pairs:
                lines.append(
                    f"| {p.configuration} | {p.a} vs {p.b} | {_ci(p.improvement, 2)} | "
                    f"{_ci(p.difference)} | {p.p_value:.2g} | {p.p_holm:.2g} |"
                )
        lines += tau_lines(rows, configurations=True)
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def write_results(
    out: str | Path,
    *,
    plots: bool = True,
    claims: str | Path | None = None,
    note: Note | None = None,
) -> list[Path]:
    """Every result file of the sweep in ``out``; ``claims`` replaces the bundled claims
    file; ``note`` is told what is left out (no scipy, no matplotlib)."""
    from ...rl.methods import method_names
    from .claims import bundled_claims, load_claims

    tell = note or (lambda _msg: None)
    d = Path(out)
    report = build_report(d, tell)
    known = frozenset(method_names())
    claim_list = load_claims(claims, methods=known) if claims is not None else bundled_claims()
    try:
        from .seedstats import analyse
        from .verdicts import evaluate_claims

        analysis = analyse(report)
    except ImportError as exc:
        if exc.name != "scipy" and not str(exc.name).startswith("scipy."):
            raise
        tell("note: scipy is not installed: no seed-level intervals (pip install 'sadsl[stats]')")
        analysis = None
    verdicts = evaluate_claims(claim_list, analysis) if analysis is not None else []
    document = results_document(report, analysis, verdicts) if analysis is not None else None
    paths = write_tables(report, d, document)
    sweep = d / "sweep.json"
    wall = json.loads(sweep.read_text()).get("wall_seconds") if sweep.is_file() else None
    if plots:
        try:
            paths += _figures(report, d)
        except ImportError as exc:
            extra = "stats" if exc.name == "scipy" else "plot"
            tell(f"note: {exc.name} is not installed: no plots (pip install 'sadsl[{extra}]')")
            plots = False
    md = d / "summary.md"
    if analysis is None:
        text = summary_markdown(report, wall, images=plots)
    else:
        text = results_markdown(report, analysis, verdicts, wall, images=plots)
    atomic_write_text(md, text)
    return [*paths, md]


def _figures(report: Report, d: Path) -> list[Path]:
    from .plots import plot_profile, plot_sampled, plot_task, save_figure

    paths = []
    for task in report.tasks:
        for name, fig in (
            (task, plot_task(report, task)),
            (f"{task}_sampled", plot_sampled(report, task)),
            (f"{task}_profile", plot_profile(report, task)),
        ):
            for ext in ("png", "svg"):
                paths.append(save_figure(fig, d / f"{name}.{ext}", dpi=200))
    return paths
