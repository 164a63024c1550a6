"""Per-stage times, this checkout against another commit, side by side (issue 24).

    python benchmarks/bench_stages.py REV [--rounds N] [--episodes N] [--sweep quick|full]

For one run of each task in each of its configurations (symbolic, and the tau-MDP where
it applies), the stages of a run: training, exact evaluation, sampled rollouts and the
run's wall time; then the report's I/O (reading every ``curve.csv`` of a sweep-sized set
of runs, writing ``curves.csv`` and ``pooled.csv``); with ``--sweep``, the wall time of
``sadsl experiment`` (``--quick`` or the full default) in both.  REV is checked out into a
temporary git worktree and measured in turn with this checkout (A B A B ...), so a drift
of a shared machine's speed hits both alike; each figure is the median of ``--rounds``,
the previous one beside the new one, with their ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
TASKS = ("reach", "recurrence", "sequential", "branching")

RUN = r"""
import json, sys, time
import sadsl
from sadsl.errors import NotApplicableError
from sadsl.experiments.run import train
task, config, method, episodes = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
t = sadsl.load_task(f"specs/{task}.toml")
t = t.configured(config) if config in {c.name for c in t.configurations} else None
if t is None:
    print(json.dumps(None)); raise SystemExit
try:
    train(t, method, 0, episodes=5)  # warm-up: numba's caches, imports
except NotApplicableError:
    print(json.dumps(None)); raise SystemExit
n = t.train.episodes_of(method) if episodes <= 0 else episodes
t0 = time.perf_counter()
r = train(t, method, 0, episodes=n)
print(json.dumps({"run": time.perf_counter() - t0, "train": r.train_seconds,
                  "exact": r.exact_seconds, "sampled": r.sampled_seconds,
                  "reused": r.exact_reused, "checkpoints": len(r.curve["episode"])}))
"""

IO = r"""
import json, sys, tempfile, time
from pathlib import Path
import numpy as np
from sadsl.experiments.analysis.aggregate import build_report
from sadsl.experiments.analysis.tables import write_tables
from sadsl.experiments.run import RunRecord, run_dir_name, write_run
out = Path(sys.argv[1])
if not (out / "runs").is_dir():  # a sweep-sized set of runs: 1,440 curves of 1,001 points
    rng = np.random.default_rng(0)
    for task in ("reach", "recurrence", "sequential", "branching"):
        for config in ("exact", "paper", "authors", "extra"):
            for method in ("symbolic", "sparse", "lavaei"):
                for seed in range(0, 3000, 100):
                    pts = list(range(1, 10001, 10)) + [10000]
                    ex = np.sort(rng.random(len(pts)))
                    ex[ex > 0.9] = 1.0
                    hits = rng.integers(0, 101, len(pts)).tolist()
                    r = RunRecord(task, method, seed, "numba", 10000, 250, 1.0,
                                  configuration=config)
                    r.curve = {"episode": pts, "steps": [250 * p for p in pts],
                               "successes": hits, "rollouts": [100] * len(pts),
                               "sampled_acceptance": [h / 100 for h in hits],
                               "exact_acceptance": ex.tolist()}
                    name = run_dir_name(task, method, seed, "" if config == "exact" else config)
                    write_run(r, out / "runs" / name, save_q=False)
t0 = time.perf_counter()
report = build_report(out)
t1 = time.perf_counter()
write_tables(report, tempfile.mkdtemp())
print(json.dumps({"read + summarise": t1 - t0, "write tables": time.perf_counter() - t1}))
"""


def _python(checkout: Path, code: str, *args: str) -> Any:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run([sys.executable, "-c", code, *args], cwd=checkout, env=env,
                         capture_output=True, text=True, check=False)  # fmt: skip
    if out.returncode != 0:
        raise SystemExit(f"failed in {checkout}:\n{out.stderr}")
    return json.loads(out.stdout.splitlines()[-1])


def _sweep(checkout: Path, quick: bool) -> float:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    with tempfile.TemporaryDirectory(prefix="sadsl-stages-") as tmp:
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "sadsl", "experiment", "--out", tmp, "--no-plots"]
        subprocess.run(cmd + (["--quick"] if quick else []), env=env, cwd=checkout,
                       capture_output=True, check=True)  # fmt: skip
        return time.perf_counter() - t0


def _row(label: str, before: list[float], now: list[float]) -> str:
    b, n = statistics.median(before), statistics.median(now)
    ratio = f"{b / n:6.2f}x" if n > 0 else "     -"
    return f"  {label:44s} {b:10.3f} {n:10.3f}  {ratio}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("rev", help="the commit to compare with (e.g. 00b6118)")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--episodes", type=int, default=1000, help="per run (0: the task's own)")
    ap.add_argument("--sweep", choices=("quick", "full"))
    ap.add_argument("--skip-io", action="store_true")
    args = ap.parse_args()
    old = Path(tempfile.mkdtemp(prefix="sadsl-rev-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.rev],
                   check=True, capture_output=True)  # fmt: skip
    io_dir = Path(tempfile.mkdtemp(prefix="sadsl-io-"))
    try:
        print(f"{args.rev} (before) vs this checkout (now), seconds, medians of {args.rounds}:")
        for task in TASKS:
            for config in ("exact", "paper", "authors"):
                for method in ("symbolic", "taumdp"):
                    a: list[dict[str, float]] = []
                    b: list[dict[str, float]] = []
                    for _ in range(args.rounds):
                        case = (task, config, method, str(args.episodes))
                        a.append(_python(old, RUN, *case))
                        b.append(_python(ROOT, RUN, *case))
                    if a[0] is None or b[0] is None:
                        continue
                    head = f"{task} {config} {method} ({int(b[0]['checkpoints'])} checkpoints)"
                    print(head + f", exact values reused {a[0]['reused']} -> {b[0]['reused']}")
                    for key in ("train", "exact", "sampled", "run"):
                        print(_row(key, [x[key] for x in a], [x[key] for x in b]))
        if not args.skip_io:
            a2 = [_python(old, IO, str(io_dir)) for _ in range(args.rounds)]
            b2 = [_python(ROOT, IO, str(io_dir)) for _ in range(args.rounds)]
            print("report I/O, 1,440 runs of 1,001 checkpoints")
            for key in a2[0]:
                print(_row(key, [x[key] for x in a2], [x[key] for x in b2]))
        if args.sweep:
            quick = args.sweep == "quick"
            before = _sweep(old, quick)
            now = _sweep(ROOT, quick)
            print(_row(f"sadsl experiment{' --quick' if quick else ''} (wall)", [before], [now]))
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                       check=False, capture_output=True)  # fmt: skip
        shutil.rmtree(old, ignore_errors=True)
        shutil.rmtree(io_dir, ignore_errors=True)


if __name__ == "__main__":
    main()
