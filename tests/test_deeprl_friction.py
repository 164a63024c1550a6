"""The friction points a deep-RL user met (issue 29), each pinned by a test.

CLI: ``check`` of several files with an unreadable one, ``train``'s progress unit,
``export --plain`` and task files, ``import_stub`` without ``sadsl-`` headers, ``-o`` into
a missing directory, help texts, ``-V``, "1 process", ``load_task``'s relative paths.
Gymnasium: the vector env's G011, ``timeout="terminate"`` with ``max_episode_steps``,
``env.spec.max_episode_steps``.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT

from sadsl.cli import build_parser, main
from sadsl.errors import TaskError

SPECS = ROOT / "specs"


def test_check_reports_every_unreadable_file_and_checks_the_others(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    files = [str(SPECS / "reach.sa"), str(tmp_path / "a.sa"), str(SPECS / "recurrence.sa")]
    files.append(str(tmp_path / "b.sa"))
    assert main(["check", *files]) == 2
    out, err = capsys.readouterr()
    assert "reach.sa: ok" in out and "recurrence.sa: ok" in out
    assert "cannot read" in err and "a.sa" in err and "b.sa" in err
    assert main(["check", "--json", *files]) == 2
    out, _ = capsys.readouterr()
    assert out.count('"error": "sadsl: cannot read') == 2


def test_train_counts_one_unit_in_its_progress_and_summary(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "sadsl", "train", "reach", "--episodes", "30", "--out", tmp_path],
        capture_output=True,
        text=True,
        check=True,
    )
    last = done.stderr.strip().split("\n")[-1]
    assert re.search(r": 30/30 episodes \(100%\)", last), last
    assert "30 episodes, " in done.stdout


def test_export_plain_leaves_out_the_sadsl_headers_and_takes_task_files(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["export", str(SPECS / "reach.sa")]) == 0
    full = capsys.readouterr().out
    assert main(["export", str(SPECS / "reach.toml")]) == 0
    assert capsys.readouterr().out == full  # the task file's spec
    assert main(["export", "reach", "--plain"]) == 0
    plain = capsys.readouterr().out
    assert "sadsl-" in full and "sadsl-" not in plain
    assert [line for line in full.split("\n") if not line.startswith("sadsl-")] == plain.split("\n")


def test_import_stub_without_headers_fails_check_once_with_what_to_fill_in(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from sadsl.interop import import_stub

    assert main(["export", "reach", "--plain", "-o", str(tmp_path / "plain.hoa")]) == 0
    stub = import_stub((tmp_path / "plain.hoa").read_text(), "plain.hoa")
    (tmp_path / "stub.sa").write_text(stub)
    capsys.readouterr()
    assert main(["check", str(tmp_path / "stub.sa")]) == 1
    err = capsys.readouterr().err
    assert err.count("error:") == 1 and "TODO: declare the variables" in err
    # done as the comment says: it checks
    filled = stub.replace(
        "TODO: declare the variables and regions (see above), then delete this line",
        "var x : int [0, 5]\nvar y : int [0, 5]\nregion A = x >= 4 & y >= 4",
    )
    (tmp_path / "stub.sa").write_text(filled)
    assert main(["check", str(tmp_path / "stub.sa")]) == 0


def test_output_into_a_missing_directory_says_so(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    target = tmp_path / "new" / "dir" / "reach.hoa"
    assert main(["export", "reach", "-o", str(target)]) == 0
    assert f"{target.parent} does not exist: creating it" in capsys.readouterr().err
    assert target.is_file()
    assert main(["export", "reach", "-o", str(target)]) == 0
    assert capsys.readouterr().err == ""  # it exists now


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", sorted(_subparsers()))
def test_every_command_help_has_a_description_and_says_each_default_once(name: str) -> None:
    sub = _subparsers()[name]
    assert sub.description, f"sadsl {name} --help has no description"
    formatter = sub._get_formatter()
    for action in sub._actions:
        if not action.help or action.help == argparse.SUPPRESS:
            continue
        shown = " ".join(formatter._expand_help(action).split()).lower()
        assert shown.count("default") <= 1, (name, action.dest, shown)
        assert "(default: [])" not in shown, (name, action.dest)


def test_version_short_flag(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["-V"]) == 0
    assert capsys.readouterr().out.startswith("sadsl ")


def test_one_process_is_singular() -> None:
    from sadsl.commands.experiment import processes
    from sadsl.experiments.sweep.executors import LocalPool

    assert processes(1) == "1 process" and processes(2) == "2 processes"
    pool = LocalPool(1)
    try:
        assert pool.description == "1 process"
    finally:
        pool.close()


def test_load_task_relative_path_names_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sadsl

    monkeypatch.chdir(tmp_path)
    with pytest.raises(TaskError) as caught:
        sadsl.load_task("specs/reach.toml")
    hint = caught.value.diagnostics[0].hint or ""
    assert str(tmp_path) in hint and "'reach' is found by its name alone" in hint
    assert "relative to the working directory" in (sadsl.load_task.__doc__ or "")


# -- Gymnasium ---------------------------------------------------------------------------


def test_vector_env_render_mode_message_names_what_to_do() -> None:
    gym = pytest.importorskip("gymnasium")
    import sadsl.gym
    from sadsl.gym import GymArgumentError

    with pytest.raises(GymArgumentError) as caught:
        gym.make_vec(
            "sadsl/Reach-v0",
            num_envs=2,
            vectorization_mode="vector_entry_point",
            gamma=0.99,
            render_mode="rgb_array",
        )
    d = caught.value.diagnostics[0]
    assert d.code == "G011" and "one of ," not in d.message and "must be None" in d.message
    assert "gym.make(id, render_mode='rgb_array')" in (d.hint or "")
    del sadsl


def test_terminate_with_max_episode_steps_is_refused_and_the_spec_has_the_horizon() -> None:
    gym = pytest.importorskip("gymnasium")
    import sadsl.gym
    from sadsl.gym import GymArgumentError

    with pytest.raises(GymArgumentError, match=r"\[G013\][\s\S]*horizon=10"):
        gym.make("sadsl/Reach-v0", gamma=1.0, timeout="terminate", max_episode_steps=10)
    assert gym.make("sadsl/Reach-v0", gamma=1.0, max_episode_steps=10).spec.max_episode_steps == 10
    env = gym.make("sadsl/Reach-v0", gamma=1.0, timeout="terminate")
    assert env.spec.max_episode_steps == 25  # the horizon, where tools look
    assert gym.make("sadsl/Sequential-v0", gamma=0.99, horizon=40).spec.max_episode_steps == 40
    again = gym.make(env.spec)  # re-made from its spec: allowed, the same horizon
    again.reset(seed=0)
    for _ in range(25):
        _, _, terminated, _, _ = again.step(8)
    assert terminated
    del sadsl
