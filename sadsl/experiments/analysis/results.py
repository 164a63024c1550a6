"""The sweep's results from its run files: seed-level statistics, the claims' verdicts,
the tables, ``summary.json``, ``summary.md`` and the figures.

This is the one place where the report is aggregated: :func:`write_results` builds the
:class:`~.aggregate.Report`, analyses it (:mod:`.seedstats`, needs scipy: the ``stats``
extra), decides the claims (:mod:`.claims`, :mod:`.verdicts`) and writes every file
(:mod:`.tables`, :mod:`.summary`, :mod:`.plots`).  Without scipy it writes the tables
and a summary without intervals, and says so.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from ...support.outputs import atomic_write_text
from .aggregate import Report, build_report
from .summary import summary_document, summary_markdown
from .tables import write_tables

__all__ = ["write_results"]

Note = Callable[[str], None]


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
    document = summary_document(report, analysis, verdicts)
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
    atomic_write_text(md, summary_markdown(report, analysis, verdicts, wall, images=plots))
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
