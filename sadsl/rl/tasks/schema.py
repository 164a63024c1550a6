"""The JSON Schema of task files: the shipped schema completed with the methods a task may name.

The shipped file (``sadsl/schemas/task.schema.json``) holds every key the loader reads but
the methods': which methods ``methods = [...]`` may list, and each method's own constants
(Lavaei's ``kappa``, the tau-MDP's ``beta``).  Those come from the methods passed in (the
registry, :func:`sadsl.rl.methods.methods`), so a method of your own is in the schema too:
``sadsl schema task`` prints this.
"""

from __future__ import annotations

import json
from typing import Any

from ...schemas import schema
from ..methods.base import Constant
from .config import Methods

__all__ = ["task_schema", "task_schema_text"]


def task_schema(methods: Methods) -> dict[str, Any]:
    """The task-file schema with ``methods``' names and constants (as plain data)."""
    data = schema("task")
    train = data["properties"]["train"]["properties"]
    train["methods"]["items"] = {"enum": list(methods)}
    table = data["properties"]["configurations"]["additionalProperties"]["properties"]
    for declaration in methods.values():
        for constant in declaration.constants:
            train[constant.name] = _number(constant)
            table[constant.name] = {"$ref": f"#/properties/train/properties/{constant.name}"}
    data["properties"]["configurations"]["additionalProperties"]["properties"] = dict(
        sorted(table.items())
    )
    return data


def task_schema_text(methods: Methods) -> str:
    """:func:`task_schema` as JSON text, laid out as the shipped schemas are."""
    return json.dumps(task_schema(methods), indent=2, ensure_ascii=False) + "\n"


def _number(constant: Constant) -> dict[str, Any]:
    """A constant's value as the schema states it: its type, bounds and default."""
    b = constant.bounds
    out: dict[str, Any] = {"type": "integer" if b.integer else "number"}
    if b.lo is not None:
        out["exclusiveMinimum" if b.lo_open else "minimum"] = b.lo
    if b.hi is not None:
        out["exclusiveMaximum" if b.hi_open else "maximum"] = b.hi
    out["default"] = constant.default
    return out
