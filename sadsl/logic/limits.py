"""The size limit of the formula translation, and a way to change it for a block of code.

``translate_formula(..., max_locations=N)`` sets the limit of one translation; the
checks and the compiler translate formulas themselves, so for them the limit is read
from a context variable that :func:`location_limit` sets (the CLI's ``--max-locations``):

>>> from sadsl.logic.limits import current_max_locations, location_limit
>>> with location_limit(500):
...     current_max_locations()
500
>>> current_max_locations() == DEFAULT_MAX_LOCATIONS
True
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = [
    "DEFAULT_MAX_LOCATIONS",
    "check_max_locations",
    "current_max_locations",
    "location_limit",
]

DEFAULT_MAX_LOCATIONS = 200_000

_MAX_LOCATIONS: ContextVar[int] = ContextVar("sadsl_max_locations", default=DEFAULT_MAX_LOCATIONS)


def current_max_locations() -> int:
    """The limit in force: the innermost :func:`location_limit`, else the default."""
    return _MAX_LOCATIONS.get()


def check_max_locations(value: object) -> int:
    """``value`` if it is a whole number >= 1; raises ValueError or TypeError otherwise."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"max_locations must be an int, not {type(value).__name__}")
    if value < 1:
        raise ValueError(f"max_locations must be at least 1, not {value}")
    return value


@contextmanager
def location_limit(max_locations: int | None) -> Iterator[None]:
    """Translate every formula inside the block with this limit (None: leave it as it is)."""
    if max_locations is None:
        yield
        return
    token = _MAX_LOCATIONS.set(check_max_locations(max_locations))
    try:
        yield
    finally:
        _MAX_LOCATIONS.reset(token)
