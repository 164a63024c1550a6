"""The reward-method registry: one module per method, read by every consumer."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sadsl
from sadsl.cli import build_parser
from sadsl.rl.methods import get_method, method_names, methods

ROOT = Path(__file__).resolve().parents[1]


def test_the_registry_lists_every_method_module_in_display_order() -> None:
    modules = sorted(p.stem for p in (ROOT / "sadsl/rl/methods").glob("*.py"))
    assert sorted(method_names()) == [m for m in modules if m not in ("__init__", "base")]
    assert method_names() == ("symbolic", "sparse", "lavaei", "taumdp")
    assert sadsl.method_names() == method_names()
    with pytest.raises(sadsl.TaskError, match="unknown method 'shaped'") as info:
        get_method("shaped")
    assert "methods are symbolic, sparse, lavaei, taumdp" in str(info.value)


def test_the_docs_and_the_cli_read_the_registry() -> None:
    tasks_md = (ROOT / "docs" / "tasks.md").read_text()
    for name, m in methods().items():
        assert f"* `{name}`: {m.summary}" in tasks_md, name
    train = build_parser()._subparsers._group_actions[0].choices["train"]  # type: ignore[union-attr]
    method = next(a for a in train._actions if a.dest == "method")
    assert tuple(method.choices) == method_names()


def test_potentials_are_the_papers(tmp_path: Path) -> None:
    """D4.2/D4.3: P = Phi for symbolic, 0 for sparse, -Phi_kappa(q) for lavaei."""
    c = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "sequential.sa"))
    cfg = sadsl.TrainConfig()
    sym = get_method("symbolic").potentials(c, cfg)  # type: ignore[misc]
    assert (sym.phi_weight, sym.accept, sym.worst) == (1.0, 0.0, c.phi_rej)
    assert sym.at(0, 84.0) == 84.0
    sparse = get_method("sparse").potentials(c, cfg)  # type: ignore[misc]
    assert sparse.at(0, 84.0) == 0.0 and sparse.fail("reject") == 0.0
    lav = get_method("lavaei").potentials(c, cfg)  # type: ignore[misc]
    assert np.allclose(lav.location, [-0.0, -1 / 6, -1 / 3, -1.0]) and lav.accept == -1.0
    assert not get_method("taumdp").shapes_the_product


def test_listing_the_methods_imports_no_numpy() -> None:
    code = (
        "import sys\nimport sadsl.rl.methods as m\nm.method_names()\nprint('numpy' in sys.modules)"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.stdout.strip() == "False", run.stderr
