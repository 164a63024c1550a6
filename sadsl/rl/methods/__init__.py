"""The reward-method registry: every module here that defines ``METHOD`` is a method.

The rewards, the learners, the Gymnasium shaping, the CLI's choices and the docs' list all
read this registry, so adding a method touches one module (plus its tests).  Method
modules import numpy lazily: listing the methods (``sadsl train --help``) stays light.

>>> method_names()
('symbolic', 'sparse', 'lavaei', 'taumdp')
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from pathlib import Path

from ...errors import TaskError
from .base import Method, Potentials, shaped_reward

_PACKAGE = __name__.removesuffix(".__init__")

__all__ = ["Method", "Potentials", "get_method", "method_names", "methods", "shaped_reward"]


@functools.cache
def methods() -> dict[str, Method]:
    """name -> :class:`Method`, in display order (``rank``)."""
    found: list[Method] = []
    for info in pkgutil.iter_modules([str(Path(__file__).parent)]):
        if info.name == "base":
            continue
        method = getattr(importlib.import_module(f"{_PACKAGE}.{info.name}"), "METHOD", None)
        if isinstance(method, Method):
            found.append(method)
    return {m.name: m for m in sorted(found, key=lambda m: (m.rank, m.name))}


def method_names() -> tuple[str, ...]:
    """Every method's name, in display order."""
    return tuple(methods())


def get_method(name: str) -> Method:
    """The method called ``name``; a :class:`~sadsl.errors.TaskError` (T005) names the others."""
    found = methods().get(name) if isinstance(name, str) else None
    if found is None:
        raise TaskError.single(
            "T005", f"unknown method {name!r}", None, "methods are " + ", ".join(methods())
        )
    return found
