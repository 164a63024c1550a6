"""The examples in the modules' docstrings run (STYLE.md: doctested table modules)."""

from __future__ import annotations

import doctest
import importlib

import pytest
from paths import ROOT

MODULES = sorted(
    ".".join(p.relative_to(ROOT).with_suffix("").parts)
    for p in (ROOT / "sadsl").rglob("*.py")
    if ">>>" in p.read_text(encoding="utf-8")
)


def test_the_table_modules_have_examples() -> None:
    for name in ("potential", "phi_sym", "normalize", "tables", "lavaei"):
        assert f"sadsl.compile.{name}" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0
