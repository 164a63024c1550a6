"""Side by side: this checkout against another commit, measured in the same session.

    python benchmarks/bench_vs.py REV [--rounds N] [--sweep] [--only train,run]

Checks REV out into a temporary git worktree and runs ``benchmarks/probe.py`` (this
checkout's copy) there and here in turn (A B A B ...), ``--rounds`` times, so a drift of
the machine's speed hits both alike; prints the median of each figure, the previous one
beside the new one, and their ratio.  ``--sweep`` also times the whole default
``sadsl experiment`` in both (a few minutes).  Speed claims are such ratios, never one
absolute figure from a noisy machine.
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

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBES: dict[str, list[str]] = {
    "numba training, (t, s, q)": ["train", "numba", "tsq", "3000"],
    "numba training, (s, q)": ["train", "numba", "sq", "3000"],
    "python training, (t, s, q)": ["train", "python", "tsq", "300"],
    "sequential symbolic run": ["run", "sequential", "symbolic"],
    "sequential sparse run": ["run", "sequential", "sparse"],
    "branching symbolic run": ["run", "branching", "symbolic"],
}
GROUPS = {"train": [k for k in PROBES if "training" in k], "run": [k for k in PROBES if "run" in k]}


def probe(checkout: Path, args: list[str]) -> dict[str, Any]:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    out = subprocess.run(
        [sys.executable, str(HERE / "probe.py"), *args],
        env=env,
        cwd=checkout,
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        raise SystemExit(f"probe {args} failed in {checkout}:\n{out.stderr}")
    return json.loads(out.stdout.splitlines()[-1])  # type: ignore[no-any-return]


def sweep(checkout: Path) -> dict[str, Any]:
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    with tempfile.TemporaryDirectory(prefix="sadsl-vs-") as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "sadsl", "experiment", "--out", tmp, "--no-plots"],
            env=env,
            cwd=checkout,
            capture_output=True,
            check=True,
        )
        wall = time.perf_counter() - t0
        pooled = _common_columns((Path(tmp) / "pooled.csv").read_bytes())
    return {"wall_seconds": wall, "pooled_csv": pooled}


def _common_columns(pooled: bytes) -> bytes:
    """pooled.csv without its last column when that is the configuration (added after the
    first releases), so that checkouts before and after it compare equal."""
    lines = pooled.split(b"\n")
    if not lines[0].endswith(b",configuration"):
        return pooled
    return b"\n".join(line.rsplit(b",", 1)[0] if line else line for line in lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("rev", help="the commit to compare with (e.g. HEAD~1)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--sweep", action="store_true", help="also time the default sweep")
    ap.add_argument("--only", help="comma-separated groups: train, run")
    args = ap.parse_args()
    names = [k for g in (args.only or "train,run").split(",") for k in GROUPS[g.strip()]]
    old = Path(tempfile.mkdtemp(prefix="sadsl-rev-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), args.rev],
                   check=True, capture_output=True)  # fmt: skip
    try:
        rows = []
        for name in names:
            a: list[dict[str, Any]] = []
            b: list[dict[str, Any]] = []
            for _ in range(args.rounds):
                a.append(probe(old, PROBES[name]))
                b.append(probe(ROOT, PROBES[name]))
            rows.append((name, a, b))
        print(f"{args.rev} (before) vs this checkout (now), medians of {args.rounds} rounds:")
        for name, a, b in rows:
            for key in a[0]:
                if key in ("steps", "final_exact"):
                    same = all(x[key] == y[key] for x, y in zip(a, b, strict=True))
                    print(f"  {name:28s} {key:24s} {'identical' if same else 'DIFFERENT'}")
                    continue
                before = statistics.median(x[key] for x in a)
                now = statistics.median(x[key] for x in b)
                ratio = before / now if key != "steps_per_second" else now / before
                better = "faster" if key != "peak_mb" else "smaller"
                print(
                    f"  {name:28s} {key:24s} {before:14,.3f} {now:14,.3f}   {ratio:5.2f}x {better}"
                )
        if args.sweep:
            s_old, s_new = sweep(old), sweep(ROOT)
            same = s_old["pooled_csv"] == s_new["pooled_csv"]
            print(
                f"  default sweep wall seconds   {s_old['wall_seconds']:14,.1f} "
                f"{s_new['wall_seconds']:14,.1f}   "
                f"{s_old['wall_seconds'] / s_new['wall_seconds']:5.2f}x faster; pooled.csv "
                f"{'identical' if same else 'DIFFERENT'}"
            )
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                       check=False, capture_output=True)  # fmt: skip
        shutil.rmtree(old, ignore_errors=True)


if __name__ == "__main__":
    main()
