"""A sweep's runs aggregated: each run read from its files, grouped by task, method and
configuration, and pooled per checkpoint.

Per checkpoint, the sampled estimate is pooled over seeds (X successes of n = seeds x
rollouts) with a Wilson 95% interval (SEMANTICS.md 7.3); the exact acceptance is averaged.
"""

from __future__ import annotations

import csv
import io
import json
import math
import statistics
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...rl.methods import methods
from ...rl.tasks import PAPER_TASKS
from ..run import CURVE_COLUMNS
from .metrics import THRESHOLDS, auc, first_reach
from .statistics import wilson

__all__ = [
    "CONFIGURATION_ORDER",
    "DEFAULT_CONFIGURATION",
    "POOLED_COLUMNS",
    "MethodSummary",
    "Report",
    "Run",
    "build_report",
    "load_runs",
    "pooled",
    "read_curve",
]

POOLED_COLUMNS = (
    "episode",
    "successes",
    "rollouts",
    "sampled",
    "wilson_lo",
    "wilson_hi",
    "exact_mean",
    "exact_min",
    "exact_max",
)


DEFAULT_CONFIGURATION = "exact"  # a run record without a "configuration" key is one of these
CONFIGURATION_ORDER = ("exact", "paper", "authors")


@dataclass
class Run:
    task: str
    method: str
    seed: int
    summary: dict[str, Any]
    curve: dict[str, list[float]]
    configuration: str = DEFAULT_CONFIGURATION


def _planned(out_dir: Path) -> set[str] | None:
    """The run folders ``OUT/sweep.json`` plans (None without a readable plan)."""
    from ...errors import SweepError
    from ..sweep.plan import read_plan

    if not (out_dir / "sweep.json").is_file():
        return None
    try:
        return {job.name for job in read_plan(out_dir).jobs}
    except SweepError:
        return None


def _read_run(run_dir: Path) -> Run | None:
    """The run in ``run_dir``, or None when its files are missing or damaged."""
    try:
        summary = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
        curve = read_curve((run_dir / "curve.csv").read_text(encoding="utf-8"))
        if not curve["episode"] or not isinstance(summary, dict):
            return None
        config = str(summary.get("configuration", DEFAULT_CONFIGURATION))
        return Run(
            str(summary["task"]),
            str(summary["method"]),
            int(summary["seed"]),
            summary,
            curve,
            config,
        )
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        return None


def read_curve(text: str) -> dict[str, list[float]]:
    """The columns of a ``curve.csv`` (:data:`CURVE_COLUMNS`), as floats: parsed by numpy
    in one call over the whole file; a file numpy cannot read so (other columns, quoted or
    damaged cells) goes through the csv module, which raises ValueError on damage."""
    head, _, body = text.partition("\n")
    if head == ",".join(CURVE_COLUMNS) and body.endswith("\n") and '"' not in body:
        n_rows = body.count("\n")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # (a damaged cell: below)
            values = np.fromstring(body.replace("\n", ","), sep=",")
        if values.size == n_rows * len(CURVE_COLUMNS):
            table = values.reshape(n_rows, len(CURVE_COLUMNS)).T
            return {c: table[i].tolist() for i, c in enumerate(CURVE_COLUMNS)}
    rows = list(csv.DictReader(io.StringIO(text)))
    return {c: [float(r[c]) for r in rows] for c in CURVE_COLUMNS}


def load_runs(out_dir: str | Path, note: Callable[[str], None] | None = None) -> list[Run]:
    """The finished runs under ``OUT/runs``, sorted: those ``OUT/sweep.json`` plans when
    it exists (a folder outside the plan is not reported), each with a readable
    ``run.json`` and ``curve.csv``; ``note`` is told what is left out and why."""
    d = Path(out_dir)
    planned = _planned(d)
    runs, outside, damaged = [], [], []
    for run_json in sorted(d.glob("runs/*/run.json")):
        name = run_json.parent.name
        if planned is not None and name not in planned:
            outside.append(name)
            continue
        run = _read_run(run_json.parent)
        if run is None:
            damaged.append(name)
        else:
            runs.append(run)
    tell = note or (lambda _msg: None)
    if outside:
        shown = ", ".join(outside[:5]) + (" ..." if len(outside) > 5 else "")
        tell(f"note: {len(outside)} run folder(s) outside the plan in sweep.json are not "
             f"reported: {shown}")  # fmt: skip
    if damaged:
        shown = ", ".join(damaged[:5]) + (" ..." if len(damaged) > 5 else "")
        tell(f"note: {len(damaged)} run folder(s) with damaged files are not reported "
             f"(redo them with 'sadsl experiment --resume'): {shown}")  # fmt: skip
    return runs


@dataclass
class MethodSummary:
    task: str
    method: str
    seeds: list[int]
    p_star: float
    reach: dict[float, list[int | None]]
    final_exact: list[float]
    final_successes: int
    final_rollouts: int
    auc: list[float]
    wall_seconds: float
    steps_per_second: float
    extra: dict[str, Any] = field(default_factory=dict)
    configuration: str = DEFAULT_CONFIGURATION

    def reach_text(self, level: float) -> str:
        hits = self.reach[level]
        got = sorted(h for h in hits if h is not None)
        never = len(hits) - len(got)
        if len(got) * 2 <= len(hits):
            return (
                "never" if not got else f"never ({len(got)}/{len(hits)} seeds: {got[0]}-{got[-1]})"
            )
        med = statistics.median([h if h is not None else math.inf for h in hits])
        text = f"{med:.0f} ({got[0]}-{got[-1]})"
        return text + (f", {never} never" if never else "")

    def to_dict(self) -> dict[str, Any]:
        lo, hi = wilson(self.final_successes, self.final_rollouts)
        return {
            "task": self.task,
            "method": self.method,
            "configuration": self.configuration,
            "seeds": self.seeds,
            "p_star": self.p_star,
            **{f"episodes_to_{lvl}_p_star": self.reach[lvl] for lvl in THRESHOLDS},
            "final_exact_mean": statistics.fmean(self.final_exact),
            "final_exact_per_seed": self.final_exact,
            "final_sampled": self.final_successes / max(self.final_rollouts, 1),
            "final_sampled_wilson95": [lo, hi],
            "auc_mean": statistics.fmean(self.auc),
            "wall_seconds": self.wall_seconds,
            "steps_per_second": self.steps_per_second,
            **self.extra,
        }


@dataclass
class Report:
    runs: list[Run]
    summaries: list[MethodSummary]

    @property
    def tasks(self) -> list[str]:
        return list(dict.fromkeys(s.task for s in self.summaries))

    def configurations(self, task: str | None = None) -> list[str]:
        """The configurations present (of ``task``), in report order."""
        return list(
            dict.fromkeys(s.configuration for s in self.summaries if task in (None, s.task))
        )

    def group(self, task: str, method: str, configuration: str) -> list[Run]:
        """The runs of one (task, method, configuration), by seed."""
        return [
            r
            for r in self.runs
            if (r.task, r.method, r.configuration) == (task, method, configuration)
        ]


def _summarise(task: str, method: str, configuration: str, runs: list[Run]) -> MethodSummary:
    p_star = float(runs[0].summary["p_star"])
    reach = {
        lvl: [
            first_reach(r.curve["episode"], r.curve["exact_acceptance"], lvl * p_star) for r in runs
        ]
        for lvl in THRESHOLDS
    }
    extra: dict[str, Any] = {}
    for key in ("tau", "reachable_states", "visited_states", "beta"):
        values = [r.summary[key] for r in runs if key in r.summary]
        if values:
            extra[key] = values[0] if key != "visited_states" else max(values)
    return MethodSummary(
        task=task,
        method=method,
        seeds=[r.seed for r in runs],
        p_star=p_star,
        reach=reach,
        final_exact=[r.curve["exact_acceptance"][-1] for r in runs],
        final_successes=int(sum(r.curve["successes"][-1] for r in runs)),
        final_rollouts=int(sum(r.curve["rollouts"][-1] for r in runs)),
        auc=[auc(r.curve["episode"], r.curve["exact_acceptance"]) for r in runs],
        wall_seconds=sum(
            float(r.summary.get("wall_seconds", r.summary["train_seconds"])) for r in runs
        ),
        steps_per_second=statistics.fmean(float(r.summary["steps_per_second"]) for r in runs),
        extra=extra,
        configuration=configuration,
    )


def build_report(out_dir: str | Path, note: Callable[[str], None] | None = None) -> Report:
    runs = load_runs(out_dir, note)
    groups: dict[tuple[str, str, str], list[Run]] = {}
    for r in runs:
        groups.setdefault((r.task, r.configuration, r.method), []).append(r)
    order = {name: m.rank for name, m in methods().items()}
    paper = {name: i for i, name in enumerate(PAPER_TASKS)}
    configs = {name: i for i, name in enumerate(CONFIGURATION_ORDER)}
    keys = sorted(
        groups,
        key=lambda k: (
            paper.get(k[0], 99),
            k[0],
            configs.get(k[1], 9),
            k[1],
            order.get(k[2], 9),
            k[2],
        ),
    )
    return Report(runs, [_summarise(t, m, c, groups[t, c, m]) for t, c, m in keys])


def pooled(runs: list[Run]) -> dict[str, list[float]]:
    """Per checkpoint of one (task, method): pooled successes, Wilson band, exact mean/min/max."""
    n_points = min(len(r.curve["episode"]) for r in runs)
    out: dict[str, list[float]] = {k: [] for k in POOLED_COLUMNS}
    for i in range(n_points):
        x = int(sum(r.curve["successes"][i] for r in runs))
        n = int(sum(r.curve["rollouts"][i] for r in runs))
        lo, hi = wilson(x, n)
        exact = [r.curve["exact_acceptance"][i] for r in runs]
        out["episode"].append(runs[0].curve["episode"][i])
        out["successes"].append(x)
        out["rollouts"].append(n)
        out["sampled"].append(x / n if n else float("nan"))
        out["wilson_lo"].append(lo)
        out["wilson_hi"].append(hi)
        out["exact_mean"].append(statistics.fmean(exact))
        out["exact_min"].append(min(exact))
        out["exact_max"].append(max(exact))
    return out
