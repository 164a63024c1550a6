"""Hostile inputs to task files, command-line overrides and the Python API (issues 18, 19).

Every value goes through one validation layer (sadsl/support/values.py), so the same value
gets the same message wherever it comes from; each entry of the corpus below is an input
with its exact expected outcome.
"""

from __future__ import annotations

import json
import re
import time
import tomllib
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.errors import ArgumentTypeError, ArgumentValueError, TaskError
from sadsl.rl.envs import env_types
from sadsl.rl.envs.gridworld import GRID_MEMORY_LIMIT, GridWorld, check_grid_size
from sadsl.rl.methods import methods as registry
from sadsl.rl.tasks.loading import parse_task
from sadsl.rl.tasks.schema import task_schema
from sadsl.rl.tasks.train_table import configuration_keys, train_keys
from sadsl.schemas import schema
from sadsl.support.values import MAX_EPISODES, MAX_HORIZON

SPECS = ROOT / "specs"

GOOD = """\
[task]
name = "t"
spec = "reach.sa"
[env]
type = "gridworld"
size = [6, 6]
start = [0, 0]
slip = 0.1
horizon = 25
[train]
episodes = 10
discount = 1.0
"""


def patched(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new)


def problems(text: str) -> list[tuple[str, str, int]]:
    with pytest.raises(TaskError) as info:
        parse_task(text, "bad.toml", base=SPECS)
    out = []
    for d in info.value.diagnostics:
        assert d.span is not None, d
        out.append((d.code, d.message, d.span.line))
    return out


# -- the corpus: (replace, by, code, exact message, line) ------------------------------------

CORPUS = [
    (
        "discount = 1.0",
        "discount = nan",
        "T005",
        "[train] discount: must be a finite number, got nan",
    ),
    (
        "discount = 1.0",
        "discount = inf",
        "T005",
        "[train] discount: must be a finite number, got inf",
    ),
    (
        "discount = 1.0",
        "discount = 1.5",
        "T005",
        "[train] discount: must be between 0 and 1, got 1.5",
    ),
    (
        "discount = 1.0",
        "d_max = -inf",
        "T005",
        "[train] d_max: must be a finite number, got -inf",
    ),
    (
        "discount = 1.0",
        "q_init = nan",
        "T005",
        "[train] q_init: must be a finite number, got nan",
    ),
    (
        "discount = 1.0",
        "reward_scale = inf",
        "T005",
        "[train] reward_scale: must be a finite number, got inf",
    ),
    (
        "discount = 1.0",
        "kappa = -1",
        "T005",
        "[train] kappa: must be between 0 and 1000000000000, got -1",
    ),
    ("discount = 1.0", "beta = nan", "T005", "[train] beta: must be a finite number, got nan"),
    (
        "discount = 1.0",
        'discount = "1"',
        "T004",
        "[train] discount: must be a number, got str '1'",
    ),
    (
        "discount = 1.0",
        "discount = true",
        "T004",
        "[train] discount: must be a number, got bool True",
    ),
    ("slip = 0.1", "slip = 5", "T005", "[env] slip: must be between 0 and 1, got 5"),
    ("slip = 0.1", "slip = -0.5", "T005", "[env] slip: must be between 0 and 1, got -0.5"),
    ("slip = 0.1", "slip = nan", "T005", "[env] slip: must be a finite number, got nan"),
    (
        "horizon = 25",
        "horizon = -5",
        "T005",
        "[env] horizon: must be between 1 and 1000000, got -5",
    ),
    (
        "horizon = 25",
        "horizon = 0",
        "T005",
        "[env] horizon: must be between 1 and 1000000, got 0",
    ),
    ("horizon = 25", "horizon = 1e3", "T004", "[env] horizon: must be an integer, got 1000.0"),
    ("horizon = 25", "horizon = nan", "T004", "[env] horizon: must be an integer, got nan"),
    (
        "horizon = 25",
        'horizon = "25"',
        "T004",
        "[env] horizon: must be an integer, got str '25'",
    ),
    (
        "horizon = 25",
        "horizon = 10000000000000000000000",
        "T005",
        "[env] horizon: must be between 1 and 1000000, got 10000000000000000000000",
    ),
    (
        "episodes = 10",
        "episodes = 0",
        "T005",
        "[train] episodes: must be between 1 and 1000000000, got 0",
    ),
    (
        "episodes = 10",
        "episodes = 1e3",
        "T004",
        "[train] episodes: must be an integer, got 1000.0",
    ),
    (
        "episodes = 10",
        "episodes = 10000000000",
        "T005",
        "[train] episodes: must be between 1 and 1000000000, got 10000000000",
    ),
    (
        "episodes = 10",
        "eval_rollouts = 0",
        "T005",
        "[train] eval_rollouts: must be between 1 and 10000000, got 0",
    ),
    ("episodes = 10", "eval_every = -1", "T005", "[train] eval_every: must be >= 1, got -1"),
    (
        "episodes = 10",
        'terminate_on_reject = "no"',
        "T004",
        "[train] terminate_on_reject: must be true or false, got 'no'",
    ),
    (
        "episodes = 10",
        'time_in_state = "yes"',
        "T004",
        "[train] time_in_state: must be true, false or \"auto\", got 'yes'",
    ),
    (
        "episodes = 10",
        "terminate_on_reject = 0",
        "T004",
        "[train] terminate_on_reject: must be true or false, got 0",
    ),
    (
        "size = [6, 6]",
        "size = [1000000000, 6]",
        "T020",
        "[env] size: a 1,000,000,000 x 6 grid has 6,000,000,000 cells: its tables would need "
        "about 4.19 TiB, more than the limit of 2.00 GiB (2,796,202 cells)",
    ),
    (
        "size = [6, 6]",
        "size = [100000000000000000000, 6]",
        "T020",
        "[env] size: a 100,000,000,000,000,000,000 x 6 grid has 600,000,000,000,000,000,000 "
        "cells: its tables would need about 390 ZiB, more than the limit of 2.00 GiB "
        "(2,796,202 cells)",
    ),
]


@pytest.mark.parametrize(("old", "new", "code", "message"), CORPUS)
def test_hostile_values_in_task_files(old: str, new: str, code: str, message: str) -> None:
    text = patched(old, new)
    line = text.splitlines().index(new) + 1  # the error points at the key's own line
    assert problems(text) == [(code, message, line)]


def test_strings_are_not_booleans_and_the_hint_says_how_to_write_one() -> None:
    with pytest.raises(TaskError) as info:
        parse_task(patched("episodes = 10", 'terminate_on_reject = "no"'), "bad.toml", base=SPECS)
    assert (
        info.value.diagnostics[0].hint == "write false without quotes (a quoted word is a string)"
    )


def test_every_problem_at_once_in_line_order() -> None:
    text = (
        GOOD.replace("slip = 0.1", "slip = nan")
        .replace("horizon = 25", "horizon = 0")
        .replace("discount = 1.0", 'discount = inf\nbogus = 1\nterminate_on_reject = "no"')
    )
    found = problems(text)
    assert [(c, line) for c, _m, line in found] == [
        ("T005", 8),
        ("T005", 9),
        ("T005", 12),
        ("T002", 13),
        ("T004", 14),
    ]


def test_a_byte_order_mark_is_allowed(tmp_path: Path) -> None:
    (tmp_path / "reach.sa").write_bytes((SPECS / "reach.sa").read_bytes())
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert sadsl.load_task(path).horizon == 25


# -- the same value, the same message, wherever it comes from -------------------------------


def _messages(exc: pytest.ExceptionInfo[TaskError]) -> list[str]:
    return [d.message for d in exc.value.diagnostics]


def test_file_override_and_command_line_give_the_same_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "reach.sa").write_bytes((SPECS / "reach.sa").read_bytes())
    (tmp_path / "t.toml").write_text(GOOD)
    with pytest.raises(TaskError) as in_file:
        parse_task(GOOD.replace("discount = 1.0", "discount = nan"), "t.toml", base=SPECS)
    with pytest.raises(TaskError) as in_api:
        sadsl.load_task(tmp_path / "t.toml", {"train.discount": float("nan")})
    assert _messages(in_file) == _messages(in_api)
    assert main(["solve", str(tmp_path / "t.toml"), "--set", "train.discount=nan"]) == 1
    err = capsys.readouterr().err
    assert f"error: {_messages(in_file)[0]} [T005]" in err
    assert "<command line>:1:1:" in err and "| --set train.discount=nan" in err
    assert "hint: pass a number between 0 and 1" in err


# -- --set and the shorthand flags ------------------------------------------------------------


def test_set_overrides_keys_and_is_recorded(capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(["solve", "reach", "--json", "--set", "env.slip=0.3", "--set", "env.horizon=5"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["overrides"] == {"env.slip": 0.3, "env.horizon": 5}
    assert out["horizon"] == 5
    expected = sadsl.solve(sadsl.load_task("reach", {"env.slip": 0.3, "env.horizon": 5}))
    assert out["p_star"] == expected.p_star
    assert out["p_star"] == pytest.approx(0.68257)


@pytest.mark.parametrize(
    ("argv", "status", "fragment"),
    [
        (["--horizon", "-5"], 1, "[env] horizon: must be between 1 and 1000000, got -5 [T005]"),
        (["--horizon", "nan"], 1, "[env] horizon: must be an integer, got nan [T004]"),
        (["--horizon", "2.5"], 1, "[env] horizon: must be an integer, got 2.5 [T004]"),
        (["--set", "env.bogus=1"], 1, "[env] bogus: unknown key [T002]"),
        (["--set", "env.slip=5"], 1, "[env] slip: must be between 0 and 1, got 5 [T005]"),
        (["--set", "env.type=mujoco"], 1, "unknown environment type 'mujoco' [T013]"),
        (["--set", "env.slip=0.2x"], 2, "'0.2x' is not a value"),
        (["--set", "slip=0.2"], 2, "an override names SECTION.KEY"),
        (["--set", "env.slip"], 2, "expected SECTION.KEY=VALUE"),
        (["--set", "env.slip=0.1", "--set", "env.slip=0.2"], 2, "env.slip is set twice"),
        (["--horizon", "9", "--set", "env.horizon=9"], 2, "env.horizon is set twice"),
    ],
)
def test_bad_overrides(
    argv: list[str], status: int, fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["solve", "reach", *argv]) == status
    assert fragment in capsys.readouterr().err


def test_train_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "reach", "--seed", "-1"]) == 2
    assert "argument --seed: must be >= 0, got -1" in capsys.readouterr().err
    assert main(["train", "reach", "--episodes", "0"]) == 1
    assert "[train] episodes: must be between 1 and 1000000000, got 0 [T005]" in (
        capsys.readouterr().err
    )
    out = tmp_path / "runs"
    argv = ["train", "reach", "--episodes", "3", "--set", "train.eval_every=2", "--quiet"]
    assert main([*argv, "--out", str(out)]) == 0
    assert "overrides: {'train.eval_every': 2, 'train.episodes': 3}" in capsys.readouterr().out
    record = json.loads((out / "reach__symbolic__0" / "run.json").read_text())
    assert record["overrides"] == {"train.eval_every": 2, "train.episodes": 3}
    assert record["episodes"] == 3 and record["checkpoints"] == 2


# -- the Python API ---------------------------------------------------------------------------

REACH = sadsl.load_task("reach")


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        (
            {"episodes": 0},
            ArgumentValueError,
            "argument 'episodes' must be between 1 and 1000000000, got 0",
        ),
        ({"episodes": -3}, ArgumentValueError, "must be between 1 and 1000000000, got -3"),
        (
            {"episodes": "5"},
            ArgumentTypeError,
            "argument 'episodes' must be an integer, got str '5'",
        ),
        ({"episodes": float("nan")}, ArgumentTypeError, "must be an integer, got nan"),
        ({"episodes": 5.0}, ArgumentTypeError, "must be an integer, got 5.0"),
        ({"episodes": True}, ArgumentTypeError, "must be an integer, got bool True"),
        ({"seed": -1}, ArgumentValueError, "argument 'seed' must be >= 0, got -1"),
        ({"method": "magic"}, ArgumentValueError, "argument 'method' must be one of"),
        (
            {"engine": "gpu"},
            ArgumentValueError,
            "argument 'engine' must be one of 'numba', 'python'",
        ),
    ],
)
def test_train_checks_its_arguments(kwargs: dict[str, object], error: type, message: str) -> None:
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")):
        sadsl.train(REACH, **kwargs)  # type: ignore[arg-type]


def test_train_refuses_what_is_not_a_task() -> None:
    with pytest.raises(ArgumentTypeError, match="argument 'task' must be a Task, got None"):
        sadsl.train(None)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("horizon", "code"), [(-1, "T005"), (0, "T005"), (1.5, "T004"), ("5", "T004"), (True, "T004")]
)
def test_make_task_checks_the_horizon(horizon: object, code: str) -> None:
    with pytest.raises(TaskError) as info:
        sadsl.make_task(REACH.spec, REACH.mdp, horizon)  # type: ignore[arg-type]
    assert info.value.diagnostics[0].code == code
    assert "sadsl.make_task: argument 'horizon' must be" in info.value.diagnostics[0].message


def test_numpy_integers_are_integers() -> None:
    assert sadsl.make_task(REACH.spec, REACH.mdp, np.int64(7)).horizon == 7


# -- size limits: refused before anything is allocated ----------------------------------------


def test_a_huge_run_is_refused_with_its_estimate() -> None:
    task = sadsl.load_task("reach", {"env.horizon": 100_000})
    t0 = time.perf_counter()
    with pytest.raises(TaskError) as info:
        sadsl.train(task, "sparse", episodes=10)
    assert time.perf_counter() - t0 < 20
    (d,) = info.value.diagnostics
    assert d.code == "T021"
    assert d.message == (
        "task reach: training would need about 5.34 GiB (612 product states x 9 actions with "
        "time in the state, horizon 100,000), more than the limit of 4.00 GiB"
    )


def test_the_grid_limit_is_checked_before_allocating() -> None:
    with pytest.raises(TaskError, match=r"\[T020\]"):
        GridWorld((10**9, 6), (0, 0)).to_mdp()
    side = int((GRID_MEMORY_LIMIT // 768) ** 0.5)
    check_grid_size((side, side))  # fits


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 6),
    st.integers(1, 6),
    st.sets(st.tuples(st.integers(0, 5), st.integers(0, 5)), max_size=20),
)
def test_successor_table_agrees_with_move(nx: int, ny: int, cells: set[tuple[int, int]]) -> None:
    walls = frozenset(c for c in cells if c[0] < nx and c[1] < ny and c != (0, 0))
    g = GridWorld((nx, ny), (0, 0), 0.1, walls)
    oracle = [
        [[g.cell(g.move(g.pos(c), d)) for d, _p in g.outcomes(a)] for a in range(9)]
        for c in range(g.n_cells)
    ]
    assert g.succ.tolist() == oracle


# -- warnings, hints -------------------------------------------------------------------------

WALLED = GOOD.replace("slip = 0.1", "slip = 0.1\nwalls = [[1, 0], [1, 1], [0, 1]]")


def test_a_walled_in_start_warns() -> None:
    task = parse_task(WALLED, "walled.toml", base=SPECS)
    (w,) = task.warnings
    assert (w.severity, w.code, w.span and w.span.line) == ("warning", "W401", 7)
    assert w.message.startswith("[env] start: the start state (x = 0, y = 0) cannot be left")
    assert sadsl.solve(task).p_star == 0.0
    assert parse_task(GOOD, "good.toml", base=SPECS).warnings == ()


def test_the_label_hint_never_suggests_an_impossible_domain() -> None:
    spec = sadsl.parse("var x : real [0, 5]\nregion A = x >= 3\nformula F[0,5] A\n")
    mdp = sadsl.finite_mdp(
        successors=[[[1]], [[1]]],
        probabilities=[[[1.0]], [[1.0]]],
        start=0,
        labels={"x": [0, 1e20]},
    )
    with pytest.raises(TaskError) as info:
        sadsl.make_task(spec, mdp, 5)
    (d,) = info.value.diagnostics
    assert d.code == "T010"
    assert d.hint is not None and "1e20" not in d.hint and "1e+20" not in d.hint
    assert "rescale the label x" in d.hint
    mdp = sadsl.finite_mdp(
        successors=[[[1]], [[1]]], probabilities=[[[1.0]], [[1.0]]], start=0, labels={"x": [0, 7]}
    )
    with pytest.raises(TaskError) as info:
        sadsl.make_task(spec, mdp, 5)
    assert info.value.diagnostics[0].hint == "declare var x : real [0, 7] in the spec"


# -- sadsl check TASK.toml -------------------------------------------------------------------


def test_check_accepts_task_files(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in SPECS.glob("*.toml"))
    assert main(["check", *files, "specs/reach.sa"]) == 0
    out = capsys.readouterr().out
    assert all(f"{f}: ok" in out for f in files)


def test_check_reports_every_problem_of_a_task_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(
        GOOD.replace('spec = "reach.sa"', f'spec = "{SPECS / "reach.sa"}"\nmetric = "l7"')
        .replace("slip = 0.1", "slip = nan")
        .replace("episodes = 10", "episdes = 10")
    )
    assert main(["check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f'{bad}:4:1: error: [task] metric: must be "l1" or "linf", got \'l7\' [T005]' in err
    assert f"{bad}:9:1: error: [env] slip: must be a finite number, got nan [T005]" in err
    assert "    9 | slip = nan\n      | ^~~~" in err
    assert f"{bad}:12:1: error: [train] episdes: unknown key [T002]" in err
    assert "hint: did you mean 'episodes'?" in err
    assert f"{bad}: 3 error(s), 0 warning(s)" in err


def test_check_of_a_task_file_reports_its_spec_its_warnings_and_its_product(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "reach.sa").write_bytes((SPECS / "reach.sa").read_bytes())
    (tmp_path / "broken.sa").write_text("var x : int [0, 5]\nregion A = y >= 1\nformula F A\n")
    (tmp_path / "walled.toml").write_text(WALLED)
    (tmp_path / "spec.toml").write_text(GOOD.replace("reach.sa", "broken.sa"))
    (tmp_path / "goal.toml").write_text(GOOD.replace("start = [0, 0]", "start = [5, 5]"))
    assert main(["check", str(tmp_path / "walled.toml")]) == 0
    assert "warning: [env] start: the start state" in capsys.readouterr().err
    assert main(["check", str(tmp_path / "spec.toml")]) == 1
    err = capsys.readouterr().err
    assert "[T007]" in err and "undeclared variable 'y'" in err
    assert main(["check", "--json", str(tmp_path / "goal.toml")]) == 1
    (report,) = json.loads(capsys.readouterr().out)
    assert [d["code"] for d in report["diagnostics"]] == ["T011"]


def test_check_of_a_task_file_that_cannot_be_read(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "nosuch.toml"]) == 1
    assert "cannot read task file nosuch.toml" in capsys.readouterr().err


# -- the task-file schema ----------------------------------------------------------------------

VALIDATOR = jsonschema.Draft202012Validator(task_schema(registry()))


def test_the_task_schema_is_valid_and_every_bundled_task_follows_it() -> None:
    jsonschema.Draft202012Validator.check_schema(task_schema(registry()))
    for path in SPECS.glob("*.toml"):
        VALIDATOR.validate(tomllib.loads(path.read_text()))


def test_sadsl_schema_task(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "task"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["$id"] == "urn:sadsl:schema:task:1"
    assert printed == task_schema(registry())  # the shipped file and the methods' keys
    kappa = printed["properties"]["train"]["properties"]["kappa"]
    assert (kappa["type"], kappa["minimum"], kappa["default"]) == ("number", 0, 0.5)
    shipped = schema("task")["properties"]["train"]["properties"]
    assert "kappa" not in shipped and "enum" not in shipped["methods"]["items"]


def test_the_schema_names_the_keys_the_loader_reads() -> None:
    props = task_schema(registry())["properties"]
    assert set(props["train"]["properties"]) == train_keys(registry())
    configuration = props["configurations"]["additionalProperties"]["properties"]
    assert set(configuration) == configuration_keys(registry())
    env = props["env"]
    for name, kind in env_types().items():
        branch = env["then"] if name == "gymnasium" else env["else"]
        assert set(branch["properties"]) == kind.keys | {"type", "horizon"}, name
    assert env["properties"]["horizon"]["maximum"] == MAX_HORIZON
    assert props["train"]["properties"]["episodes"]["maximum"] == MAX_EPISODES
    assert set(env["properties"]["type"]["enum"]) == set(env_types())
    methods = props["train"]["properties"]["methods"]["items"]["enum"]
    assert set(methods) == set(sadsl.method_names())


@pytest.mark.parametrize(("old", "new", "code", "message"), CORPUS)
def test_the_loader_is_at_least_as_strict_as_the_schema(
    old: str, new: str, code: str, message: str
) -> None:
    """Whatever the schema refuses, the loader refuses too (the schema cannot see NaN)."""
    data = tomllib.loads(patched(old, new))
    if not VALIDATOR.is_valid(data):
        assert problems(patched(old, new))


def test_every_task_code_is_documented() -> None:
    """Every T and W4 code the RL and command layers emit has a row in docs/errors.md."""
    catalogue = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    emitted: set[str] = set()
    for path in (ROOT / "sadsl").rglob("*.py"):
        emitted.update(re.findall(r'"(T0\d\d|W4\d\d)"', path.read_text(encoding="utf-8")))
    assert {"T020", "T021", "W401"} <= emitted
    missing = sorted(c for c in emitted if f"| {c} |" not in catalogue)
    assert not missing, missing


def test_an_unknown_section_from_the_command_line_points_at_the_argument(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["solve", "reach", "--set", "trian.episodes=5"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("<command line>:1:1: error: [trian]: unknown section [T002]")
    assert "hint: did you mean [train]?" in err


@pytest.mark.parametrize("command", ["solve", "train", "export", "schema"])
def test_task_commands_document_every_option(command: str) -> None:
    import argparse

    from sadsl.cli import build_parser

    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    parser = sub.choices[command]
    for action in parser._actions:
        assert action.help, f"{command}: {action.option_strings or action.dest} has no help"


def test_the_schema_accepts_the_learner_options() -> None:
    text = GOOD.replace(
        "discount = 1.0",
        'learner = "double"\ntime_in_state = "auto"\n'
        'learning_rate = { schedule = "visits", omega = 0.6, floor = 0.001 }\n'
        'epsilon = { schedule = "glie", c = 5.0 }',
    )
    VALIDATOR.validate(tomllib.loads(text))
    assert parse_task(text, "t.toml", base=SPECS).train.learner == "double"
    bad = text.replace("omega = 0.6", "omega = 0.5")
    assert not VALIDATOR.is_valid(tomllib.loads(bad))
    assert problems(bad) == [
        ("T005", "[train] learning_rate: omega must be in (0.5, 1], got 0.5", 14)
    ]


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda: sadsl.load_task(None),
            ArgumentTypeError,
            "load_task: argument 'task' must be a path",
        ),
        (
            lambda: sadsl.load_task("reach", 5),
            ArgumentTypeError,
            "argument 'overrides' must be a mapping",
        ),
        (lambda: sadsl.load_task("reach", "env.slip=1"), ArgumentTypeError, "must be a mapping"),
        (
            lambda: sadsl.load_task("reach", {"slip": 1}),
            ArgumentValueError,
            "has the key 'slip', not SECTION.KEY",
        ),
        (
            lambda: sadsl.load_task("reach", {3: 1}),
            ArgumentTypeError,
            "SECTION.KEY strings as keys",
        ),
        (
            lambda: sadsl.solve(None),
            ArgumentTypeError,
            "sadsl.solve: argument 'task' must be a Task",
        ),
        (
            lambda: sadsl.make_task(REACH.spec, None, 5),
            ArgumentTypeError,
            "argument 'mdp' must be a FiniteMDP",
        ),
        (
            lambda: parse_task(None),
            ArgumentTypeError,
            "parse_task: argument 'text' must be a str",
        ),
    ],
)
def test_task_functions_check_their_arguments(call: Any, error: type, message: str) -> None:
    with pytest.raises(error, match=re.escape(message)):
        call()


def test_episodes_also_sets_a_configurations_budget(tmp_path: Path) -> None:
    argv = ["train", "reach", "--configuration", "paper", "--episodes", "3", "--quiet"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "reach__symbolic__0__paper" / "run.json").read_text())
    assert record["episodes"] == 3 and record["overrides"] == {"train.episodes": 3}
