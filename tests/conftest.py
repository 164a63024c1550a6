"""Shared test configuration: tests/ on ``sys.path`` (strategies.py, paths.py, ...) and the
checkout's paths as fixtures (``root``, ``specs``, ``docs``)."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import paths


@pytest.fixture
def root() -> Path:
    """The checkout's root directory."""
    return paths.ROOT


@pytest.fixture
def specs() -> Path:
    """``specs/``: the example specs and the paper's four tasks."""
    return paths.SPECS


@pytest.fixture
def docs() -> Path:
    """``docs/``."""
    return paths.DOCS
