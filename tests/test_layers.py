"""The import rules of STYLE.md: data flows one way; no module imports a layer above its own.

    errors -> support -> ir -> {syntax, regions} -> {logic, symbolic} -> checks -> compile
        -> {render, interop, rl} -> {gym, experiments} -> {serve, sadsl} -> commands -> cli

:data:`LAYERS` lists the rooms of the package from the bottom up; a module may import its
own room and the rooms of lower layers, never a room beside it (a sibling) nor one above
it.  Every import counts, with no exception: at module level, inside a function (a lazy
import is part of the design) and under ``if TYPE_CHECKING`` (a type is a dependency too).
Inside ``rl/`` and ``experiments/`` the same rule holds for their parts
(:data:`PART_LAYERS`: the reward methods are a leaf, the sweep and the analysis sit on
the single run).  Only ``syntax/`` touches lark, only the ``serve`` command imports the
playground, heavy optional packages load lazily, and no two modules import each other,
directly or through others.  docs/architecture.md draws the same map.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest
from paths import PKG

#: The rooms of sadsl, one tuple per layer, from the bottom up.  The rooms of one layer are
#: siblings: neither imports the other.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("sadsl._version", "sadsl.errors"),
    ("sadsl.support",),
    ("sadsl.ir", "sadsl.schemas"),
    ("sadsl.syntax", "sadsl.regions"),
    ("sadsl.logic", "sadsl.symbolic"),
    ("sadsl.checks",),
    ("sadsl.compile",),
    ("sadsl.render", "sadsl.interop", "sadsl.rl"),
    ("sadsl.gym", "sadsl.experiments"),
    ("sadsl.serve", "sadsl"),  # the playground; the one public facade (sadsl/__init__.py)
    ("sadsl.commands",),
    ("sadsl.cli",),
    ("sadsl.__main__",),
)
#: The parts of a room, from the bottom up (the same rule one level down); the room's
#: ``__init__`` stands above its parts.
PART_LAYERS: dict[str, tuple[tuple[str, ...], ...]] = {
    "sadsl.rl": (
        ("sadsl.rl.methods", "sadsl.rl.envs"),
        ("sadsl.rl.tasks",),
        ("sadsl.rl.product",),
        ("sadsl.rl.rewards",),
        ("sadsl.rl.learners",),
        ("sadsl.rl.solving",),
    ),
    "sadsl.experiments": (
        ("sadsl.experiments.limits",),
        ("sadsl.experiments.progress",),
        ("sadsl.experiments.run",),
        ("sadsl.experiments.sweep", "sadsl.experiments.bench"),
        ("sadsl.experiments.analysis",),
    ),
}
THIRD_PARTY_TOP_LEVEL = {  # packages that may be imported at module level, per layer
    "sadsl.ir": set(),
    "sadsl.errors": set(),
    "sadsl.regions": set(),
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
STDLIB = {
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


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = modules()


def _imported(node: ast.Import | ast.ImportFrom, package: str) -> list[str]:
    """The modules one import statement names (``from pkg import x``: ``pkg.x`` where it is
    a module of sadsl, and ``pkg`` unless every name is a module)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level:
        base = package.split(".")
        base = base[: len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
    submodules = [f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in MODULES]
    if len(submodules) == len(node.names):  # from . import ir: the module ir, not the package
        return submodules
    return [mod, *submodules]


def _named_imports(tree: ast.Module) -> set[str]:
    """Modules imported by name at run time: ``importlib.import_module("sadsl.x")`` with a
    literal name, and the values of a lazy-attribute table (``_LAZY = {"name": "sadsl.x"}``)."""
    out: set[str] = set()
    for node in ast.walk(tree):
        call = isinstance(node, ast.Call) and ast.unparse(node.func).endswith("import_module")
        if call and node.args and isinstance(node.args[0], ast.Constant):
            out.add(str(node.args[0].value))
        targets = node.targets if isinstance(node, ast.Assign) else []
        if any(isinstance(t, ast.Name) and t.id == "_LAZY" for t in targets):
            assert isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict)
            out.update(str(v.value) for v in node.value.values if isinstance(v, ast.Constant))
    return {m for m in out if m == "sadsl" or m.startswith("sadsl.")}


def imports(name: str) -> tuple[set[str], set[str]]:
    """(every module the file imports, anywhere and of any kind: statements, lazy tables
    and ``import_module``; those imported by statements at module level)."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    everywhere = {
        m
        for node in ast.walk(tree)
        if isinstance(node, ast.Import | ast.ImportFrom)
        for m in _imported(node, package)
    } | _named_imports(tree)
    top = {
        m
        for node in tree.body
        if isinstance(node, ast.Import | ast.ImportFrom)
        for m in _imported(node, package)
    }
    return everywhere, top


def sadsl_imports(name: str) -> set[str]:
    """The modules of sadsl that ``name`` imports (the nearest existing module of a dotted
    name); a package named explicitly (``from .. import X``) is its ``__init__``."""
    out = set()
    for m in imports(name)[0]:
        if m != "sadsl" and not m.startswith("sadsl."):
            continue
        while m not in MODULES and "." in m:
            m = m.rsplit(".", 1)[0]
        if m != name:
            out.add(m)
    return out


def _place(name: str, layers: tuple[tuple[str, ...], ...]) -> tuple[int, str] | None:
    """(layer index, room) of ``name``: its longest matching room (the facade ``sadsl``
    only itself); a room's own ``__init__`` given parts stands above them all."""
    for room, parts in PART_LAYERS.items():
        if layers is parts and name == room:
            return len(parts), room
    found = [
        (len(room), i, room)
        for i, layer in enumerate(layers)
        for room in layer
        if name == room or (room != "sadsl" and name.startswith(room + "."))
    ]
    if not found:
        return None
    _, i, room = max(found)
    return i, room


def _violation(source: str, target: str, layers: tuple[tuple[str, ...], ...]) -> str | None:
    a, b = _place(source, layers), _place(target, layers)
    if a is None or b is None or a[1] == b[1]:
        return None
    if b[0] > a[0]:
        return f"{source} (layer {a[0]}) imports {target}, a layer above (layer {b[0]})"
    if b[0] == a[0]:
        return f"{source} imports its sibling {target} ({a[1]} and {b[1]} share layer {a[0]})"
    return None


def test_every_module_has_a_room() -> None:
    homeless = [m for m in MODULES if _place(m, LAYERS) is None]
    assert not homeless, f"add these to LAYERS: {homeless}"
    for room, parts in PART_LAYERS.items():
        inside = [m for m in MODULES if m.startswith(room + ".")]
        assert inside and all(_place(m, parts) for m in inside), (room, inside)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_import_points_up_or_sideways(name: str) -> None:
    problems = []
    for target in sorted(sadsl_imports(name)):
        problems.append(_violation(name, target, LAYERS))
        for room, parts in PART_LAYERS.items():
            if name.startswith(room + ".") and target.startswith(room + "."):
                problems.append(_violation(name, target, parts))
    assert not [p for p in problems if p], [p for p in problems if p]


def test_the_layer_rule_refuses_what_it_should() -> None:
    """The rule itself, on made-up arrows: up, sideways, within a room's parts."""
    assert _violation("sadsl.rl.product", "sadsl.gym.envs", LAYERS)  # up
    assert _violation("sadsl.rl.product", "sadsl.render.dot", LAYERS)  # a sibling
    assert _violation("sadsl.experiments.run", "sadsl", LAYERS)  # the facade
    assert _violation("sadsl.rl.methods.base", "sadsl.rl.tasks", PART_LAYERS["sadsl.rl"])
    assert _violation("sadsl.rl.methods.base", "sadsl.rl", PART_LAYERS["sadsl.rl"])  # its __init__
    assert _place("sadsl.newthing", LAYERS) is None  # a room of its own must be listed
    assert not _violation("sadsl.rl.tasks.files", "sadsl.rl.methods", PART_LAYERS["sadsl.rl"])
    assert not _violation("sadsl.gym.envs", "sadsl.rl.envs", LAYERS)
    assert not _violation("sadsl.checks.base", "sadsl.checks.collector", LAYERS)  # one room
    from_ir = ast.parse("from .. import ir").body[0]
    from_root = ast.parse("from .. import draw").body[0]
    assert isinstance(from_ir, ast.ImportFrom) and isinstance(from_root, ast.ImportFrom)
    assert _imported(from_ir, "sadsl.logic") == ["sadsl.ir"]  # a module, not the facade
    assert _imported(from_root, "sadsl.logic") == ["sadsl"]  # a name of the facade


@pytest.mark.parametrize("name", sorted(MODULES))
def test_third_party_imports(name: str) -> None:
    _, top = imports(name)
    layers = [k for k in THIRD_PARTY_TOP_LEVEL if name == k or name.startswith(k + ".")]
    for layer in sorted(layers, key=len)[-1:]:  # the most specific rule applies
        third = {m.split(".")[0] for m in top if not m.startswith("sadsl") and m != "__future__"}
        allowed = THIRD_PARTY_TOP_LEVEL[layer] | STDLIB
        assert third <= allowed, f"{name} imports {sorted(third - allowed)} at module level"
    heavy_top = {m.split(".")[0] for m in top} & HEAVY
    # sadsl.gym is the optional Gymnasium integration itself; numba loads behind a guard.
    if name not in ("sadsl.rl.learners.jit",) and not name.startswith("sadsl.gym"):
        assert not heavy_top, f"{name} imports {sorted(heavy_top)} at module level"


def test_only_the_serve_command_imports_the_playground() -> None:
    for name in MODULES:
        if any(m == "sadsl.serve" or m.startswith("sadsl.serve.") for m in imports(name)[0]):
            assert name.startswith("sadsl.serve") or name == "sadsl.commands.serve", name


def test_only_syntax_imports_lark() -> None:
    for name in MODULES:
        if any(m == "lark" or m.startswith("lark.") for m in imports(name)[0]):
            assert name.startswith("sadsl.syntax"), name


def test_no_import_cycles() -> None:
    """Every strongly connected component of sadsl's import graph (every import, type-only
    and lazy ones included) is a single module."""
    graph = nx.DiGraph()
    for name in MODULES:
        graph.add_node(name)
        graph.add_edges_from((name, target) for target in sadsl_imports(name))
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"
