"""The command line: exit codes, JSON output, atomic writes, and what it imports."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT

from sadsl.cli import EXIT_PIPE, build_parser, main

SPECS = ROOT / "specs"


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sadsl", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("check", "fmt", "compile", "viz", "solve", "train", "bench", "experiment"):
        assert command in out


def test_no_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["check", "specs/sequential.sa"], ["check", "tests/hoa/good/spot_a_until_b.sa"]],
)
def test_light_commands_import_no_heavy_package(argv: list[str]) -> None:
    code = (
        "import sys\nfrom sadsl.cli import main\n"
        f"code = main({argv!r})\n"
        "heavy = sorted({m.split('.')[0] for m in sys.modules} & "
        "{'numpy', 'matplotlib', 'gymnasium', 'graphviz', 'numba', 'networkx', 'tqdm', "
        "'scipy', 'dask', 'distributed', 'dask_jobqueue'})\n"
        "print('HEAVY', heavy)\nsys.exit(0 if code in (0, None) else code)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "HEAVY []" in done.stdout


def test_check_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(SPECS / "sequential.sa")]) == 0
    bad = tmp_path / "bad.sa"
    bad.write_text("var x : int [0, 3]\nregion A = y > 1\nformula F A\n")
    assert main(["check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:2:12: error: undeclared variable 'y'" in err
    assert main(["check", str(tmp_path / "missing.sa")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main(["check", "--bogus"]) == 2
    capsys.readouterr()
    warn = tmp_path / "warn.sa"
    warn.write_text("var x : int [0, 3]\nregion A = x >= 9\nregion B = x >= 1\nformula F B\n")
    assert main(["check", str(warn)]) == 0
    captured = capsys.readouterr()
    assert "warning" in captured.err and "ok (3 warning(s))" in captured.out


def test_check_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.sa"
    bad.write_text(
        "var x : int [0, 3]\nautomaton {\n initial a\n accepting b\n"
        " a -> b on x > 1\n b -> b on true\n}\n"
    )
    assert main(["check", "--json", str(bad), str(SPECS / "reach.sa")]) == 1
    report = json.loads(capsys.readouterr().out)
    assert [r["ok"] for r in report] == [False, True]
    (diag,) = report[0]["diagnostics"]
    assert diag["code"] == "E306" and diag["line"] == 5 and diag["severity"] == "error"
    assert "x = 0" in diag["message"]


def test_fmt_modes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "s.sa"
    src.write_text("var   x:int[0,3]  # c\nregion A=(x>=1)\nformula F A\n")
    assert main(["fmt", "--check", str(src)]) == 1
    assert main(["fmt", str(src)]) == 0
    assert (
        capsys.readouterr().out == "var x : int [0, 3]  # c\n\nregion A = x >= 1\n\nformula F A\n"
    )
    assert main(["fmt", "-w", str(src)]) == 0
    assert main(["fmt", "--check", str(src)]) == 0
    assert not list(tmp_path.glob(".*.tmp"))


def test_fmt_expand(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fmt", "--expand", str(SPECS / "reach.sa")]) == 0
    text = capsys.readouterr().out
    assert "automaton {" in text and "formula" not in text
    assert text.count(" -> ") == 15 * 2 + 2  # 15 counters with 2 edges each, 2 sink loops


def test_compile_writes_json_atomically(tmp_path: Path) -> None:
    out = tmp_path / "seq.json"
    assert main(["compile", str(SPECS / "sequential.sa"), "-o", str(out), "--compact"]) == 0
    data = json.loads(out.read_text())
    assert data["format"] == "sadsl-compiled/1" and data["potential"][0][10][10] == 84
    assert (
        main(
            [
                "compile",
                str(SPECS / "sequential.sa"),
                "--region-distance",
                "hausdorff",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert json.loads(out.read_text())["potential"][0][10][10] == 90
    assert (
        main(
            [
                "compile",
                str(SPECS / "examples" / "thermostat.sa"),
                "--dense",
                "yes",
                "-o",
                str(tmp_path / "t.json"),
            ]
        )
        == 1
    )
    assert not (tmp_path / "t.json").exists()


def test_solve_json() -> None:
    done = run("solve", "specs/recurrence.toml", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["p_star"] == pytest.approx(0.999571, abs=1e-6)
    done = run("solve", "specs/reach.toml", "--horizon", "4", "--json")
    assert json.loads(done.stdout)["p_star"] == pytest.approx(0.6561, abs=1e-6)


def test_train_writes_a_run(tmp_path: Path) -> None:
    done = run(
        "train",
        "specs/reach.toml",
        "--method",
        "lavaei",
        "--seed",
        "3",
        "--episodes",
        "40",
        "--out",
        str(tmp_path),
        "--engine",
        "python",
    )
    assert done.returncode == 0, done.stderr
    run_dir = tmp_path / "reach__lavaei__3"
    summary = json.loads((run_dir / "run.json").read_text())
    assert summary["engine"] == "python" and summary["episodes"] == 40
    assert (run_dir / "curve.csv").read_text().startswith("episode,steps,successes,")
    assert (run_dir / "q.npy").is_file()
    # plain lines off a terminal, counting episodes, the unit of the summary (issue 29)
    assert "reach/lavaei/seed 3: 40/40 episodes (100%)" in done.stderr
    assert "40 episodes, " in done.stdout
    assert "left" in done.stderr.splitlines()[0]  # an estimate of the time left


def test_train_taumdp_prints_state_counts(tmp_path: Path) -> None:
    done = run(
        "train",
        "specs/reach.toml",
        "--method",
        "taumdp",
        "--episodes",
        "30",
        "--out",
        str(tmp_path),
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    assert "reachable" in done.stdout


def test_train_refuses_taumdp_where_it_does_not_apply(tmp_path: Path) -> None:
    done = run(
        "train", "specs/sequential.toml", "--method", "taumdp", "--out", str(tmp_path), "--quiet"
    )
    assert done.returncode == 1
    assert "does not apply" in done.stderr


def test_bench_prints_figures() -> None:
    done = run("bench", "--episodes", "30", "--repeat", "1", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    for key in (
        "numba_steps_per_second_sq",
        "python_steps_per_second_sq",
        "value_iteration_seconds",
        "table_build_seconds",
        "numba_steps_per_second_tsq",
        "eval_dense_ms",
        "eval_kernel_ms",
        "eval_reuse_check_ms",
        "eval_rollouts_ms",
    ):
        assert data[key] > 0


def test_spec_errors_in_a_command_exit_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.sa"
    bad.write_text("var x : int [0, 3]\n")
    assert main(["compile", str(bad)]) == 1


# -- help texts ------------------------------------------------------------------------------

OWN_COMMANDS = ("check", "fmt", "compile", "viz")


def _actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [
        a
        for a in parser._actions
        if not isinstance(a, argparse._HelpAction | argparse._SubParsersAction)
    ]


def _subparser(name: str) -> argparse.ArgumentParser:
    top = build_parser()
    (sub,) = [a for a in top._actions if isinstance(a, argparse._SubParsersAction)]
    parser = sub.choices[name]
    assert isinstance(parser, argparse.ArgumentParser)
    return parser


@pytest.mark.parametrize("command", [None, *OWN_COMMANDS])
def test_every_option_has_help_and_shows_its_default(command: str | None) -> None:
    parser = build_parser() if command is None else _subparser(command)
    text = parser.format_help()
    for action in _actions(parser):
        assert action.help, f"{command}: {action.option_strings or action.dest} has no help"
        if action.default not in (None, False, argparse.SUPPRESS) and action.option_strings:
            shown = parser._get_formatter()._get_help_string(action) or ""
            assert "(default" in shown or "%(default)" in shown, (command, action.dest)
    if command is not None:
        assert "(default: 200000)" in " ".join(text.split())


def test_help_formatter_shows_defaults_of_every_command() -> None:
    """Commands get the formatter through the parser class, without opting in."""
    out = " ".join(_subparser("compile").format_help().split())
    assert "--metric {l1,linf} distance between valuations (default: l1" in out


# -- --max-locations -------------------------------------------------------------------------

BIG_WINDOW = "var x : int [0, 5]\nregion A = x >= 4\nformula F[0,60] A\n"


@pytest.mark.parametrize(
    "argv",
    [["check"], ["compile"], ["fmt", "--expand"], ["viz"]],
    ids=lambda a: a[0],
)
def test_max_locations_limits_the_translation(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "w.sa"
    spec.write_text(BIG_WINDOW)
    assert main([*argv, "--max-locations", "20", str(spec)]) == 1
    err = capsys.readouterr().err
    assert f"{spec}:3:9: error: the formula's automaton needs more than 20 locations" in err
    assert "[E404]" in err and "--max-locations N (now 20" in err
    assert main([*argv, "--max-locations", "100", str(spec)]) == 0
    capsys.readouterr()


@pytest.mark.parametrize("value", ["0", "-3", "ten", "1.5"])
def test_max_locations_rejects_bad_values(value: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--max-locations", value, "specs/reach.sa"]) == 2
    assert "--max-locations" in capsys.readouterr().err


def test_max_locations_does_not_leak_out_of_a_command(capsys: pytest.CaptureFixture[str]) -> None:
    from sadsl.logic.limits import DEFAULT_MAX_LOCATIONS, current_max_locations

    assert main(["check", "--max-locations", "5", "specs/reach.sa"]) == 1
    capsys.readouterr()
    assert current_max_locations() == DEFAULT_MAX_LOCATIONS


# -- a closed pipe ---------------------------------------------------------------------------

SMALL = "var x : int [0, 1]\nregion A = x >= 1\nformula F A\n"


@pytest.mark.parametrize("command", ["check", "fmt"])
def test_a_closed_pipe_ends_quietly(command: str, tmp_path: Path) -> None:
    """Many writes after the reader went (the first one is accepted, the next ones fail)."""
    spec = tmp_path / "s.sa"
    spec.write_text(SMALL)
    proc = subprocess.Popen(
        [sys.executable, "-m", "sadsl", command, *[str(spec)] * 3000],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    for _ in range(3):  # like `| head -3`
        proc.stdout.readline()
    proc.stdout.close()
    stderr = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == EXIT_PIPE, stderr
    assert stderr == ""


def test_a_closed_pipe_through_the_shell(tmp_path: Path) -> None:
    (tmp_path / "s.sa").write_text(SMALL)
    script = (
        f"'{sys.executable}' -m sadsl check $(yes s.sa | head -n 5000) | head -n 3; "
        'echo "status ${PIPESTATUS[0]}" >&2'
    )
    done = subprocess.run(
        ["bash", "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.stdout == "s.sa: ok\n" * 3
    assert done.stderr == f"status {EXIT_PIPE}\n"


def test_other_write_errors_are_still_reported(tmp_path: Path) -> None:
    done = run("compile", "specs/sequential.sa", "-o", str(tmp_path))
    assert done.returncode == 2
    assert f"cannot write {tmp_path}: it is a directory" in done.stderr


def test_bench_measures_one_run_in_a_fresh_process() -> None:
    from sadsl.experiments.bench.measure import one_run

    r = one_run("reach")
    assert r["task"] == "reach" and r["steps"] > 0 and r["checkpoints"] == 101
    # the peak is read inside the child: far below what the kernel's ru_maxrss would say
    # for a child forked from this (large) test process
    assert 50 < r["runtime_mb"] <= r["peak_mb"] < 1000
    # the run's own split is measured inside the child's wall time (CPU time may be less
    # on a loaded machine)
    split = r["train_seconds"] + r["exact_seconds"] + r["sampled_seconds"]
    assert 0 < split <= r["wall_seconds"] + 0.01 and r["cpu_seconds"] > 0  # each rounded to ms
