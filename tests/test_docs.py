"""Every code block in README.md and docs/ runs.

* ```python blocks run in order, one namespace per file, from the repository root;
* ```sa blocks must pass ``sadsl check`` (``<!-- expect-error -->`` before a block: must fail);
* ```console blocks: each ``$ command`` line runs from the repository root and must exit 0
  (``<!-- exit N -->`` before the block: must exit N); the lines that follow a command are
  exactly what it prints, but for the marks of varying text described in
  ``tests/doc_console.py`` (``…`` for a timing or a path).  Each block is one test, named
  after its file and line; blocks that run an RL command (solve, train, experiment,
  bench) carry the ``rl`` mark: ``pytest tests/test_docs.py -m rl`` re-checks only them;
* ```toml blocks must be valid TOML.

Other blocks (```text, ```bash for set-up commands) are illustrations.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest
from doc_console import mismatch, normalise
from paths import ROOT

from sadsl.checks import analyse
from sadsl.errors import SadslError
from sadsl.syntax import parse

DOCS = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
_FENCE = re.compile(r"^```(\w*)\s*$")
_MARK = re.compile(r"<!--\s*(expect-error|exit\s+(\d+))\s*-->")


@dataclass
class Block:
    lang: str
    text: str
    line: int
    marker: str | None


def blocks(path: Path) -> list[Block]:
    out: list[Block] = []
    lines = path.read_text(encoding="utf-8").split("\n")
    i = 0
    marker: str | None = None
    while i < len(lines):
        m = _MARK.search(lines[i])
        if m:
            marker = m.group(1)
        fence = _FENCE.match(lines[i])
        if fence and fence.group(1):
            lang, start = fence.group(1), i + 1
            j = start
            while j < len(lines) and lines[j].strip() != "```":
                j += 1
            out.append(Block(lang, "\n".join(lines[start:j]) + "\n", start + 1, marker))
            marker = None
            i = j
        i += 1
    return out


def _ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(ROOT)) for p in paths]


def test_readme_starts_with_the_two_commands_and_ci_runs_the_second() -> None:
    readme = (ROOT / "README.md").read_text().split("\n")
    first_block = blocks(ROOT / "README.md")[0]
    assert readme[0].startswith("# ") and first_block.lang == "bash"
    install, tests = [line.split("#")[0].strip() for line in first_block.text.strip().split("\n")]
    assert "pip install" in install and "sadsl experiment" in install
    assert "pip install" in tests and "pytest" in tests
    test_command = tests.split("&&")[-1].strip()
    ci = (ROOT / ".ci" / "run").read_text().strip().split("\n")
    assert ci[-1].strip() == test_command


def test_docs_exist() -> None:
    names = {p.name for p in DOCS}
    for required in (
        "README.md",
        "tutorial.md",
        "language.md",
        "errors.md",
        "experiments.md",
        "tasks.md",
        "compiled-format.md",
    ):
        assert required in names, required


@pytest.mark.parametrize("path", DOCS, ids=_ids(DOCS))
def test_sa_and_toml_blocks(path: Path) -> None:
    for b in blocks(path):
        where = f"{path.name}:{b.line}"
        if b.lang == "sa":
            try:
                errors = [
                    d for d in analyse(parse(b.text, where)).diagnostics if d.severity == "error"
                ]
            except SadslError as exc:
                errors = list(exc.diagnostics)
            if b.marker == "expect-error":
                assert errors, f"{where}: expected an error"
            else:
                assert not errors, f"{where}: {errors}"
        elif b.lang == "toml":
            tomllib.loads(b.text)


@pytest.mark.parametrize("path", DOCS, ids=_ids(DOCS))
def test_python_blocks(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code = [b for b in blocks(path) if b.lang == "python"]
    if not code:
        pytest.skip("no python blocks")
    monkeypatch.chdir(ROOT)
    namespace: dict[str, object] = {"__name__": f"docs_{path.stem}"}
    for b in code:
        exec(compile(b.text, f"{path.name}:{b.line}", "exec"), namespace)


def _console(block: Block) -> list[tuple[str, list[str]]]:
    steps: list[tuple[str, list[str]]] = []
    for line in block.text.splitlines():
        if line.startswith("$ "):
            steps.append((line[2:], []))
        elif steps:
            steps[-1][1].append(line)
    return steps


RL_COMMANDS = {"solve", "train", "experiment", "bench"}


def _console_cases() -> list[object]:
    cases = []
    for path in DOCS:
        for b in blocks(path):
            if b.lang != "console":
                continue
            words = {shlex.split(c)[1] for c, _ in _console(b) if c.startswith("sadsl ")}
            marks = [pytest.mark.rl] if words & RL_COMMANDS else []
            cases.append(pytest.param(path, b, id=f"{path.name}:{b.line}", marks=marks))
    return cases


def test_docs_have_console_blocks() -> None:
    """The checker below must have something to check (it once found nothing)."""
    ids = {c.id for c in _console_cases()}  # type: ignore[attr-defined]
    assert any(i.startswith("README.md:") for i in ids)
    assert any(i.startswith("tutorial.md:") for i in ids)


@pytest.mark.parametrize(("path", "block"), _console_cases())
def test_console_block(path: Path, block: Block, tmp_path: Path) -> None:
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
        "PYTHONUNBUFFERED": "1",  # stdout and stderr interleave as on a terminal
    }
    want = int(block.marker.split()[1]) if block.marker and block.marker.startswith("exit") else 0
    for command, expected in _console(block):
        argv = [a.replace("/tmp/", f"{tmp_path}/") for a in shlex.split(command)]
        if argv[0] == "sadsl":
            argv = [sys.executable, "-m", "sadsl", *argv[1:]]
        done = subprocess.run(
            argv,
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            timeout=900,  # a hang guard
        )
        printed = done.stdout.replace(str(tmp_path), "/tmp")
        where = f"{path.name}:{block.line}: $ {command}"
        assert done.returncode == want, f"{where}: exit {done.returncode}\n{printed}"
        problem = mismatch(normalise("\n".join(expected)), normalise(printed))
        assert problem is None, f"{where}: {problem}\n--- printed:\n{printed}"


@pytest.mark.parametrize(
    ("expected", "actual", "ok"),
    [
        (["a", "b"], ["a", "b"], True),
        (["a", "b"], ["a", "b", "c"], False),
        (["a"], ["a", "b"], False),
        (["a", "…"], ["a", "b", "c"], True),
        (["…", "c"], ["a", "b", "c"], True),
        (["a", "…", "d"], ["a", "d"], True),
        (["took … s"], ["took 0.31 s"], True),
        (["took … s"], ["took 0.31 ms"], False),
        (["p* = 1.000000 (… ms)"], ["p* = 0.999000 (3 ms)"], False),
        (["x (…)"], ["x (a) b"], False),
        (["final exact acceptance"], ["final exact acceptance 0.9997"], False),
    ],
)
def test_console_matching(expected: list[str], actual: list[str], ok: bool) -> None:
    assert (mismatch(expected, actual) is None) == ok
    assert normalise("a  \n\n  \nb\n") == ["a", "b"]
