"""Environments as finite MDPs: the record, its makers, and the ``[env] type`` registry.

* :class:`FiniteMDP` / :func:`finite_mdp`: any tabular environment as data.
* :class:`GridWorld`: the paper's slippery grid world (``type = "gridworld"``).
* Gymnasium toy-text models (``type = "gymnasium"``) built from ``env.unwrapped.P``.

Every module here that defines ``ENV_TYPE`` is an ``[env] type`` of task files
(:func:`env_types`), so adding an environment touches this package only.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from pathlib import Path

from .base import EnvType, Problems
from .gridworld import ACTION_NAMES, GridWorld, parse_ascii_map
from .mdp import FiniteMDP, LabelKind, MDPError, finite_mdp

_PACKAGE = __name__.removesuffix(".__init__")

__all__ = [
    "ACTION_NAMES",
    "EnvType",
    "FiniteMDP",
    "GridWorld",
    "LabelKind",
    "MDPError",
    "Problems",
    "env_types",
    "finite_mdp",
    "parse_ascii_map",
]


@functools.cache
def env_types() -> dict[str, EnvType]:
    """``[env] type`` name -> :class:`EnvType`, from every module that defines ``ENV_TYPE``."""
    found: dict[str, EnvType] = {}
    for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda m: m.name):
        module = importlib.import_module(f"{_PACKAGE}.{info.name}")
        env_type = getattr(module, "ENV_TYPE", None)
        if isinstance(env_type, EnvType):
            found[env_type.name] = env_type
    return found
