"""JSON Schemas shipped with sadsl, by name: what ``sadsl schema NAME`` prints.

A registry of ``name -> file in this package``; adding a schema is one entry here and
one file beside this module (they are packed into the wheel with the package).  The
schemas are plain data: sadsl never needs a JSON-Schema library to run (its own loaders
check more than a schema can - see sadsl/compile/validate.py); tests validate every
golden file against them with ``jsonschema``.

>>> schema("compiled")["properties"]["format"]["const"]
'sadsl-compiled/1'
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

__all__ = ["SCHEMAS", "schema", "schema_names", "schema_text"]

#: name -> (file, one-line description)
SCHEMAS: dict[str, tuple[str, str]] = {
    "compiled": ("compiled.schema.json", "the compiled format (sadsl compile -o OUT.json)"),
    "task": ("task.schema.json", "task files (TOML, docs/tasks.md)"),
}


def schema_names() -> tuple[str, ...]:
    return tuple(SCHEMAS)


def schema_text(name: str) -> str:
    """The schema's JSON text, exactly as shipped."""
    from ..support.arguments import arg, check_choice

    check_choice(arg("sadsl.schemas.schema_text", "name"), name, schema_names())
    file, _what = SCHEMAS[name]
    return resources.files("sadsl.schemas").joinpath(file).read_text(encoding="utf-8")


def schema(name: str) -> dict[str, Any]:
    """The schema as plain data."""
    data: dict[str, Any] = json.loads(schema_text(name))
    return data
