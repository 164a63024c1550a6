"""The checkout's paths, for every test: ``from paths import ROOT, SPECS`` (tests/ is on
``sys.path``, see conftest.py), or the fixtures of the same names in conftest.py."""

from __future__ import annotations

from pathlib import Path

__all__ = ["DOCS", "GOLDEN", "GOLDEN_COMPILED", "GOLDEN_DOT", "PKG", "ROOT", "SPECS"]

ROOT = Path(__file__).resolve().parents[1]  # the checkout
PKG = ROOT / "sadsl"
SPECS = ROOT / "specs"
DOCS = ROOT / "docs"
GOLDEN = ROOT / "tests" / "golden"
GOLDEN_COMPILED = GOLDEN / "compiled"
GOLDEN_DOT = GOLDEN / "dot"
