"""The import rules of STYLE.md: data flows one way; lower layers never import higher ones.

    text -> syntax -> ir -> checks -> compile -> {render, export, rl} -> experiments
                                                                      -> serve (the playground)

``ir``, ``regions`` and ``errors`` know nothing of lark, numpy, graphviz or RL; only
``syntax/`` touches lark (the ``.sa`` and the HOA parsers); ``rl``
works from compiled tables: it never imports the parser, the public facade, ``render``,
``gym`` or ``experiments``; ``serve`` (the playground) sits on top, beside the CLI, and only
``sadsl.commands.serve`` imports it; heavy optional packages are imported lazily; and no two
modules of sadsl import each other, directly or through others.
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
    "sadsl.rl": {
        "sadsl.render",
        "sadsl.gym",
        "sadsl.experiments",
        "sadsl.syntax",
        "sadsl.api",
        "sadsl.commands",
        "sadsl.cli",
    },
    "sadsl.experiments": {"sadsl.gym", "sadsl.commands", "sadsl.cli"},
    "sadsl.gym": {"sadsl.experiments", "sadsl.commands", "sadsl.cli"},
    "sadsl.serve": {"sadsl.commands", "sadsl.cli", "sadsl.gym", "sadsl.notebook"},
    # HOA in and out: reading (parse, format rules, binding) sits below the checks, which call
    # it; only the public api (from_hoa, to_hoa) and the writer reach the checks or logic.
    "sadsl.interop": {"sadsl.rl", "sadsl.render", "sadsl.gym", "sadsl.experiments"},
    "sadsl.interop.hoa_format": {"sadsl.checks", "sadsl.compile", "sadsl.logic"},
    "sadsl.interop.hoa_rules": {"sadsl.checks", "sadsl.compile", "sadsl.logic"},
    "sadsl.interop.hoa_labels": {"sadsl.checks", "sadsl.compile", "sadsl.logic"},
    "sadsl.interop.hoa_bind": {"sadsl.checks", "sadsl.compile", "sadsl.logic"},
    "sadsl.interop.hoa_terminal": {"sadsl.checks", "sadsl.compile", "sadsl.logic"},
    "sadsl.interop.hoa_atoms": {"sadsl.checks", "sadsl.compile"},
    "sadsl.interop.hoa_write": {"sadsl.checks", "sadsl.compile"},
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
    "sadsl.logic.robustness": {"numpy"},  # STL robustness is numpy; sadsl.logic stays light
    "sadsl.syntax": {"lark"},
    "sadsl.interop": set(),
    "sadsl.support": set(),
    # the playground's server is the standard library's: nothing else at module level
    "sadsl.serve": {"http", "multiprocessing", "socket", "tomllib", "traceback", "urllib"},
}
HEAVY = {
    "matplotlib",
    "gymnasium",
    "graphviz",
    "numba",
    "tqdm",
    "scipy",
    "dask",
    "distributed",
    "dask_jobqueue",
}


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
    layers = [k for k in THIRD_PARTY_TOP_LEVEL if name == k or name.startswith(k + ".")]
    for layer in sorted(layers, key=len)[-1:]:  # the most specific rule applies
        allowed = THIRD_PARTY_TOP_LEVEL[layer]
        if True:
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
                "stat",
                "numbers",
                "sys",
                "tomllib",
                "unicodedata",
            }
            assert third <= allowed | stdlib, (
                f"{name} imports {sorted(third - allowed - stdlib)} at module level"
            )
    heavy_top = {m.split(".")[0] for m in top} & HEAVY
    # sadsl.gym is the optional Gymnasium integration itself; numba loads behind a guard.
    if name not in ("sadsl.rl.learners.jit",) and not name.startswith("sadsl.gym"):
        assert not heavy_top, f"{name} imports {sorted(heavy_top)} at module level"


def test_only_the_serve_command_imports_the_playground() -> None:
    for name, path in MODULES:
        everywhere, _ = imports(path, name)
        if any(m == "sadsl.serve" or m.startswith("sadsl.serve.") for m in everywhere):
            assert name.startswith("sadsl.serve") or name == "sadsl.commands.serve", name


def test_only_syntax_imports_lark() -> None:
    for name, path in MODULES:
        everywhere, _ = imports(path, name)
        if any(m == "lark" or m.startswith("lark.") for m in everywhere):
            assert name.startswith("sadsl.syntax"), name


def _runtime_imports(path: Path, name: str) -> set[str]:
    """The sadsl modules a file imports when it runs (not under ``if TYPE_CHECKING``),
    anywhere in the file (lazy imports inside functions count: they are part of the design)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    type_only: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                type_only.update(id(n) for n in ast.walk(sub))
    known = {m for m, _ in MODULES}
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in type_only or not isinstance(node, ast.Import | ast.ImportFrom):
            continue
        for mod in imports_of_stmt(node, package):
            if isinstance(node, ast.ImportFrom):
                # "from . import x" may name a submodule
                for alias in node.names:
                    if f"{mod}.{alias.name}" in known:
                        out.add(f"{mod}.{alias.name}")
            if mod in known:
                out.add(mod)
    return {m for m in out if m != name}


def test_no_import_cycles() -> None:
    """Every strongly connected component of sadsl's import graph is a single module."""
    import networkx as nx

    graph = nx.DiGraph()
    for name, path in MODULES:
        graph.add_node(name)
        for target in _runtime_imports(path, name):
            # a package imports its parent's __init__ implicitly; that is not a design edge
            if not name.startswith(target + "."):
                graph.add_edge(name, target)
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"
