"""Byte sizes for messages and options: ``format_bytes(3 * 2**30) == '3.00 GiB'`` and back.

>>> format_bytes(3_999_999_999_999_999_999)
'3.47 EiB'
>>> parse_size(Arg("--max-table-memory"), "1.5G")
1610612736
"""

from __future__ import annotations

import math

from .arguments import Arg

__all__ = ["format_bytes", "parse_size"]

_UNITS = ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB", "ZiB", "YiB")
_SUFFIX = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40, "P": 2**50, "E": 2**60}


def format_bytes(n: int | float) -> str:
    """``n`` bytes in binary units with three significant digits (``'44.7 GiB'``)."""
    if n < 1024:
        return f"{int(n)} B"
    k = min(int(math.log(n, 1024)), len(_UNITS) - 1)
    value = n / 1024**k
    if value >= 1023.995 and k + 1 < len(_UNITS):
        k, value = k + 1, value / 1024
    digits = 2 if value < 10 else (1 if value < 100 else 0)
    return f"{value:.{digits}f} {_UNITS[k]}"


def parse_size(a: Arg, text: object) -> int:
    """A byte count written ``123``, ``512M``, ``8G``, ``1.5T`` or ``8GiB`` (powers of 1024)."""
    if not isinstance(text, str):
        raise a.type_problem("a size such as 512M or 8G", text)
    body = text.strip().upper()
    body = body.removesuffix("IB") if body.endswith("IB") else body.removesuffix("B")
    unit = body[-1:] if body[-1:].isalpha() else ""
    try:
        value = float(body[: len(body) - len(unit)].strip()) if unit in _SUFFIX else math.nan
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 0:
        raise a.value_problem(
            f"must be a size such as 512M or 8G, got {text!r}",
            "write a number of bytes, or one with K, M, G or T (powers of 1024)",
        )
    return int(value * _SUFFIX[unit])
