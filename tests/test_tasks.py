"""Task files: the four paper tasks load; every bad file gets positioned, named errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from gridtasks import grid_of
from paths import ROOT

from sadsl import load_task
from sadsl.errors import TaskError
from sadsl.rl import build_product
from sadsl.rl.tasks.loading import parse_task

SPECS = ROOT / "specs"

GOOD = """
[task]
name = "t"
spec = "sequential.sa"
[env]
type = "gridworld"
size = [25, 25]
start = [10, 10]
horizon = 250
[train]
episodes = 10
"""


def errors_of(text: str) -> list[tuple[str, str]]:
    with pytest.raises(TaskError) as info:
        parse_task(text, "bad.toml", base=SPECS)
    rendered = str(info.value)
    assert rendered.startswith("bad.toml:")
    return [(d.code, d.message) for d in info.value.diagnostics]


@pytest.mark.parametrize("name", ["reach", "recurrence", "sequential", "branching"])
def test_paper_tasks_load(name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    assert task.name == name
    assert task.train.seeds == tuple(range(0, 3000, 100))  # 30 seeds
    assert task.train.time_in_state
    build_product(task)


def test_paper_task_parameters() -> None:
    """SEMANTICS.md 7.2: grids, starts, horizons, d_max, budgets."""
    expect = {
        "reach": ((6, 6), (0, 0), 25, 12, 500, 5, "inverse"),
        "recurrence": ((4, 4), (1, 2), 15, 8, 10000, 10, "inverse"),
        "sequential": ((25, 25), (10, 10), 250, 50, 10000, 100, "constant"),  # exact: every 100
        "branching": ((16, 16), (0, 0), 250, 50, 10000, 50, "constant"),  # exact: every 50
    }
    for name, (size, start, horizon, d_max, episodes, every, lr) in expect.items():
        t = load_task(SPECS / f"{name}.toml")
        assert {c.eval_every for c in t.configurations if c.name in ("paper", "authors")} == {
            5 if name == "reach" else 10
        }  # the paper's and the authors' schedule
        g = grid_of(t)
        assert (g.size, g.start, t.horizon) == (size, start, horizon)
        assert (t.train.d_max, t.train.episodes, t.train.eval_every) == (d_max, episodes, every)
        assert t.train.learning_rate.kind == lr
        assert g.slip == 0.1


def test_good_text_parses() -> None:
    assert parse_task(GOOD, "good.toml", base=SPECS).horizon == 250


@pytest.mark.parametrize(
    ("patch", "code", "fragment"),
    [
        (("size = [25, 25]", "size = [25, 25"), "T001", "invalid TOML"),
        (("[train]", "[trian]"), "T002", "unknown section"),
        (("episodes = 10", "episodez = 10"), "T002", "unknown key"),
        (('spec = "sequential.sa"\n', ""), "T003", "missing key 'spec'"),
        (("horizon = 250\n", ""), "T003", "missing key 'horizon'"),
        (("start = [10, 10]", "start = [10]"), "T004", "two integers"),
        (("episodes = 10", 'episodes = "ten"'), "T004", "must be an integer"),
        (("episodes = 10", "episodes = 10\nlearning_rate = 2"), "T004", "learning_rate"),
        (("episodes = 10", 'episodes = 10\nmethods = ["magic"]'), "T005", "unknown method"),
        (("horizon = 250", "horizon = 250\nwalls = [[30, 1]]"), "T005", "outside the 25x25 grid"),
        (('spec = "sequential.sa"', 'spec = "nope.sa"'), "T006", "does not exist"),
        (('spec = "sequential.sa"', 'spec = "examples/thermostat.sa"'), "T008", "not a label"),
        (("start = [10, 10]", "start = [30, 10]"), "T009", "outside"),
        (("horizon = 250", "horizon = 250\nwalls = [[10, 10]]"), "T009", "inside a wall"),
        (("size = [25, 25]", "size = [26, 25]"), "T010", "outside the spec's domain"),
        (('type = "gridworld"', 'type = "mujoco"'), "T013", "unknown environment"),
        (("episodes = 10", "episodes = 10\nseeds = [1, 1]"), "T005", "repeats a seed"),
        (('name = "t"', 'name = "../evil"'), "T004", "must be a name"),
    ],
)
def test_bad_task_files(patch: tuple[str, str], code: str, fragment: str) -> None:
    old, new = patch
    assert old in GOOD
    found = errors_of(GOOD.replace(old, new))
    assert any(c == code and fragment in m for c, m in found), found


def test_errors_name_the_key_and_its_line() -> None:
    with pytest.raises(TaskError) as info:
        parse_task(GOOD.replace("horizon = 250", "horizon = -1"), "bad.toml", base=SPECS)
    d = info.value.diagnostics[0]
    assert d.message.startswith("[env] horizon:")
    assert d.span is not None and d.span.line == 9
    assert "    9 | horizon = -1" in str(info.value)


def test_all_problems_at_once() -> None:
    text = GOOD.replace("horizon = 250", "horizon = 0\nwalls = [[10, 10]]").replace(
        "episodes = 10", "episodes = 10\nbogus = 1"
    )
    codes = {c for c, _ in errors_of(text)}
    assert {"T005", "T009", "T002"} <= codes


def test_spec_errors_are_reported(tmp_path: Path) -> None:
    (tmp_path / "bad.sa").write_text("var x : int [0, 5]\nregion A = y >= 1\nformula F A\n")
    with pytest.raises(TaskError) as info:
        parse_task(GOOD.replace("sequential.sa", "bad.sa"), "t.toml", base=tmp_path)
    assert info.value.diagnostics[0].code == "T007"
    assert "undeclared variable 'y'" in str(info.value)


def test_start_already_accepting_is_refused() -> None:
    task = parse_task(
        GOOD.replace("start = [10, 10]", "start = [23, 23]")
        .replace("sequential.sa", "reach.sa")
        .replace("[25, 25]", "[6, 6]")
        .replace("[23, 23]", "[5, 5]"),
        "t.toml",
        base=SPECS,
    )
    with pytest.raises(TaskError, match="already satisfies"):
        build_product(task)


def test_ascii_map_and_size_must_agree() -> None:
    text = GOOD.replace("size = [25, 25]", 'map = """\n..\nS.\n"""\nsize = [3, 3]')
    assert any(c == "T005" for c, _ in errors_of(text))
