"""Notebook displays, registered from above: lower layers ask, ``render.notebook`` answers.

``Spec`` (in ``ir``) and ``CompiledSpec`` (in ``compile``) may not import the printer or
Graphviz, which live above them; their ``_repr_*_`` methods call :func:`show`, and
:mod:`sadsl.render.notebook` (imported by ``import sadsl``) registers the functions that print
and draw.  Without a registered display :func:`show` returns None and the plain ``repr``
is used.

>>> register("example", lambda obj: f"<b>{obj}</b>")
>>> show("example", 3)
'<b>3</b>'
>>> show("nothing", 3) is None
True
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["register", "show"]

_DISPLAYS: dict[str, Callable[[Any], Any]] = {}


def register(kind: str, display: Callable[[Any], Any]) -> None:
    """Use ``display(obj)`` for the notebook display ``kind``."""
    _DISPLAYS[kind] = display


def show(kind: str, obj: object) -> Any:
    """The registered display of ``obj``, or None."""
    display = _DISPLAYS.get(kind)
    return display(obj) if display is not None else None
