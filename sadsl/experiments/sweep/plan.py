"""A sweep's plan: its runs, the fingerprint of everything that determines them, ``sweep.json``.

A run is determined by its task (the task file, the spec text, the compiled and MDP tables,
the training configuration), its method, seed and episode budget, the engine and the sadsl
version.  The plan records, per task, a SHA-256 digest of each of these parts, so that a
resumed sweep can tell exactly what changed since it began (codes S001-S003,
docs/errors.md).  ``sweep.json`` is written before the first run starts.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...errors import ArgumentValueError, NotApplicableError, SweepError
from ...rl.methods import get_method
from ...rl.tasks import PAPER_TASKS, Task, find_task
from ...rl.tasks.located import Override
from ...support.inputs import read_input
from ...support.outputs import atomic_write_text
from ..run import train_fields

__all__ = [
    "FINGERPRINT_PARTS",
    "PLAN_FORMAT",
    "Job",
    "Plan",
    "check_scale",
    "job_fingerprint",
    "plan_jobs",
    "read_plan",
    "task_fingerprint",
    "write_plan",
]

PLAN_FORMAT = "sadsl-sweep/1"
LEGACY = ""  # a plan of an earlier sadsl: runs and sessions, without fingerprints
# The parts of a task's fingerprint, as named in messages.
FINGERPRINT_PARTS = {
    "task_file": "the task file",
    "spec": "the spec text",
    "tables": "the compiled and MDP tables",
    "train": "the training configuration",
}
# Keys of [train] that choose the runs of a plan rather than determine one run (a run's
# episodes are part of its own fingerprint).
_PLAN_KEYS = ("episodes", "seeds", "methods")


@dataclass(frozen=True)
class Job:
    """One training run of the sweep."""

    task_path: str
    task: str
    method: str
    seed: int
    episodes: int
    engine: str
    out_dir: str
    configuration: str = ""  # "": the task's [train] configuration
    overrides: str = ""  # task-file keys set from outside (--set): JSON [[KEY, VALUE], ...]

    def load(self) -> Task:
        """The job's task: its file with the job's overrides applied."""
        from ...rl.tasks.loading import load_task

        return load_task(self.task_path, self.override_list())

    def override_list(self) -> list[Override]:
        pairs = json.loads(self.overrides) if self.overrides else []
        return [Override(k, v, f"--set {k}={json.dumps(v)}") for k, v in pairs]

    @property
    def name(self) -> str:
        from ..run import run_dir_name

        return run_dir_name(self.task, self.method, self.seed, self.configuration)

    @property
    def run_dir(self) -> Path:
        return Path(self.out_dir) / "runs" / self.name

    def key(self) -> tuple[str, str, int, int, str, str, str]:
        """What identifies the run within a plan (the out folder aside)."""
        return (
            self.task,
            self.method,
            self.seed,
            self.episodes,
            self.engine,
            self.configuration,
            self.overrides,
        )


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _file_sha(path: Path | None) -> str:
    if path is None:
        return ""
    try:
        return _sha(read_input(path))
    except OSError:
        return ""


def task_fingerprint(task: Task) -> dict[str, str]:
    """SHA-256 digests of the parts of a task that determine its runs (FINGERPRINT_PARTS)."""
    h = hashlib.sha256()
    h.update(json.dumps(task.compiled.to_dict(), sort_keys=True).encode())
    mdp = task.mdp
    for table in (mdp.successors, mdp.probabilities, mdp.start, mdp.terminal, mdp.labels):
        h.update(str((table.dtype.str, table.shape)).encode())
        h.update(table.tobytes())
    shape = (mdp.label_names, mdp.label_kinds, mdp.action_names, task.horizon)
    h.update(repr((shape, task.metric, task.region_distance)).encode())
    train = [
        {k: v for k, v in train_fields(cfg).items() if k not in _PLAN_KEYS}
        for cfg in task.configurations
    ]
    return {
        "task_file": _file_sha(task.path),
        "spec": _file_sha(task.spec_path),
        "tables": h.hexdigest(),
        "train": _sha(json.dumps(train, sort_keys=True, default=repr).encode()),
    }


def job_fingerprint(job: Job, task: Mapping[str, str]) -> dict[str, Any]:
    """The fingerprint a finished run records in its ``run.json``."""
    from ..._version import __version__

    return {**task, "engine": job.engine, "sadsl": __version__, "episodes": job.episodes}


def check_scale(scale: object) -> float:
    """``episodes_scale`` must be a finite positive number (C091 otherwise)."""
    if isinstance(scale, bool) or not isinstance(scale, int | float):
        raise ArgumentValueError.single(
            "C091", f"episodes_scale must be a number, got {scale!r}", None, "e.g. 0.1"
        )
    if not math.isfinite(scale) or scale <= 0:
        raise ArgumentValueError.single(
            "C091",
            f"episodes_scale must be a finite positive number, got {scale!r}",
            None,
            "e.g. 0.1 for a tenth of every episode budget",
        )
    return float(scale)


def _portable(path: Path) -> str:
    """The task path relative to the working directory when it lies below it."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _scaled(episodes: int, scale: float) -> int:
    return max(1, round(episodes * scale))


def plan_jobs(
    tasks: Sequence[str] = PAPER_TASKS,
    *,
    methods: Sequence[str] | None = None,
    seeds: Sequence[int] | None = None,
    configurations: Sequence[str] | None = None,
    max_seeds: int | None = None,
    episodes_scale: float = 1.0,
    engine: str = "numba",
    out_dir: str | Path,
    overrides: Sequence[Override] = (),
) -> tuple[list[Job], dict[str, Task]]:
    """The runs of a sweep: every task x configuration (its ``[train]`` and each
    ``[configurations.NAME]``, or the requested ones it has) x (requested and applicable)
    method x seed (each task's first ``max_seeds`` seeds, when given).  ``overrides``
    (``--set``) change keys of every task file, validated as the file is."""
    from ...rl.tasks.loading import load_task

    scale = check_scale(episodes_scale)
    encoded = (
        json.dumps([[f"{o.section}.{o.key}", o.value] for o in overrides]) if overrides else ""
    )
    jobs: list[Job] = []
    loaded: dict[str, Task] = {}
    for ref in tasks:
        path = find_task(ref)
        task = load_task(path, tuple(overrides))
        loaded[task.name] = task
        wanted = [m for m in (methods or task.train.methods) if m in task.train.methods]
        for method in wanted:
            get_method(method)  # an unknown name is a TaskError naming the methods
        for name in configurations or ():
            if name in task.refused:  # asked for by name: say why it cannot run
                task.configured(name)
        for i, cfg in enumerate(task.configurations):
            if configurations is not None and cfg.name not in configurations:
                continue
            for method in wanted:
                if i and not _applies(method, task.configured(cfg.name)):
                    continue  # e.g. the tau-MDP has no bootstrapped time-out
                chosen = seeds if seeds is not None else task.train.seeds[:max_seeds]
                for seed in chosen:
                    jobs.append(
                        Job(
                            _portable(path),
                            task.name,
                            method,
                            int(seed),
                            _scaled(cfg.episodes_of(method), scale),
                            engine,
                            str(out_dir),
                            cfg.name if i else "",
                            encoded,
                        )
                    )
    return jobs, loaded


def _applies(method: str, task: Task) -> bool:
    """Whether ``method`` runs under the task's configuration (its own check)."""
    check = get_method(method).check
    if check is None:
        return True
    try:
        check(task)
    except NotApplicableError:
        return False
    return True


@dataclass
class Plan:
    """What ``sweep.json`` records: the runs, each task's fingerprint, the sessions so far."""

    jobs: list[Job]
    tasks: dict[str, dict[str, str]]
    sessions: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    version: str = dataclasses.field(default_factory=lambda: _version())

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": PLAN_FORMAT,
            "sadsl": self.version,
            "runs": [dataclasses.asdict(j) for j in self.jobs],
            "tasks": self.tasks,
            "sessions": self.sessions,
            "wall_seconds": round(sum(float(s["wall_seconds"]) for s in self.sessions), 3),
        }


def _version() -> str:
    from ..._version import __version__

    return __version__


def write_plan(out_dir: str | Path, plan: Plan) -> Path:
    """Write ``OUT/sweep.json`` atomically."""
    return atomic_write_text(
        Path(out_dir) / "sweep.json", json.dumps(plan.to_dict(), indent=2) + "\n"
    )


_SAFE = re.compile(r"[A-Za-z0-9_.-]{1,100}")


def _unreadable(path: Path, why: str) -> SweepError:
    return SweepError.single(
        "S001",
        f"cannot resume the sweep in {path.parent}: {path.name} {why}",
        None,
        f"start a sweep there with 'sadsl experiment --out {path.parent}' "
        "(or name the folder of an earlier sweep)",
    )


def read_plan(out_dir: str | Path) -> Plan:
    """The plan recorded in ``OUT/sweep.json`` (S001 if there is none or it is unreadable)."""
    path = Path(out_dir) / "sweep.json"
    if not path.is_file():
        raise _unreadable(path, "does not exist")
    try:
        data = json.loads(read_input(path, track=False).decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise _unreadable(path, f"cannot be read ({exc})") from None
    if not isinstance(data, dict) or data.get("format", LEGACY) not in (PLAN_FORMAT, LEGACY):
        raise _unreadable(path, f'is not a sweep plan (no "format": "{PLAN_FORMAT}")')
    if "format" not in data:  # written before plans had fingerprints: none to compare
        data = {**data, "tasks": {}, "sadsl": _version()}
    try:
        fields = {f.name for f in dataclasses.fields(Job)} - {"out_dir"}
        jobs = []
        for r in data["runs"]:
            optional = {"configuration", "overrides"}  # absent from older plans
            if not isinstance(r, dict) or set(r) - {"out_dir"} - optional != fields - optional:
                raise TypeError(r)
            strings = ("task_path", "task", "method", "engine")
            if not all(isinstance(r[k], str) for k in strings) or not all(
                isinstance(r.get(k, ""), str) for k in optional
            ):
                raise TypeError(r)
            if not all(type(r[k]) is int and r[k] >= 0 for k in ("seed", "episodes")):
                raise TypeError(r)
            if not all(  # parts of a run's folder name: never a path ("../../x")
                _SAFE.fullmatch(r[k]) and r[k] not in (".", "..") for k in ("task", "method")
            ) or not _SAFE.fullmatch(r.get("configuration") or "x"):
                raise ValueError(r)
            jobs.append(Job(**{**r, "out_dir": str(out_dir)}))
        tasks = {str(k): {str(p): str(d) for p, d in v.items()} for k, v in data["tasks"].items()}
        sessions = [dict(s) for s in data.get("sessions", [])]
        version = str(data["sadsl"])
    except (KeyError, TypeError, AttributeError, ValueError):
        raise _unreadable(path, "is damaged (its runs or tasks cannot be read)") from None
    if not jobs:
        raise _unreadable(path, "plans no runs")
    return Plan(jobs, tasks, sessions, version)
