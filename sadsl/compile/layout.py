"""The JSON layout of compiled files: indented, with every table row on one line.

Every innermost array (a row of a dense table, the shape, the locations) and every object
inside an array (an edge, a variable) is one line, so a 4 x 25 x 25 table takes 100 lines
rather than 2,500.  ``compact=True``: one line.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

__all__ = ["dumps"]


def _scalar(value: object) -> bool:
    return not isinstance(value, dict | list)


def _inline(value: object, in_list: bool) -> bool:
    """One line: a scalar, an array of scalars, or an object of scalars inside an array."""
    if isinstance(value, list):
        return all(map(_scalar, value))
    if isinstance(value, dict):
        return not value or (in_list and all(map(_scalar, value.values())))
    return True


def _layout(value: Any, depth: int, in_list: bool, out: list[str]) -> None:
    if _inline(value, in_list):
        out.append(json.dumps(value))
        return
    inner = " " * (depth + 1)
    if isinstance(value, dict):
        out.append("{")
        for i, (key, item) in enumerate(value.items()):
            out.append(("\n" if i == 0 else ",\n") + inner + json.dumps(key) + ": ")
            _layout(item, depth + 1, False, out)
        out.append("\n" + " " * depth + "}")
    else:
        out.append("[")
        for i, item in enumerate(value):
            out.append(("\n" if i == 0 else ",\n") + inner)
            _layout(item, depth + 1, True, out)
        out.append("\n" + " " * depth + "]")


def dumps(data: Mapping[str, Any], compact: bool = False) -> str:
    """JSON text of a compiled document in the layout above (no trailing newline)."""
    if compact:
        return json.dumps(data)
    out: list[str] = []
    _layout(dict(data), 0, False, out)
    return "".join(out)
