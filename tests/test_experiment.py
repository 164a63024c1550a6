"""``sadsl experiment``: the quick mode end to end, reproducibility, resume, interruption."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from paths import ROOT

from sadsl.cli import main
from sadsl.experiments.run import CURVE_COLUMNS
from sadsl.experiments.sweep.plan import plan_jobs

TASKS = ["reach", "recurrence", "sequential", "branching"]


def _read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def quick_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("quick")
    code = main(["experiment", "--quick", "--out", str(out), "--jobs", "2"])
    assert code == 0
    return out


def test_quick_mode_writes_every_output(quick_sweep: Path) -> None:
    out = quick_sweep
    jobs, _ = plan_jobs(TASKS, episodes_scale=0.1, max_seeds=5, out_dir=out)
    assert {j.configuration for j in jobs} == {"", "paper", "authors", "exact-counterfactual"}
    assert len({j.seed for j in jobs}) == 5
    assert {j.task for j in jobs} == set(TASKS)
    for job in jobs:
        run_dir = out / "runs" / job.name
        rows = _read_csv(run_dir / "curve.csv")
        assert list(rows[0]) == list(CURVE_COLUMNS)
        assert int(rows[-1]["episode"]) == job.episodes
        summary = json.loads((run_dir / "run.json").read_text())
        assert summary["method"] == job.method and summary["seed"] == job.seed
        assert 0.0 <= float(rows[-1]["exact_acceptance"]) <= 1.0
    combined = _read_csv(out / "curves.csv")
    assert {(r["task"], r["method"]) for r in combined} == {(j.task, j.method) for j in jobs}
    pooled = _read_csv(out / "pooled.csv")
    assert {"wilson_lo", "wilson_hi", "exact_mean"} <= set(pooled[0])
    summary_md = (out / "summary.md").read_text()
    for job in jobs:
        assert f"## {job.task}" in summary_md
        assert f"| {job.method} | " in summary_md
    for task in TASKS:
        png = (out / f"{task}.png").read_bytes()
        assert png.startswith(b"\x89PNG\r\n\x1a\n")
        svg = (out / f"{task}.svg").read_text()
        assert "<svg" in svg and "</svg>" in svg
    for task in TASKS:
        for kind in ("sampled", "profile"):
            assert (out / f"{task}_{kind}.png").read_bytes().startswith(b"\x89PNG")
            assert "</svg>" in (out / f"{task}_{kind}.svg").read_text()
    pytest.importorskip("matplotlib")
    from matplotlib.image import imread

    assert imread(str(out / "reach.png")).shape[1] == 680  # one column (3.4 in) at 200 dpi
    pytest.importorskip("scipy")
    doc = json.loads((out / "summary.json").read_text())
    assert doc["format"] == "sadsl-summary/2"
    assert {c["task"] for c in doc["claims"]} == set(TASKS)
    assert all(c["verdict"] in ("holds", "fails", "inconclusive", "not run") for c in doc["claims"])
    names = {"exact", "paper", "authors", "exact-counterfactual"}
    assert {g["configuration"] for g in doc["groups"]} == names
    assert {c["configuration"] for c in doc["claims"]} == names
    header = (
        "| task | claim (source) | comparison | exact | paper | authors | exact-counterfactual |"
    )
    assert header in summary_md


def test_taumdp_only_where_it_applies(quick_sweep: Path) -> None:
    names = {p.name for p in (quick_sweep / "runs").iterdir()}
    assert any(n.startswith("reach__taumdp__") for n in names)
    assert any(n.startswith("recurrence__taumdp__") for n in names)
    assert not any(n.startswith(("sequential__taumdp", "branching__taumdp")) for n in names)


def test_rerunning_reproduces_the_csvs_exactly(tmp_path: Path, quick_sweep: Path) -> None:
    assert (
        main(
            ["experiment", "reach", "--quick", "--out", str(tmp_path), "--jobs", "2", "--no-plots"]
        )
        == 0
    )
    for run_dir in sorted((tmp_path / "runs").iterdir()):
        again = run_dir / "curve.csv"
        first = quick_sweep / "runs" / run_dir.name / "curve.csv"
        assert again.read_bytes() == first.read_bytes(), run_dir.name


def test_resume_skips_finished_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [
        "experiment",
        "reach",
        "--quick",
        "--configurations",
        "exact",
        "--methods",
        "symbolic",
        "--out",
        str(tmp_path),
        "--jobs",
        "1",
        "--no-plots",
    ]
    assert main(args) == 0
    victim = tmp_path / "runs" / "reach__symbolic__100"
    for f in victim.iterdir():
        f.unlink()
    victim.rmdir()
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    assert "skipped 4 finished run(s)" in capsys.readouterr().err
    assert (victim / "run.json").is_file()


def test_resume_refuses_another_budget(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [
        "experiment",
        "reach",
        "--configurations",
        "exact",
        "--methods",
        "symbolic",
        "--seeds",
        "0",
        "--out",
        str(tmp_path),
        "--jobs",
        "1",
        "--no-plots",
    ]
    assert main([*args, "--quick"]) == 0
    capsys.readouterr()
    # The full budget is another plan: the quick run must not pass for it, nor be replaced.
    assert main([*args, "--resume"]) == 2
    err = capsys.readouterr().err
    assert "[S002]" in err
    assert "episodes of 1 run(s) (reach__symbolic__0: 50 recorded, 500 now)" in err
    summary = json.loads((tmp_path / "runs" / "reach__symbolic__0" / "run.json").read_text())
    assert summary["episodes"] == 50


def test_bad_flags_are_usage_errors(tmp_path: Path) -> None:
    out = ["--out", str(tmp_path)]
    assert main(["experiment", "reach", "--jobs", "0", *out]) == 2
    assert main(["experiment", "reach", "--quick", "--episodes-scale", "0.5", *out]) == 2
    assert main(["experiment", "reach", "--seeds", "-1", *out]) == 2
    assert main(["experiment", "nosuchtask", *out]) == 2
    assert main(["train", "reach", "--seed", "-1", "--out", str(tmp_path)]) == 2


def test_ctrl_c_keeps_finished_runs_and_resume_completes(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    cmd = [
        sys.executable,
        "-m",
        "sadsl",
        "experiment",
        "recurrence",
        "--episodes-scale",
        "0.3",
        "--methods",
        "sparse,symbolic,lavaei",
        "--configurations",
        "exact",
        "--seeds",
        "0,100,200,300,400",
        "--jobs",
        "1",
        "--no-plots",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if len(list(out.glob("runs/*/run.json"))) >= 2:
            break
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()
    finished = list(out.glob("runs/*/run.json"))
    assert 2 <= len(finished) < 15
    for run_json in finished:
        rows = _read_csv(run_json.parent / "curve.csv")
        assert int(rows[-1]["episode"]) == json.loads(run_json.read_text())["episodes"]
    assert "--resume" in err.decode()
    # The printed command alone continues exactly the recorded sweep (OUT/sweep.json).
    resume = [
        sys.executable,
        "-m",
        "sadsl",
        "experiment",
        "--resume",
        "--out",
        str(out),
        "--jobs",
        "1",
        "--no-plots",
    ]
    done = subprocess.run(resume, cwd=ROOT, capture_output=True, timeout=300)
    assert done.returncode == 0, done.stderr.decode()
    assert f"skipped {len(finished)} finished run(s)".encode() in done.stderr
    assert len(list(out.glob("runs/*/run.json"))) == 15


def test_work_counts_training_rollout_and_exact_steps() -> None:
    from sadsl.experiments.sweep.work import run_work

    w = run_work(
        episodes=40, every=5, episode_steps=25, horizon=25, rollouts=100, product_states=612
    )
    assert w.points == [1, 6, 11, 16, 21, 26, 31, 36, 40]
    per_checkpoint = 100 * 25 + 612 * 25
    assert w.total == 40 * 25 + 9 * per_checkpoint
    assert w.done(0) == 0
    assert w.done(1) == 25 + per_checkpoint  # episode 1 is a checkpoint
    assert w.done(5) == 5 * 25 + per_checkpoint
    assert w.done(6) == 6 * 25 + 2 * per_checkpoint
    assert w.done(10**6) == w.total
    assert all(w.done(e) < w.done(e + 1) for e in range(40))


def test_sweep_progress_is_work_weighted(tmp_path: Path) -> None:
    """A sweep's progress counts work: the big sequential run dwarfs a reach run that has
    almost as many episodes (by episode count it would be a third of the sweep)."""
    from sadsl.experiments.sweep.driver import plan_work
    from sadsl.experiments.sweep.plan import plan_jobs

    jobs, _ = plan_jobs(["reach", "sequential"], methods=["sparse"], seeds=[0], out_dir=tmp_path)
    work = plan_work(jobs)
    reach, seq = work["reach__sparse__0"], work["sequential__sparse__0"]
    assert seq.total > 30 * reach.total  # sequential's exact checkpoints: every 100 episodes
    assert seq.eval_steps == 100 * 250 + 2500 * 250


def test_progress_lines_show_the_time_left() -> None:
    import io

    from sadsl.experiments.progress import Progress, count, duration

    out = io.StringIO()
    bar = Progress(1, "sweep", unit="steps", parts=4, stream=out)
    bar.update(0, total=2_000_000)
    bar.update(500_000)
    bar.update(1_999_999)
    bar.update(2_000_000)
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("sweep: 500.0k/2.0M steps (25%) ") and "left" in lines[0]
    assert lines[-1].startswith("sweep: 2.0M/2.0M steps (100%) ") and "left" not in lines[-1]
    assert len(lines) == 3  # one line per quarter (the 75% line came with 1,999,999)
    assert [count(v) for v in (950, 12_500, 3_400_000, 1.2e9)] == ["950", "12.5k", "3.4M", "1.2G"]
    assert [duration(v) for v in (42, 185, 3720)] == ["42s", "3m05s", "1h02m"]


def test_set_overrides_every_task_of_the_sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 18: --set on experiment, validated like the file, recorded in the plan."""
    args = ["experiment", "reach", "--methods", "symbolic", "--seeds", "0",
            "--configurations", "exact", "--jobs", "1", "--no-plots"]  # fmt: skip
    plain, slippy = tmp_path / "plain", tmp_path / "slippy"
    assert main([*args, "--set", "train.episodes=20", "--out", str(plain)]) == 0
    assert main([*args, "--set", "train.episodes=20", "--set", "env.slip=0.3",
                 "--out", str(slippy)]) == 0  # fmt: skip
    runs = [json.loads((d / "runs" / "reach__symbolic__0" / "run.json").read_text())
            for d in (plain, slippy)]  # fmt: skip
    assert runs[0]["episodes"] == runs[1]["episodes"] == 20
    curves = [
        (d / "runs" / "reach__symbolic__0" / "curve.csv").read_bytes() for d in (plain, slippy)
    ]
    assert curves[0] != curves[1]  # the slip reached the workers
    assert "env.slip" in json.dumps(runs[1]) and "env.slip" not in json.dumps(runs[0])
    plan = json.loads((slippy / "sweep.json").read_text())
    assert json.loads(plan["runs"][0]["overrides"]) == [["train.episodes", 20], ["env.slip", 0.3]]
    capsys.readouterr()
    # resuming with other overrides is another plan: refused, the runs are kept
    again = [*args, "--set", "train.episodes=20", "--set", "env.slip=0.1", "--out", str(slippy)]
    assert main([*again, "--resume"]) != 0
    assert (slippy / "runs" / "reach__symbolic__0" / "run.json").is_file()
    capsys.readouterr()
    assert main([*args, "--set", "env.slip=5", "--out", str(tmp_path / "bad")]) == 1
    err = capsys.readouterr().err
    assert "--set env.slip=5" in err and "[T005]" in err
    assert main([*args, "--set", "env.slip=0.2", "--set", "env.slip=0.3"]) == 2


def test_report_holds_exactly_the_planned_runs(tmp_path: Path) -> None:
    """Issue 19: the report reads the runs of the recorded plan only, and a damaged run
    folder is left out with a note instead of a traceback."""
    import shutil

    from sadsl.experiments.analysis.aggregate import load_runs

    out = tmp_path / "sweep"
    args = ["experiment", "reach", "--methods", "symbolic,sparse", "--seeds", "0",
            "--configurations", "exact", "--set", "train.episodes=6", "--jobs", "1",
            "--no-plots", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    runs = out / "runs"
    assert len(load_runs(out)) == 2
    shutil.copytree(runs / "reach__symbolic__0", runs / "other__symbolic__0")  # not planned
    (runs / "reach__sparse__0" / "run.json").write_text("[]")  # damaged
    notes: list[str] = []
    kept = load_runs(out, notes.append)
    assert [(r.task, r.method) for r in kept] == [("reach", "symbolic")]
    assert any("outside the plan" in n and "other__symbolic__0" in n for n in notes)
    assert any("damaged" in n and "reach__sparse__0" in n for n in notes)
    (out / "sweep.json").unlink()  # without a plan: every readable folder
    assert len(load_runs(out)) == 2
