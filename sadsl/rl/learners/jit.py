"""numba when it is installed, and the plain-Python twin of every kernel.

``njit`` compiles (and caches) a kernel when numba is available, else leaves it be.
Kernels are written once, over flat tables indexed like Python lists; ``reference``
makes the same function run over Python lists, with the array helpers it calls replaced
by the lists' own C methods (``list.count``, ``list.index``, ``max``), so the two engines
run the very same bytecode and cannot drift apart.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

__all__ = ["njit", "numba_available", "reference"]

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit as _njit

    _AVAILABLE = True
except ImportError:  # pragma: no cover
    _AVAILABLE = False


def numba_available() -> bool:
    return _AVAILABLE


def njit(fn: Any = None, *, inline: bool = False) -> Any:
    """``numba.njit(cache=True, nogil=True)`` when numba is available, else ``fn`` itself.

    ``inline=True`` makes numba inline the function into its callers (numba's
    ``inline="always"``): a call between compiled functions that pass arrays costs tens
    of nanoseconds, too much for a helper called once per visited state.
    """
    if fn is None:
        return lambda f: njit(f, inline=inline)
    if _AVAILABLE:
        return _njit(cache=True, nogil=True, inline="always" if inline else "never")(fn)
    return fn


def reference(fn: Callable[..., Any], **bindings: Any) -> Callable[..., Any]:
    """``fn``'s code with some of its globals rebound (for lists instead of arrays)."""
    plain = getattr(fn, "py_func", fn)  # the Python function behind a numba dispatcher
    namespace = {**plain.__globals__, **bindings}
    return types.FunctionType(plain.__code__, namespace, plain.__name__, plain.__defaults__)
