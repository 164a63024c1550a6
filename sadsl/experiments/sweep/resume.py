"""Honest resume: which planned runs are finished, and whether a sweep may continue at all.

A run counts as finished only if its folder holds a ``run.json`` that is a JSON object
naming this very run with the fingerprint the plan expects, and a ``curve.csv`` whose
columns are the curve's and whose last checkpoint is the run's last episode.  Anything
else (a missing, empty or garbage file, a run of another budget or configuration) is
unfinished and runs again.  A resume whose plan or task fingerprints differ from the
recorded ones is refused, naming what changed (S002); a folder holding another sweep or
runs outside the plan is refused too (S003), so a report holds exactly the planned runs.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from ...errors import Diagnostic, SweepError
from ..run import CURVE_COLUMNS
from .plan import FINGERPRINT_PARTS, Job, Plan, job_fingerprint

__all__ = [
    "RunState",
    "check_fresh",
    "check_resume",
    "expected_fingerprint",
    "foreign_runs",
    "run_state",
]

RunState = Literal["finished", "absent", "damaged", "stale"]


def _curve_ok(path: Path, episodes: int) -> bool:
    try:
        rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    except (OSError, UnicodeDecodeError, csv.Error):
        return False
    if len(rows) < 2 or tuple(rows[0]) != CURVE_COLUMNS:
        return False
    try:
        body = [[float(x) for x in r] for r in rows[1:]]
    except ValueError:
        return False
    return all(len(r) == len(CURVE_COLUMNS) for r in body) and body[-1][0] == episodes


def run_state(job: Job, fingerprint: Mapping[str, Any]) -> RunState:
    """Whether ``job``'s folder holds it finished with ``fingerprint`` (see the module doc)."""
    d = job.run_dir
    if not d.exists():
        return "absent"
    try:
        run = json.loads((d / "run.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return "damaged"
    if not isinstance(run, dict) or not _curve_ok(d / "curve.csv", job.episodes):
        return "damaged"
    names = (run.get("task"), run.get("method"), run.get("seed"), run.get("episodes"))
    if names != (job.task, job.method, job.seed, job.episodes):
        return "stale"
    return "finished" if run.get("fingerprint") == dict(fingerprint) else "stale"


def foreign_runs(out_dir: Path, jobs: Sequence[Job]) -> list[str]:
    """Folders under ``OUT/runs`` that are not runs of the plan (temporary ones aside)."""
    runs = out_dir / "runs"
    if not runs.is_dir():
        return []
    names = {j.name for j in jobs}
    return sorted(p.name for p in runs.iterdir() if p.name not in names and p.name[:1] != ".")


def _refuse_foreign(out_dir: Path, foreign: list[str]) -> SweepError:
    shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
    return SweepError.single(
        "S003",
        f"{out_dir / 'runs'} holds {len(foreign)} run(s) that are not part of this sweep "
        f"({shown}): a report would mix them in",
        None,
        "give the sweep a folder of its own with --out (or remove those runs)",
    )


def check_fresh(out_dir: Path, jobs: Sequence[Job]) -> None:
    """A new sweep needs a folder without another sweep or runs outside its plan (S003);
    a folder holding the same plan is started over."""
    from .plan import read_plan

    if (out_dir / "sweep.json").exists():
        try:
            same = {j.key() for j in read_plan(out_dir).jobs} == {j.key() for j in jobs}
        except SweepError:
            same = False
        if not same:
            raise SweepError.single(
                "S003",
                f"{out_dir} already holds another sweep (sweep.json)",
                None,
                f"continue it with 'sadsl experiment --resume --out {out_dir}', "
                "or start this one in another --out folder",
            )
    foreign = foreign_runs(out_dir, jobs)
    if foreign:
        raise _refuse_foreign(out_dir, foreign)


def _plan_changes(recorded: Sequence[Job], planned: Sequence[Job]) -> list[str]:
    old = {j.name: j for j in recorded}
    new = {j.name: j for j in planned}
    out = []
    added, dropped = sorted(set(new) - set(old)), sorted(set(old) - set(new))
    if added:
        out.append(f"{len(added)} run(s) not in the recorded plan ({', '.join(added[:3])}...)")
    if dropped:
        out.append(f"{len(dropped)} recorded run(s) left out ({', '.join(dropped[:3])}...)")
    common = sorted(set(old) & set(new))
    for what in ("episodes", "engine"):
        diff = [n for n in common if getattr(old[n], what) != getattr(new[n], what)]
        if diff:
            was, now = getattr(old[diff[0]], what), getattr(new[diff[0]], what)
            out.append(f"{what} of {len(diff)} run(s) ({diff[0]}: {was} recorded, {now} now)")
    return out


def check_resume(
    plan: Plan, jobs: Sequence[Job], fingerprints: Mapping[str, Mapping[str, str]]
) -> None:
    """Refuse to resume (S002) when the plan or a task's fingerprint differs from the
    recorded ones; S003 when the folder holds runs outside the plan."""
    out_dir = Path(jobs[0].out_dir)
    from .plan import _version

    changes = _plan_changes(plan.jobs, jobs)
    if plan.version != _version():
        changes.append(f"the sadsl version: {plan.version} recorded, {_version()} now")
    paths = {j.task: j.task_path for j in jobs}
    for task, now in sorted(fingerprints.items()):
        was = plan.tasks.get(task)
        if was is None:
            continue  # a task new to the plan is reported as added runs
        parts = [FINGERPRINT_PARTS[p] for p in FINGERPRINT_PARTS if was.get(p) != now.get(p)]
        if parts:
            out = f"task {task} ({paths.get(task, '?')}): " + ", ".join(parts) + " changed"
            changes.append(out)
    if changes:
        raise SweepError(
            [
                _diag(
                    f"cannot resume the sweep in {out_dir}: it differs from the recorded plan",
                    changes,
                    "resume with the same tasks, methods, seeds, budget and engine, or start "
                    "the changed sweep in another --out folder",
                )
            ]
        )
    foreign = foreign_runs(out_dir, jobs)
    if foreign:
        raise _refuse_foreign(out_dir, foreign)


def _diag(message: str, notes: list[str], hint: str) -> Diagnostic:
    return Diagnostic("error", "S002", message, None, hint, tuple(notes))


def expected_fingerprint(job: Job, fingerprints: Mapping[str, Mapping[str, str]]) -> Any:
    """The fingerprint ``job``'s ``run.json`` must hold."""
    return job_fingerprint(job, fingerprints[job.task])
