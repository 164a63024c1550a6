"""The reward-method registry: every module here that defines ``METHOD`` is a method.

The rewards, the learners, the Gymnasium shaping, the task loader, the task schema and
the CLI's choices all read this registry, so adding a method touches one module (plus its
tests and the docs' tables): a module here, or, inside one Python process (not the CLI,
nor the spawned workers of a sweep), one of your own that calls :func:`register`.  A method declares
its own constants (:class:`Constant`): the task files' ``[train]`` and the Gymnasium
wrappers' keywords accept them with no other change.  Method modules import numpy lazily:
listing the methods (``sadsl train --help``) stays light.

>>> method_names()
('symbolic', 'sparse', 'lavaei', 'taumdp')
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from pathlib import Path

from ...errors import TaskError
from .base import Constant, Method, Potentials, Settings, shaped_reward

_PACKAGE = __name__.removesuffix(".__init__")

__all__ = [
    "Constant",
    "Method",
    "Potentials",
    "Settings",
    "get_method",
    "method_names",
    "methods",
    "register",
    "shaped_reward",
    "unregister",
]

#: Methods added by :func:`register`, by name.
_REGISTERED: dict[str, Method] = {}


@functools.cache
def _bundled() -> tuple[Method, ...]:
    found: list[Method] = []
    for info in pkgutil.iter_modules([str(Path(__file__).parent)]):
        if info.name == "base":
            continue
        method = getattr(importlib.import_module(f"{_PACKAGE}.{info.name}"), "METHOD", None)
        if isinstance(method, Method):
            found.append(method)
    return tuple(found)


def methods() -> dict[str, Method]:
    """name -> :class:`Method`, in display order (``rank``)."""
    found = [*_bundled(), *_REGISTERED.values()]
    return {m.name: m for m in sorted(found, key=lambda m: (m.rank, m.name))}


def register(method: Method) -> Method:
    """Add ``method`` to the registry (a module of your own: ``METHOD = register(Method(
    ...))``); its name must be new, and so must its constants' names."""
    if not isinstance(method, Method):
        raise TypeError(f"register() takes a Method, got {method!r}")
    known = methods()
    if method.name in known:
        raise ValueError(f"a method called {method.name!r} is registered already")
    taken = {c.name for m in known.values() for c in m.constants}
    clash = [c.name for c in method.constants if c.name in taken]
    if clash:
        raise ValueError(f"method {method.name!r}: constant(s) {clash} belong to another method")
    _REGISTERED[method.name] = method
    return method


def unregister(name: str) -> None:
    """Remove a method added by :func:`register` (the bundled ones stay)."""
    _REGISTERED.pop(name, None)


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
