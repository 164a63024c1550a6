"""docs/architecture.md against the tree: its layer table is tests/test_layers.py's, every
folder of sadsl/ has a row, and every path it names exists."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from test_layers import LAYERS, PART_LAYERS

_ROW = re.compile(r"^\| (\d+) \| (.+) \|$")
_PATH = re.compile(r"`(sadsl/[^`\s]*)`")


def _room_path(root: Path, room: str) -> str:
    """The path the doc writes for a room of LAYERS (``sadsl.rl`` -> ``sadsl/rl/``)."""
    if room == "sadsl":
        return "sadsl/__init__.py"
    rel = room.replace(".", "/")
    return f"{rel}/" if (root / rel).is_dir() else f"{rel}.py"


def _position(line: str, name: str) -> int:
    """Where the part ``name`` (a folder ``name/`` or a module ``name.py``) is named."""
    folder = line.find(f"`{name}/`")
    return folder if folder >= 0 else line.find(f"`{name}.py`")


def _section(text: str, title: str) -> str:
    return text.split(f"## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_the_layer_table_is_the_enforced_one(root: Path, docs: Path) -> None:
    text = (docs / "architecture.md").read_text(encoding="utf-8")
    rows = [_ROW.match(line) for line in _section(text, "Layers").splitlines()]
    table = [tuple(_PATH.findall(m.group(2))) for m in rows if m]
    assert [int(m.group(1)) for m in rows if m] == list(range(len(LAYERS)))
    assert table == [tuple(_room_path(root, r) for r in layer) for layer in LAYERS]
    for room, parts in PART_LAYERS.items():  # each part named, in the enforced order
        line = next(p for p in _section(text, "Layers").split("\n- ") if f"`{room[6:]}/`" in p)
        names = [p.rsplit(".", 1)[1] for layer in parts for p in layer]
        found = [
            line.find(f"`{n}/`") if f"`{n}/`" in line else line.find(f"`{n}.py`") for n in names
        ]
        assert -1 not in found and found == sorted(found), (room, names, found)


def test_every_folder_and_top_level_module_has_a_row(root: Path, docs: Path) -> None:
    text = _section((docs / "architecture.md").read_text(encoding="utf-8"), "What each folder does")
    named = {m.group(1) for m in re.finditer(r"^\| `(sadsl/[^`]+)` \|", text, re.M)}
    pkg = root / "sadsl"
    folders = {
        f"{d.relative_to(root).as_posix()}/"
        for d in pkg.rglob("*")
        if d.is_dir() and (d / "__init__.py").exists()
    } - {"sadsl/"}
    top = {f"sadsl/{p.name}" for p in pkg.glob("*.py")}
    missing = sorted((folders | top) - named)
    assert not missing, f"docs/architecture.md has no row for {missing}"
    assert not sorted(named - folders - top), "rows for paths that are no folder or module"


def test_every_path_named_exists(root: Path, docs: Path) -> None:
    text = (docs / "architecture.md").read_text(encoding="utf-8")
    paths = set(_PATH.findall(text))
    assert len(paths) > 30
    missing = sorted(p for p in paths if not (root / p.rstrip("/")).exists())
    assert not missing, f"docs/architecture.md names paths that do not exist: {missing}"


#: For each "where to add" recipe of the doc: the names it tells the reader to use, and the
#: module that must define each (a function, a class or an assignment at module level).
RECIPES: dict[str, dict[str, str]] = {
    "A reward method.": {
        "Method": "sadsl/rl/methods/base.py",
        "Constant": "sadsl/rl/methods/base.py",
        "register": "sadsl/rl/methods/__init__.py",
        "LEARNERS": "sadsl/rl/learners/factory.py",
    },
    "An environment.": {"EnvType": "sadsl/rl/envs/base.py"},
    "A statistic.": {
        "METRICS": "sadsl/experiments/analysis/metrics.py",
        "MethodSummary": "sadsl/experiments/analysis/aggregate.py",
        "metric_values": "sadsl/experiments/analysis/seedstats.py",
        "ESTIMATORS": "sadsl/experiments/analysis/statistics.py",
    },
    "A CLI command.": {
        "COMMANDS": "sadsl/commands/__init__.py",
        "add_option": "sadsl/commands/common.py",
        "add_options": "sadsl/commands/common.py",
    },
}
#: The names a registry or the CLI looks up in a module the reader writes: where it does.
LOOKED_UP = {
    "METHOD": "sadsl/rl/methods/__init__.py",
    "ENV_TYPE": "sadsl/rl/envs/__init__.py",
    "add_arguments": "sadsl/cli.py",
}


def _in_code(name: str, text: str) -> bool:
    """``name`` is a word of a code span of ``text`` (```METHOD = Method(...)```)."""
    return any(re.search(rf"\b{name}\b", span) for span in re.findall(r"`([^`]+)`", text))


def _defined(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            out.add(node.name)
        elif isinstance(node, ast.Assign):
            out.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
    return out


def test_every_recipe_names_what_the_code_defines(root: Path, docs: Path) -> None:
    text = _section((docs / "architecture.md").read_text(encoding="utf-8"), "Where to add things")
    parts = [p.strip() for p in text.split("\n\n")]
    paragraphs = {p.split("**", 2)[1]: p for p in parts if p.startswith("**")}
    assert set(paragraphs) == set(RECIPES), sorted(paragraphs)
    for title, names in RECIPES.items():
        for name, module in names.items():
            assert _in_code(name, paragraphs[title]), (title, name)
            assert name in _defined(root / module), f"{module} defines no {name}"
    for name, reader in LOOKED_UP.items():
        assert any(_in_code(name, p) for p in paragraphs.values()), name
        assert name in (root / reader).read_text(encoding="utf-8"), f"{reader} reads no {name}"
