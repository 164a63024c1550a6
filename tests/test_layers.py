"""The import rules of STYLE.md: data flows one way; lower layers never import higher ones.

    text -> syntax -> ir -> checks -> compile -> {render, export, rl}

``ir``, ``regions`` and ``errors`` know nothing of lark, numpy, graphviz or RL; only
``syntax/parser.py`` and ``syntax/messages.py`` / ``transformer.py`` touch lark; ``rl``
never imports ``render`` or ``gym``; heavy optional packages are imported lazily.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "sadsl"

# module (or package prefix) -> sadsl modules it must not import (at any depth of the file)
FORBIDDEN: dict[str, set[str]] = {
    "sadsl.ir": {
        "sadsl.syntax",
        "sadsl.checks",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
        "sadsl.gym",
        "sadsl.logic",
    },
    "sadsl.errors": {
        "sadsl.ir",
        "sadsl.syntax",
        "sadsl.checks",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
    },
    "sadsl.regions": {
        "sadsl.syntax",
        "sadsl.checks",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
        "sadsl.gym",
    },
    "sadsl.boxes": {
        "sadsl.ir",
        "sadsl.regions",
        "sadsl.syntax",
        "sadsl.checks",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
        "sadsl.gym",
    },
    "sadsl.syntax": {
        "sadsl.checks",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
        "sadsl.gym",
        "sadsl.logic",
    },
    "sadsl.checks": {"sadsl.compile", "sadsl.rl", "sadsl.render", "sadsl.gym"},
    "sadsl.logic": {"sadsl.compile", "sadsl.rl", "sadsl.render", "sadsl.gym", "sadsl.checks"},
    "sadsl.compile": {"sadsl.rl", "sadsl.render", "sadsl.gym"},
    "sadsl.render": {"sadsl.gym"},
    "sadsl.rl": {"sadsl.render", "sadsl.gym", "sadsl.experiments"},
    "sadsl.support": {
        "sadsl.ir",
        "sadsl.syntax",
        "sadsl.checks",
        "sadsl.logic",
        "sadsl.compile",
        "sadsl.rl",
        "sadsl.render",
        "sadsl.gym",
        "sadsl.experiments",
    },
}
THIRD_PARTY_TOP_LEVEL = {  # packages that may be imported at module level, per layer
    "sadsl.ir": set(),
    "sadsl.errors": set(),
    "sadsl.regions": set(),
    "sadsl.boxes": set(),
    "sadsl.checks": set(),
    "sadsl.logic": set(),
    "sadsl.syntax": {"lark"},
    "sadsl.support": set(),
}
HEAVY = {"matplotlib", "gymnasium", "graphviz", "numba", "tqdm"}


def modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out.append((".".join(parts), path))
    return out


def imports(path: Path, name: str) -> tuple[set[str], set[str]]:
    """(every module imported anywhere in the file, those imported at module level)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    everywhere: set[str] = set()
    top: set[str] = set()
    for node in ast.walk(tree):
        found: list[str] = []
        if isinstance(node, ast.Import):
            found = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found = [mod]
        everywhere.update(found)
    for node in tree.body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            top.update(imports_of_stmt(node, package))
    return everywhere, top


def imports_of_stmt(node: ast.Import | ast.ImportFrom, package: str) -> set[str]:
    if isinstance(node, ast.Import):
        return {a.name for a in node.names}
    if node.level:
        base = package.split(".")
        base = base[: len(base) - (node.level - 1)]
        return {".".join(base + ([node.module] if node.module else []))}
    return {node.module or ""}


MODULES = modules()


@pytest.mark.parametrize(("name", "path"), MODULES, ids=[m for m, _ in MODULES])
def test_import_rules(name: str, path: Path) -> None:
    everywhere, top = imports(path, name)
    for layer, banned in FORBIDDEN.items():
        if name == layer or name.startswith(layer + "."):
            bad = {m for m in everywhere for b in banned if m == b or m.startswith(b + ".")}
            assert not bad, f"{name} imports {sorted(bad)}"
    for layer, allowed in THIRD_PARTY_TOP_LEVEL.items():
        if name == layer or name.startswith(layer + "."):
            third = {
                m.split(".")[0] for m in top if not m.startswith("sadsl") and m != "__future__"
            }
            stdlib = {
                "abc",
                "collections",
                "dataclasses",
                "difflib",
                "fractions",
                "functools",
                "itertools",
                "json",
                "math",
                "re",
                "typing",
                "importlib",
                "pathlib",
                "contextlib",
                "enum",
                "os",
                "errno",
                "tempfile",
                "gc",
                "contextvars",
                "threading",
            }
            assert third <= allowed | stdlib, (
                f"{name} imports {sorted(third - allowed - stdlib)} at module level"
            )
    heavy_top = {m.split(".")[0] for m in top} & HEAVY
    # sadsl.gym is the optional Gymnasium integration itself; numba loads behind a guard.
    if name not in ("sadsl.rl.engine_numba",) and not name.startswith("sadsl.gym"):
        assert not heavy_top, f"{name} imports {sorted(heavy_top)} at module level"


def test_only_syntax_imports_lark() -> None:
    for name, path in MODULES:
        everywhere, _ = imports(path, name)
        if any(m == "lark" or m.startswith("lark.") for m in everywhere):
            assert name.startswith("sadsl.syntax"), name
