"""numba, when it is installed: ``njit`` compiles (and caches) a kernel, else leaves it be.

numba is optional (``pip install 'sadsl[rl]'``); without it every kernel runs as plain
Python (same code, same numbers, slower).
"""

from __future__ import annotations

from typing import Any

__all__ = ["njit", "numba_available"]

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit as _njit

    _AVAILABLE = True
except ImportError:  # pragma: no cover
    _AVAILABLE = False


def numba_available() -> bool:
    return _AVAILABLE


def njit(fn: Any) -> Any:
    """``numba.njit(cache=True, nogil=True)`` when numba is available, else ``fn`` itself."""
    if _AVAILABLE:
        return _njit(cache=True, nogil=True)(fn)
    return fn
