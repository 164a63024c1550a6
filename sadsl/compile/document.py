"""The structure of a ``sadsl-compiled/1`` document: every key, type and range, by JSON path.

:func:`read_document` turns untrusted plain data (``json.loads`` output, or anything a
caller passes to ``CompiledSpec.from_dict``) into a typed :class:`Document`, or raises one
:class:`~sadsl.errors.CompiledFileError` listing every problem, each positioned by its JSON
path (``edges[3].phi_sym``).  It checks what can be checked without the spec; whether the
numbers are *right* is checked by recomputing them (validate.py).  Codes C002-C009, C014,
C015: docs/errors.md.  The shipped JSON Schema (sadsl/schemas/compiled.schema.json)
describes the same structure; tests check that the two agree.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from ..support.arguments import describe
from .fields import Problems, check_keys, location, string, typed
from .tables import FORMAT

__all__ = ["FORMAT", "REQUIRED", "TABLE_KEYS", "Document", "read_document"]

REQUIRED = (
    "format",
    "name",
    "metric",
    "region_distance",
    "variables",
    "regions",
    "locations",
    "initial",
    "accepting",
    "rejecting",
    "merged",
    "eta",
    "eta_max",
    "phi_rej",
    "edges",
)
TABLE_KEYS = ("shape", "next", "potential", "tables")
_VARIABLE_KEYS = ("name", "kind", "lo", "hi")
_EDGE_KEYS = ("src", "dst", "guard", "phi_sym")
_SIDECAR_KEYS = ("file", "sha256")


@dataclass(frozen=True, slots=True)
class Document:
    """A structurally valid document (the numbers are not yet known to be right)."""

    data: Mapping[str, Any]
    name: str | None
    metric: str
    region_distance: str
    variables: tuple[Mapping[str, Any], ...]
    regions: Mapping[str, str]
    locations: tuple[str, ...]
    edges: tuple[Mapping[str, Any], ...]
    merged: Mapping[str, str]
    shape: tuple[int, ...] | None
    tables: Mapping[str, Any] | None  # the sidecar record {"file", "sha256"}, if any


def read_document(data: object, source: str = "<compiled>") -> Document:
    """Check the structure of ``data`` (see the module docstring) and type it."""
    p = Problems(source)
    if not isinstance(data, Mapping):
        p.add(
            "",
            "C002",
            f"a compiled file is a JSON object, got {describe(data)}",
            "write it with sadsl compile, or CompiledSpec.to_dict()",
        )
        raise p.error()
    fmt = data.get("format")
    if fmt != FORMAT:
        p.add(
            "format",
            "C002",
            f"not a {FORMAT} document (format = {describe(fmt)})",
            f"this sadsl reads {FORMAT}: recompile the spec with sadsl compile",
        )
        raise p.error()
    check_keys(p, "", data, REQUIRED, TABLE_KEYS)
    p.raise_if_any()
    name = data["name"]
    if name is not None:
        string(p, "name", name)
    for key, choices in (("metric", ("l1", "linf")), ("region_distance", ("set", "hausdorff"))):
        value = string(p, key, data[key])
        if value is not None and value not in choices:
            p.add(
                key,
                "C006",
                f"{key} must be one of {', '.join(map(repr, choices))}, got {value!r}",
                f"use {choices[0]!r}",
            )
    variables = _variables(p, data["variables"])
    regions = _regions(p, data["regions"])
    locations = _locations(p, data["locations"])
    names = set(locations)
    for key in ("initial", "accepting"):
        location(p, key, data[key], names)
    if data["rejecting"] is not None:
        location(p, "rejecting", data["rejecting"], names)
        if data["rejecting"] == data["accepting"]:
            p.add("rejecting", "C006", "the rejecting sink is the accepting one")
    merged = _merged(p, data["merged"], locations)
    _eta(p, data["eta"], locations)
    if typed(p, "eta_max", data["eta_max"], int, "an integer"):
        p.number("eta_max", data["eta_max"], lo=1, integer=True)
    if data["phi_rej"] is not None:
        p.number("phi_rej", data["phi_rej"], lo=0)
    edges = _edges(p, data["edges"], names)
    shape, tables = _table_keys(p, data, len(locations), len(variables))
    p.raise_if_any()
    return Document(
        data=data,
        name=name,
        metric=data["metric"],
        region_distance=data["region_distance"],
        variables=variables,
        regions=regions,
        locations=locations,
        edges=edges,
        merged=merged,
        shape=shape,
        tables=tables,
    )


def _records(
    p: Problems, field: str, value: Any, keys: tuple[str, ...]
) -> Iterator[tuple[str, Mapping[str, Any]]]:
    """The JSON path and the object of each entry of the list ``value`` that has exactly
    ``keys``; each problem is recorded as the entry is reached (so in document order)."""
    if not typed(p, field, value, list, "a list"):
        return
    for i, record in enumerate(value):
        where = f"{field}[{i}]"
        if not typed(p, where, record, Mapping, f"an object {{{', '.join(keys)}}}"):
            continue
        check_keys(p, where, record, keys)
        if all(k in record for k in keys):
            yield where, record


def _variables(p: Problems, value: Any) -> tuple[Mapping[str, Any], ...]:
    out = []
    for where, v in _records(p, "variables", value, _VARIABLE_KEYS):
        string(p, f"{where}.name", v["name"], empty=False)
        kind = string(p, f"{where}.kind", v["kind"])
        if kind is not None and kind not in ("int", "real"):
            p.add(f"{where}.kind", "C006", f"kind must be 'int' or 'real', got {kind!r}")
        for bound in ("lo", "hi"):
            b = v[bound]
            if isinstance(b, bool) or not isinstance(b, int | str):
                p.add(
                    f"{where}.{bound}",
                    "C005",
                    f"{bound} must be an integer or a decimal string, got {describe(b)}",
                )
            elif isinstance(b, str):
                string(p, f"{where}.{bound}", b, empty=False)
        out.append(v)
    return tuple(out)


def _regions(p: Problems, value: Any) -> dict[str, str]:
    if not typed(p, "regions", value, Mapping, "an object (region name -> predicate)"):
        return {}
    out = {}
    for key, text in value.items():
        where = f"regions.{key}"
        if string(p, where, key, empty=False) is not None and string(p, where, text) is not None:
            out[key] = text
    return out


def _locations(p: Problems, value: Any) -> tuple[str, ...]:
    if not typed(p, "locations", value, list, "a list of location names"):
        return ()
    out: list[str] = []
    for i, name in enumerate(value):
        text = string(p, f"locations[{i}]", name, empty=False)
        if text is None:
            continue
        if text in out:
            p.add(f"locations[{i}]", "C006", f"the location {text!r} is listed twice")
        out.append(text)
    if not value:
        p.add("locations", "C006", "there are no locations")
    return tuple(out)


def _merged(p: Problems, value: Any, locations: tuple[str, ...]) -> dict[str, str]:
    if not typed(p, "merged", value, Mapping, "an object (original -> normalised location)"):
        return {}
    out = {}
    for key, target in value.items():
        where = f"merged.{key}"
        if string(p, where, key, empty=False) is None:
            continue
        location(p, where, target, set(locations))
        if isinstance(target, str):
            out[key] = target
    for q in sorted(set(locations) - set(out.values())):
        p.add(
            "merged",
            "C015",
            f"no original location is merged into {q!r}",
            "every normalised location comes from the spec: recompile it",
        )
    return out


def _eta(p: Problems, value: Any, locations: tuple[str, ...]) -> None:
    if not typed(p, "eta", value, Mapping, "an object (location -> eta)"):
        return
    check_keys(p, "eta", value, tuple(locations))
    for key, e in value.items():
        if key in locations and e is not None and typed(p, f"eta.{key}", e, int, "an integer"):
            p.number(f"eta.{key}", e, lo=0, integer=True)


def _edges(p: Problems, value: Any, names: set[str]) -> tuple[Mapping[str, Any], ...]:
    out = []
    for where, e in _records(p, "edges", value, _EDGE_KEYS):
        location(p, f"{where}.src", e["src"], names)
        location(p, f"{where}.dst", e["dst"], names)
        string(p, f"{where}.guard", e["guard"], empty=False)
        if e["phi_sym"] is not None:
            p.number(f"{where}.phi_sym", e["phi_sym"], lo=0)
        out.append(e)
    return tuple(out)


def _table_keys(
    p: Problems, data: Mapping[str, Any], n_locations: int, n_variables: int
) -> tuple[tuple[int, ...] | None, Mapping[str, Any] | None]:
    present = {k for k in TABLE_KEYS if k in data}
    if not present:
        return None, None
    if present not in ({"shape", "next", "potential"}, {"shape", "tables"}):
        p.add(
            "",
            "C009",
            f"the dense tables are incomplete: found {', '.join(sorted(present))}",
            "a file has shape, next and potential, or shape and tables (a .npz sidecar), "
            "or none of them",
        )
        return None, None
    shape = _shape(p, data["shape"], n_locations, n_variables)
    tables = None
    if "tables" in data:
        tables = data["tables"]
        if typed(p, "tables", tables, Mapping, "an object {file, sha256}"):
            check_keys(p, "tables", tables, _SIDECAR_KEYS)
            if "file" in tables:
                string(p, "tables.file", tables["file"], empty=False)
            digest = tables.get("sha256")
            if "sha256" in tables and not (
                isinstance(digest, str)
                and len(digest) == 64
                and all(c in "0123456789abcdef" for c in digest)
            ):
                p.add(
                    "tables.sha256", "C005", f"sha256 must be 64 hex digits, got {describe(digest)}"
                )
    return shape, tables


def _shape(p: Problems, value: Any, n_locations: int, n_variables: int) -> tuple[int, ...] | None:
    if not typed(p, "shape", value, list, "a list of integers"):
        return None
    dims = []
    for i, d in enumerate(value):
        if not typed(p, f"shape[{i}]", d, int, "an integer"):
            return None
        if d < 1:
            p.add(f"shape[{i}]", "C006", f"a table axis has length {d}")
            return None
        dims.append(d)
    if len(dims) != 1 + n_variables or (dims and dims[0] != n_locations):
        p.add(
            "shape",
            "C009",
            f"shape {dims} does not fit {n_locations} location(s) and {n_variables} variable(s)",
            "shape is [n_locations, hi1 - lo1 + 1, ...]",
        )
        return None
    return tuple(dims)
