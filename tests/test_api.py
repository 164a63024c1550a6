"""The public Python API (``sadsl/__init__.py``): every name, whatever the access order.

Each order runs in a fresh interpreter: lazily loaded names and subpackage imports are
process-wide state, so a test in this process would see what earlier tests loaded.
"""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest
from paths import ROOT

import sadsl

SUBPACKAGES = ["compile", "render", "rl", "logic", "checks", "syntax", "gym", "experiments"]

_PROBE = """
import importlib, sys, types
import sadsl
assert "numpy" not in sys.modules, "import sadsl loaded numpy"
for step in {steps!r}:
    kind, name = step.split(":")
    if kind == "import":
        importlib.import_module("sadsl." + name)
    else:
        getattr(sadsl, name)
where = {{n: sadsl._LAZY.get(n) for n in sadsl.__all__}}
for name in sadsl.__all__:
    value = getattr(sadsl, name)
    assert not isinstance(value, types.ModuleType), (name, value)
    home = where[name]
    if home is not None:
        assert value is getattr(importlib.import_module(home), name), name
print("OK", len(sadsl.__all__))
"""


def _orders() -> dict[str, list[str]]:
    names = [f"get:{n}" for n in sadsl.__all__]
    imports = [f"import:{p}" for p in SUBPACKAGES]
    rng = random.Random(19)
    shuffled = [*names, *imports]
    rng.shuffle(shuffled)
    return {
        "forward": names,
        "reverse": names[::-1],
        "subpackages_first": [*imports, *names],
        "subpackages_last": [*names, *imports, *names],
        "to_dot_then_draw": ["get:to_dot", "get:draw"],
        "import_render_then_draw": ["import:render", "get:draw", "get:to_dot"],
        "shuffled": shuffled,
    }


ORDERS = _orders()


@pytest.mark.parametrize("order", sorted(ORDERS))
def test_every_public_name_in_any_order(order: str) -> None:
    code = _PROBE.format(steps=ORDERS[order])
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"OK {len(sadsl.__all__)}"


def test_import_sadsl_is_light() -> None:
    code = (
        "import sys, sadsl\n"
        "heavy = {'numpy', 'matplotlib', 'graphviz', 'gymnasium', 'numba'} & set(sys.modules)\n"
        "assert not heavy, heavy\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, timeout=120)


def test_draw_after_to_dot_draws(tmp_path: Path) -> None:
    """No public name is a subpackage's: ``sadsl.render`` is the package, ``sadsl.draw``
    the function, whatever was imported first."""
    code = (
        "import sys, types, sadsl\n"
        "c = sadsl.compile_spec(sadsl.load('specs/sequential.sa'))\n"
        "sadsl.to_dot(c)\n"
        "import sadsl.render.dot\n"
        "assert isinstance(sadsl.render, types.ModuleType)\n"
        f"sadsl.draw(c, {str(tmp_path / 'x.dot')!r})\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert "digraph" in (tmp_path / "x.dot").read_text()


def test_unknown_names_still_raise_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        sadsl.nope  # type: ignore[attr-defined]  # noqa: B018
    assert "draw" in sadsl.__all__


def test_no_public_name_is_a_subpackage_name() -> None:
    subpackages = {p.stem if p.is_file() else p.name for p in (ROOT / "sadsl").iterdir()}
    assert not subpackages & set(sadsl.__all__)


def test_no_module_imports_a_facade() -> None:
    """Only ``sadsl/__init__.py`` is a facade, and no module of the package imports it."""
    import ast

    for path in sorted((ROOT / "sadsl").rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        package = list(rel.parts[:-1])
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                base = package[: len(package) - node.level + 1] if node.level else []
                target = ".".join([*base, node.module] if node.module else base)
                modules = all(  # from .. import ir: the module sadsl.ir, not the facade
                    (ROOT / target.replace(".", "/") / a.name).is_dir()
                    or (ROOT / target.replace(".", "/") / f"{a.name}.py").is_file()
                    for a in node.names
                )
                assert modules or target not in {"sadsl", "sadsl.api"}, (str(rel), node.lineno)
            elif isinstance(node, ast.Import):
                assert not {a.name for a in node.names} & {"sadsl", "sadsl.api"}, str(rel)


def test_the_version_has_one_source() -> None:
    """pyproject.toml reads the version from sadsl/_version.py (hatch), so the installed
    distribution and ``sadsl.__version__`` agree."""
    import importlib.metadata
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["hatch"]["version"]["path"] == "sadsl/_version.py"
    assert importlib.metadata.version("sadsl") == sadsl.__version__
