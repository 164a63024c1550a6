"""docs/architecture.md against the tree: its layer table is tests/test_layers.py's, every
folder of sadsl/ has a row, and every path it names exists."""

from __future__ import annotations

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
