"""What an environment type provides to task files: its ``[env]`` reader, as a record.

A module of :mod:`sadsl.rl.envs` that defines ``ENV_TYPE = EnvType(...)`` adds an
``[env] type = "..."`` to task files; nothing else needs to change.  The reader turns the
``[env]`` table into a :class:`~sadsl.rl.envs.mdp.FiniteMDP`, reporting every problem
through :class:`Problems` (positioned at the offending key by the task-file loader).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from .mdp import FiniteMDP

__all__ = ["EnvType", "Problems", "int_pair", "is_int", "is_number"]


class Problems(Protocol):
    """Collects the problems of one ``[env]`` table (``key`` None: the table itself)."""

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        """Report one problem with ``[env] key``."""


@dataclass(frozen=True)
class EnvType:
    """One ``[env] type``: its name, a one-line summary, the keys it reads (besides
    ``type`` and ``horizon``) and the reader, which returns None after reporting problems."""

    name: str
    summary: str
    keys: frozenset[str]
    read: Callable[[Mapping[str, Any], Problems], FiniteMDP | None]


def is_int(value: object) -> bool:
    """An int that is not a bool (TOML and JSON booleans are not numbers)."""
    return isinstance(value, int) and not isinstance(value, bool)


def is_number(value: object) -> bool:
    """A finite int or float that is not a bool."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    return value == value and value not in (float("inf"), float("-inf"))


def int_pair(value: object) -> bool:
    """``[a, b]`` with two ints."""
    return isinstance(value, list) and len(value) == 2 and all(is_int(x) for x in value)
