"""The sweep driver: the executor seam, honest resume, complete-or-absent runs, retries."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
from paths import ROOT

from sadsl.cli import main
from sadsl.errors import (
    ArgumentValueError,
    Diagnostic,
    OutputError,
    SadslError,
    SpecError,
    SweepError,
    TaskError,
)
from sadsl.experiments.sweep.driver import run_sweep
from sadsl.experiments.sweep.executors import ExecutorBackend
from sadsl.experiments.sweep.plan import Job, plan_jobs, read_plan

TINY = ["--methods", "sparse,symbolic", "--seeds", "0,100", "--episodes-scale", "0.02"]
TINY += ["--configurations", "exact"]


def _tiny(out: Path, tasks: tuple[str, ...] = ("reach",)) -> list[Job]:
    return plan_jobs(
        list(tasks), methods=["sparse", "symbolic"], seeds=[0, 100], episodes_scale=0.02,
        configurations=["exact"], out_dir=out,
    )[0]  # fmt: skip


def _threads(n: int = 2) -> ExecutorBackend:
    return ExecutorBackend(ThreadPoolExecutor(n), "threads")


def _curves(out: Path) -> dict[str, bytes]:
    return {p.parent.name: p.read_bytes() for p in sorted(out.glob("runs/*/curve.csv"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The tiny sweep on the default local process pool, with its report."""
    out = tmp_path_factory.mktemp("pool")
    assert main(["experiment", "reach", *TINY, "--jobs", "2", "--no-plots", "--out", str(out)]) == 0
    return out


def test_any_executor_gives_the_local_pools_bytes(reference: Path, tmp_path: Path) -> None:
    result = run_sweep(_tiny(tmp_path), backend=_threads())
    assert len(result.jobs) == 4 and not result.skipped
    assert _curves(tmp_path) == _curves(reference)
    runs = {p.parent.name for p in tmp_path.glob("runs/*/run.json")}
    assert runs == {j.name for j in result.jobs}
    assert not list((tmp_path / "runs").glob(".*"))  # no temporary folders left


def test_the_plan_is_written_before_the_first_run(tmp_path: Path) -> None:
    seen: list[bool] = []

    class Watching(ThreadPoolExecutor):
        def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
            seen.append((tmp_path / "sweep.json").is_file())
            return super().submit(fn, *args, **kwargs)

    run_sweep(_tiny(tmp_path), backend=ExecutorBackend(Watching(1)))
    assert seen == [True] * 4
    plan = read_plan(tmp_path)
    assert [j.name for j in plan.jobs] == [j.name for j in _tiny(tmp_path)]
    assert set(plan.tasks["reach"]) == {"task_file", "spec", "tables", "train"}
    assert len(plan.sessions) == 1 and not plan.sessions[0]["interrupted"]


class _Lost(Exception):
    """Stands for a lost worker (Dask's KilledWorker, a broken pool)."""


class _Flaky(ThreadPoolExecutor):
    """Loses the worker of the named runs the first ``times`` times they are submitted."""

    def __init__(self, losses: dict[str, int]) -> None:
        super().__init__(2)
        self.losses = dict(losses)
        self.submitted: list[str] = []

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        job = args[0]
        self.submitted.append(job.name)
        if self.losses.get(job.name, 0) > 0:
            self.losses[job.name] -= 1
            f: Future[Any] = Future()
            f.set_exception(_Lost(job.name))
            return f
        return super().submit(fn, *args, **kwargs)


def test_a_lost_worker_is_retried_and_the_run_written_once(reference: Path, tmp_path: Path) -> None:
    flaky = _Flaky({"reach__sparse__100": 2})
    run_sweep(_tiny(tmp_path), backend=ExecutorBackend(flaky, lost=(_Lost,)), retries=2)
    assert flaky.submitted.count("reach__sparse__100") == 3
    assert _curves(tmp_path) == _curves(reference)


def test_retries_run_out_the_others_are_kept_and_resume_finishes(
    reference: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    flaky = _Flaky({"reach__symbolic__0": 9})
    with pytest.raises(SweepError) as info:
        run_sweep(_tiny(tmp_path), backend=ExecutorBackend(flaky, lost=(_Lost,)), retries=1)
    d = info.value.diagnostics[0]
    assert d.code == "S004" and "reach__symbolic__0" in d.message and "2 times" in d.message
    assert "--resume" in (d.hint or "")
    assert len(_curves(tmp_path)) == 3
    args = ["experiment", "--resume", "--out", str(tmp_path), "--jobs", "1", "--no-plots"]
    assert main(args) == 0
    assert "skipped 3 finished run(s)" in capsys.readouterr().err
    assert _curves(tmp_path) == _curves(reference)
    assert (tmp_path / "curves.csv").read_bytes() == (reference / "curves.csv").read_bytes()
    assert (tmp_path / "pooled.csv").read_bytes() == (reference / "pooled.csv").read_bytes()


def test_an_error_of_a_run_stops_the_sweep(tmp_path: Path) -> None:
    class Failing(ThreadPoolExecutor):
        def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
            f: Future[Any] = Future()
            f.set_exception(TaskError.single("T005", "boom"))
            return f

    with pytest.raises(TaskError, match="boom"):
        run_sweep(_tiny(tmp_path), backend=ExecutorBackend(Failing(1), lost=(_Lost,)))
    assert not list(tmp_path.glob("runs/*"))
    assert len(read_plan(tmp_path).sessions) == 1


def _copy_sweep(reference: Path, tmp_path: Path) -> Path:
    out = tmp_path / "sweep"
    shutil.copytree(reference, out)
    return out


def test_resume_without_a_plan_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["experiment", "--resume", "--out", str(tmp_path), "--no-plots"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"cannot resume the sweep in {tmp_path}: sweep.json does not exist [S001]" in err
    assert f"'sadsl experiment --out {tmp_path}'" in err
    for text in ("[1,2]", "{", "", '{"format": "sadsl-sweep/1", "runs": [{"task": 1}]}'):
        (tmp_path / "sweep.json").write_text(text)
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "[S001]" in err and "Traceback" not in err
    assert not (tmp_path / "runs").exists()  # nothing was started


def test_resume_refuses_an_edited_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("reach.toml", "reach.sa"):
        shutil.copy(ROOT / "specs" / name, tmp_path / name)
    out = tmp_path / "out"
    args = ["experiment", str(tmp_path / "reach.toml"), *TINY, "--jobs", "1", "--no-plots"]
    args += ["--out", str(out)]
    assert main(args) == 0
    spec = tmp_path / "reach.sa"
    text = spec.read_text()
    spec.write_text(text + "\n# a comment\n")
    capsys.readouterr()
    assert main(["experiment", "--resume", "--out", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "[S002]" in err and "task reach" in err and "the spec text changed" in err
    assert "tables" not in err  # a comment changes the text, not the tables
    assert main([*args, "--resume"]) == 2  # the same plan, given again
    capsys.readouterr()
    edited = text.replace("x >= 4", "x >= 3", 1)
    assert edited != text
    spec.write_text(edited)
    assert main(["experiment", "--resume", "--out", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "the spec text, the compiled and MDP tables changed" in err
    assert len(_curves(out)) == 4  # the old runs are kept, not reported as finished


def test_a_new_sweep_refuses_a_used_folder(reference: Path, tmp_path: Path) -> None:
    out = _copy_sweep(reference, tmp_path)
    with pytest.raises(SweepError, match=r"already holds another sweep") as info:
        run_sweep(_tiny(out)[:3], backend=_threads())
    assert info.value.diagnostics[0].code == "S003"
    again = run_sweep(_tiny(out), backend=_threads())  # the same plan: started over
    assert not again.skipped and _curves(out) == _curves(reference)
    (out / "sweep.json").unlink()
    other = plan_jobs(
        ["recurrence"], seeds=[0], episodes_scale=0.01, configurations=["exact"], out_dir=out
    )[0]
    with pytest.raises(SweepError, match=r"holds 4 run\(s\) that are not part of this sweep"):
        run_sweep(other, backend=_threads())


def test_resume_refuses_runs_outside_the_plan(reference: Path, tmp_path: Path) -> None:
    out = _copy_sweep(reference, tmp_path)
    shutil.copytree(out / "runs" / "reach__sparse__0", out / "runs" / "branching__sparse__0")
    with pytest.raises(SweepError, match=r"branching__sparse__0") as info:
        run_sweep(read_plan(out).jobs, resume=True, backend=_threads())
    assert info.value.diagnostics[0].code == "S003"


@pytest.mark.parametrize(
    "damage",
    [
        ("run.json", "[]"),
        ("run.json", ""),
        ("run.json", "{not json"),
        ("curve.csv", ""),
        ("curve.csv", "garbage\n1,2\n"),
        ("curve.csv", None),
    ],
)
def test_a_damaged_run_is_unfinished(
    reference: Path, tmp_path: Path, damage: tuple[str, str | None]
) -> None:
    out = _copy_sweep(reference, tmp_path)
    target = out / "runs" / "reach__symbolic__100" / damage[0]
    if damage[1] is None:
        target.unlink()
    else:
        target.write_text(damage[1])
    result = run_sweep(read_plan(out).jobs, resume=True, backend=_threads())
    assert [j.name for j in result.redone] == ["reach__symbolic__100"]
    assert len(result.skipped) == 3
    assert _curves(out) == _curves(reference)


def test_a_run_of_another_configuration_is_run_again(reference: Path, tmp_path: Path) -> None:
    out = _copy_sweep(reference, tmp_path)
    run_json = out / "runs" / "reach__sparse__0" / "run.json"
    data = json.loads(run_json.read_text())
    data["fingerprint"]["tables"] = "0" * 64
    run_json.write_text(json.dumps(data))
    result = run_sweep(read_plan(out).jobs, resume=True, backend=_threads())
    assert [j.name for j in result.redone] == ["reach__sparse__0"]
    assert json.loads(run_json.read_text())["fingerprint"]["tables"] != "0" * 64


def test_the_report_holds_exactly_the_planned_runs(reference: Path) -> None:
    import csv

    with open(reference / "curves.csv", newline="") as fh:
        names = {f"{r['task']}__{r['method']}__{r['seed']}" for r in csv.DictReader(fh)}
    assert names == {j.name for j in read_plan(reference).jobs}


@pytest.mark.parametrize("scale", ["nan", "inf", "-inf", "0", "-1"])
def test_bad_episode_scales_are_usage_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], scale: str
) -> None:
    assert main(["experiment", "reach", f"--episodes-scale={scale}", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--episodes-scale must be a finite positive number" in err and "Traceback" not in err
    assert not tmp_path.joinpath("sweep.json").exists()
    with pytest.raises(ArgumentValueError, match="finite positive"):
        plan_jobs(["reach"], episodes_scale=float(scale), out_dir=tmp_path)


@pytest.mark.parametrize(
    "error",
    [
        TaskError.single("T005", "bad value", None, "fix it"),
        SpecError([Diagnostic("error", "E101", "x", None, None, ("a note",))]),
        SweepError.single("S004", "lost"),
        OutputError([Diagnostic("error", "O003", "full")], path="/x", errno=28),
        ArgumentValueError.single("C091", "bad"),
    ],
)
def test_errors_survive_a_process_boundary(error: SadslError) -> None:
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error)
    assert again.diagnostics == error.diagnostics and str(again) == str(error)


def test_an_invalid_task_under_resume_is_a_clean_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("reach.toml", "reach.sa"):
        shutil.copy(ROOT / "specs" / name, tmp_path / name)
    out = tmp_path / "out"
    task = tmp_path / "reach.toml"
    assert (
        main(["experiment", str(task), *TINY, "--jobs", "1", "--no-plots", "--out", str(out)]) == 0
    )
    task.write_text(task.read_text().replace("horizon", "horizn", 1))
    capsys.readouterr()
    assert main(["experiment", "--resume", "--out", str(out), "--no-plots"]) == 1
    err = capsys.readouterr().err
    assert "[T00" in err and "Traceback" not in err and "BrokenProcessPool" not in err


def test_a_killed_pool_worker_is_replaced(reference: Path, tmp_path: Path) -> None:
    """The local pool: a worker killed mid-run breaks the pool; it is restarted and the
    runs in flight are run again, each written once, with the same numbers."""
    from sadsl.experiments.sweep.executors import LocalPool

    class Killing(LocalPool):
        killed = False

        def heartbeats(self) -> list[tuple[str, int]]:
            beats = super().heartbeats()
            if beats and not self.killed and self._pids:
                self.killed = True
                os.kill(sorted(self._pids)[0], signal.SIGKILL)
            return beats

    pool = Killing(2)
    run_sweep(_tiny(tmp_path), backend=pool, retries=3)
    pool.close()
    assert pool.killed
    assert _curves(tmp_path) == _curves(reference)


def test_ctrl_c_writes_no_half_runs(tmp_path: Path) -> None:
    """Interrupted at any moment, every run folder is complete: the CLI's own test of
    Ctrl-C (test_experiment.py) and this check of every folder left behind."""
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "sadsl", "experiment", "reach", "--episodes-scale", "0.2"]
    cmd += ["--methods", "sparse,symbolic", "--jobs", "2", "--no-plots", "--out", str(out)]
    cmd += ["--seeds", "0,100,200,300,400", "--configurations", "exact"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(out.glob("runs/*/run.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()
    assert read_plan(out).sessions[-1]["interrupted"]
    for d in (out / "runs").iterdir():
        assert not d.name.startswith("."), d
        assert {p.name for p in d.iterdir()} == {"curve.csv", "run.json"}
    assert not list(out.glob(".*tmp"))


def test_resume_refuses_another_sadsl_version(reference: Path, tmp_path: Path) -> None:
    out = _copy_sweep(reference, tmp_path)
    data = json.loads((out / "sweep.json").read_text())
    data["sadsl"] = "0.0.1"
    (out / "sweep.json").write_text(json.dumps(data))
    with pytest.raises(SweepError) as info:
        run_sweep(read_plan(out).jobs, resume=True, backend=_threads())
    d = info.value.diagnostics[0]
    assert d.code == "S002" and any("the sadsl version: 0.0.1 recorded" in n for n in d.notes)


def test_a_plan_of_an_earlier_sadsl(reference: Path, tmp_path: Path) -> None:
    """A sweep.json without fingerprints (written by an earlier sadsl) is read; its runs,
    whose run.json has no fingerprint either, are not taken as finished."""
    out = _copy_sweep(reference, tmp_path)
    data = json.loads((out / "sweep.json").read_text())
    legacy = {"runs": data["runs"], "sessions": data["sessions"], "wall_seconds": 1.0}
    (out / "sweep.json").write_text(json.dumps(legacy))
    for run_json in out.glob("runs/*/run.json"):
        record = json.loads(run_json.read_text())
        del record["fingerprint"]
        run_json.write_text(json.dumps(record))
    assert read_plan(out).tasks == {}
    result = run_sweep(read_plan(out).jobs, resume=True, backend=_threads())
    assert len(result.redone) == 4 and not result.skipped
    assert _curves(out) == _curves(reference)
    assert read_plan(out).tasks["reach"]  # the plan now records the fingerprints


def test_protocol_and_fingerprint_show_each_method_constant_as_a_key() -> None:
    """A method's constants (Lavaei's kappa, the tau-MDP's beta) are keys of their own in
    a run's protocol and in the sweep's fingerprint, as before the methods declared them:
    a sweep started before that change still resumes (same digest)."""
    import dataclasses

    import sadsl
    from sadsl.experiments.run import protocol, train_fields

    task = sadsl.load_task(ROOT / "specs" / "reach.toml")
    cfg = dataclasses.replace(task.train, constants=(("beta", 7.0), ("kappa", 0.25)))
    fields = train_fields(cfg)
    assert "constants" not in fields
    assert (fields["kappa"], fields["beta"]) == (0.25, 7.0)
    shown = protocol(cfg, 10)
    assert (shown["kappa"], shown["beta"], shown["episodes"]) == (0.25, 7.0, 10)
    assert "constants" not in shown
