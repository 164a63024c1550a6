"""Inputs that once ran for a minute without any limit (issue 19) now end, with a result.

The cases are those of ``benchmarks/bench_limits.py`` (which prints their times); here
only the outcome is asserted, with a generous timeout as a guard against a hang.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from paths import ROOT

BENCH = ROOT / "benchmarks" / "bench_limits.py"
OUTCOMES = {
    "union_of_3000_points": "ok",
    "flat_union_of_3000_points": "ok",
    "chain_of_20000_regions": "ok",
    "until_0_100000": "ok",
    "eventually_0_100000": "ok",
    "flat_conjunction_200": "ok",
}


@pytest.mark.parametrize("case", sorted(OUTCOMES))
def test_slow_inputs_end_with_their_outcome(case: str) -> None:
    done = subprocess.run(
        [sys.executable, str(BENCH), case],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,  # a hang guard only; the benchmark prints the times
    )
    assert done.returncode == 0, done.stderr
    name, outcome, *_ = done.stdout.split()
    assert (name, outcome) == (case, OUTCOMES[case])


def test_the_benchmark_covers_every_case() -> None:
    sys.path.insert(0, str(BENCH.parent))
    try:
        from bench_limits import CASES
    finally:
        sys.path.remove(str(BENCH.parent))
    assert set(CASES) == set(OUTCOMES)
