"""Sweeps on Dask: a real loopback scheduler with two workers, a killed worker, Ctrl-C then
--resume, the job script of a batch system (golden file), and the missing extra."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from paths import ROOT

from sadsl.cli import main

pytest.importorskip("distributed")
pytest.importorskip("dask_jobqueue")

GOLDEN = ROOT / "tests" / "golden" / "cluster"
TINY = ["--methods", "sparse,symbolic", "--seeds", "0,100", "--episodes-scale", "0.02"]
TINY += ["--configurations", "exact"]
LOOPBACK = ["--host", "127.0.0.1", "--no-dashboard"]


def _curves(out: Path) -> dict[str, bytes]:
    return {p.parent.name: p.read_bytes() for p in sorted(out.glob("runs/*/curve.csv"))}


def _tables(out: Path) -> tuple[bytes, bytes]:
    return (out / "curves.csv").read_bytes(), (out / "pooled.csv").read_bytes()


def _worker(scheduler_file: Path) -> subprocess.Popen[bytes]:
    cmd = [sys.executable, "-m", "distributed.cli.dask_worker", *LOOPBACK, "--nthreads", "1"]
    cmd += ["--scheduler-file", str(scheduler_file)]
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED"] = "False"  # as docs/cluster.md says
    return subprocess.Popen(cmd, stderr=subprocess.DEVNULL, start_new_session=True, env=env)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, list[Any]]]:
    """A real scheduler and two workers on the loopback interface."""
    d = tmp_path_factory.mktemp("dask")
    file = d / "scheduler.json"
    cmd = [sys.executable, "-m", "distributed.cli.dask_scheduler", *LOOPBACK, "--port", "0"]
    sched = subprocess.Popen(
        [*cmd, "--scheduler-file", str(file)], stderr=subprocess.DEVNULL, start_new_session=True
    )
    workers = [_worker(file), _worker(file)]
    procs = [sched, *workers]
    try:
        deadline = time.monotonic() + 60
        while not file.is_file() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(timeout=30)


@pytest.fixture(scope="module")
def pool_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("pool")
    assert main(["experiment", "reach", *TINY, "--jobs", "2", "--no-plots", "--out", str(out)]) == 0
    return out


def test_a_scheduler_with_two_workers_gives_the_local_pools_bytes(
    scheduler: tuple[str, list[Any]],
    pool_sweep: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from distributed import Client

    address, _ = scheduler
    cache = str(tmp_path / "numba-cache")
    monkeypatch.setenv("NUMBA_CACHE_DIR", cache)
    args = ["experiment", "reach", *TINY, "--scheduler", address, "--no-plots"]
    assert main([*args, "--out", str(tmp_path / "out")]) == 0
    with Client(address, timeout="30s") as client:  # the driver's cache dir reached them
        seen = set(client.run(os.environ.get, "NUMBA_CACHE_DIR").values())
    assert cache in seen and seen <= {cache, None}  # None: a worker that ran no run
    tmp_path = tmp_path / "out"
    assert _curves(tmp_path) == _curves(pool_sweep)
    assert _tables(tmp_path) == _tables(pool_sweep)
    sessions = json.loads((tmp_path / "sweep.json").read_text())["sessions"]
    assert sessions[-1]["backend"] == f"the Dask scheduler at {address}"


def test_a_worker_killed_mid_sweep(
    scheduler: tuple[str, list[Any]], pool_sweep: Path, tmp_path: Path
) -> None:
    """One worker is killed while runs are in flight: the sweep completes, every run once,
    the numbers identical to an undisturbed sweep."""
    from sadsl.experiments.sweep.cluster import dask_backend
    from sadsl.experiments.sweep.driver import run_sweep
    from sadsl.experiments.sweep.plan import plan_jobs

    address, workers = scheduler
    jobs = plan_jobs(
        ["reach", "recurrence"], methods=["sparse", "symbolic"], seeds=[0, 100],
        episodes_scale=0.02, configurations=["exact"], out_dir=tmp_path,
    )[0]  # fmt: skip
    victim = workers[1]
    finished: list[str] = []

    def progress(done: int, total: int, last: str) -> None:
        if last:
            finished.append(last)
        if len(finished) == 1 and victim.poll() is None:
            os.killpg(victim.pid, signal.SIGKILL)  # the nanny and its worker
            victim.wait(timeout=30)

    backend = dask_backend(scheduler=address)
    try:
        run_sweep(jobs, backend=backend, progress=progress)
    finally:
        backend.close()
    assert victim.returncode is not None
    assert sorted(finished) == sorted(j.name for j in jobs)  # each run once
    curves = _curves(tmp_path)
    assert set(curves) == {j.name for j in jobs}
    reach = {k: v for k, v in curves.items() if k.startswith("reach__")}
    assert reach == _curves(pool_sweep)


def test_ctrl_c_then_resume_on_a_local_cluster(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "sadsl", "experiment", "reach", "--episodes-scale", "0.2"]
    cmd += ["--methods", "sparse,symbolic", "--cluster", "local", "--jobs", "2", "--no-plots"]
    cmd += ["--seeds", "0,100,200,300,400", "--configurations", "exact"]
    proc = subprocess.Popen(
        [*cmd, "--out", str(out)], cwd=ROOT, stderr=subprocess.PIPE, start_new_session=True
    )
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not list(out.glob("runs/*/run.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()
    assert "--resume" in err.decode()
    kept = len(list(out.glob("runs/*/run.json")))
    assert 1 <= kept < 10
    resume = [sys.executable, "-m", "sadsl", "experiment", "--resume", "--out", str(out)]
    resume += ["--cluster", "local", "--jobs", "2", "--no-plots"]
    done = subprocess.run(resume, cwd=ROOT, capture_output=True, timeout=300)
    assert done.returncode == 0, done.stderr.decode()
    assert f"skipped {kept} finished run(s)".encode() in done.stderr
    assert len(list(out.glob("runs/*/run.json"))) == 10
    plan = json.loads((out / "sweep.json").read_text())
    assert [s["interrupted"] for s in plan["sessions"]] == [True, False]


def test_the_slurm_job_script(capsys: pytest.CaptureFixture[str]) -> None:
    config = GOLDEN / "slurm.toml"
    args = ["experiment", "--cluster", "slurm", "--cluster-config", str(config), "--dry-run"]
    assert main(args) == 0
    captured = capsys.readouterr()
    assert captured.out == (GOLDEN / "slurm.sh").read_text()
    assert "up to 8 such job(s)" in captured.err


@pytest.mark.parametrize(("kind", "marker"), [("pbs", "#PBS"), ("sge", "#$"), ("lsf", "#BSUB")])
def test_other_batch_systems_print_their_scripts(
    kind: str, marker: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    config = tmp_path / "c.toml"
    config.write_text("[cluster]\ncores = 2\nmemory = '4GB'\nwalltime = '00:30:00'\n")
    args = ["experiment", "--cluster", kind, "--cluster-config", str(config), "--dry-run"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert marker in out and "distributed.cli.dask_worker tcp://SCHEDULER:8786" in out


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("cores = 4\n", "no [cluster] table"),
        ("[cluster]\nmemory = '8GB'\n", "[cluster] cores is missing"),
        ("[cluster]\ncores = 4\nmemory = '8GB'\nwaltime = '1:00:00'\n", "did you mean 'walltime'"),
        ("[cluster]\ncores = 4\nmemory = '8GB'\nmax_jobs = 0\n", "max_jobs must be"),
        ("[cluster\n", "not a valid TOML file"),
    ],
)
def test_bad_cluster_configs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, message: str
) -> None:
    config = tmp_path / "c.toml"
    config.write_text(text)
    args = ["experiment", "--cluster", "slurm", "--cluster-config", str(config), "--dry-run"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "[S011]" in err and str(config) in err


def test_flags_that_do_not_go_together(tmp_path: Path) -> None:
    out = ["--out", str(tmp_path)]
    assert main(["experiment", "--cluster", "slurm", *out]) == 2
    assert main(["experiment", "--cluster", "local", "--scheduler", "tcp://x:1", *out]) == 2
    assert main(["experiment", "--cluster", "local", "--dry-run", *out]) == 2
    assert main(["experiment", "--cluster-config", "c.toml", *out]) == 2


@pytest.mark.parametrize("flags", [["--cluster", "local"], ["--scheduler", "tcp://127.0.0.1:9"]])
def test_without_the_extra_one_line_names_it(tmp_path: Path, flags: list[str]) -> None:
    code = (
        "import sys; sys.modules['distributed'] = sys.modules['dask_jobqueue'] = None; "
        "from sadsl.cli import main; sys.exit(main(sys.argv[1:]))"
    )
    args = ["experiment", "reach", *TINY, *flags, "--out", str(tmp_path / "o")]
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, cwd=ROOT)
    assert done.returncode == 3
    lines = done.stderr.decode().splitlines()
    what = "--cluster local" if flags[0] == "--cluster" else "--scheduler"
    assert [line for line in lines if not line.startswith("sadsl experiment:")] == [
        f"error: {what} needs the 'cluster' extra (dask[distributed], dask-jobqueue): "
        "pip install 'sadsl[cluster]' [S010]"
    ]


def test_an_unreachable_scheduler() -> None:
    from sadsl.errors import SweepError
    from sadsl.experiments.sweep.cluster import dask_backend

    with pytest.raises(
        SweepError, match=r"cannot connect to the Dask scheduler at tcp://127\.0\.0\.1:9"
    ):
        dask_backend(scheduler="tcp://127.0.0.1:9", connect_timeout=1.0)
