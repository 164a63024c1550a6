"""The Stable-Baselines3 examples in examples/ run (short budgets; skipped without SB3,
which .ci/run installs: there, ``SADSL_CI=1`` makes a missing SB3 a failure)."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT


def _sb3_or_skip() -> None:
    if importlib.util.find_spec("stable_baselines3") is None:
        if os.environ.get("SADSL_CI") == "1":
            pytest.fail("SADSL_CI=1 but stable-baselines3 is not installed")
        pytest.skip("stable-baselines3 is not installed")


def _run(*argv: str) -> str:
    done = subprocess.run(
        [sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def test_sb3_reach_trains_ppo_and_dqn_logs_exact_acceptance_and_plots(tmp_path: Path) -> None:
    _sb3_or_skip()
    plot = tmp_path / "curves.png"
    out = _run("examples/sb3_reach.py", "--steps", "600", "--every", "300", "--plot", str(plot))
    lines = out.strip().split("\n")
    assert lines[0].startswith("PPO: final ") and lines[1].startswith("DQN: final ")
    assert "evaluations)" in lines[0] and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sb3_mountaincar_runs_on_a_real_valued_spec() -> None:
    _sb3_or_skip()
    out = _run("examples/sb3_mountaincar.py", "--steps", "300", "--episodes", "1")
    assert out.startswith("DQN, 300 steps: success ")
