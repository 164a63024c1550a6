"""Loading a compiled document: check it, rebuild its automaton, recompute every number.

A compiled file is checked, not trusted.  :func:`rebuild`

1. checks the structure (document.py: keys, types, ranges, finiteness - C002-C009);
2. rebuilds the spec the file describes from its variables, regions, locations and edges
   (one line each, no line breaks allowed), and parses and checks it like any spec; a
   problem there is reported at the JSON path of the line it came from (C008);
3. compiles that automaton again and compares *every* derived field with the file - the
   normal form (locations, sinks, edge order), the canonical guard and region text, eta,
   eta_max, Phi_sym, Phi_rej, and the dense ``next``/``potential`` tables - reporting the
   first differences at their JSON paths (C010).

Only the spec's ``name`` and the ``merged`` record (original location names) cannot be
recomputed; their types are checked.  The recomputation is the same code that wrote the
file, so equal means equal (real numbers to a relative 1e-12).  It costs less than
parsing and checking the rebuilt spec (docs/compiled-format.md, "Loading").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..checks import analyse
from ..errors import SadslError, SpecError, SpecSyntaxError
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_name
from .build import compile_automaton, frozen
from .document import Document, read_document
from .fields import Problems, nested_table
from .tables import CompiledSpec

__all__ = ["Tables", "rebuild"]

Tables = tuple[NDArray[Any], NDArray[Any]]  # next, potential (from a .npz sidecar)


def rebuild(
    data: object,
    *,
    source: str = "<compiled>",
    tables: Tables | None = None,
    max_table_bytes: int | None = None,
) -> CompiledSpec:
    """Inverse of :meth:`CompiledSpec.to_dict`, for untrusted data (see the module docstring).

    ``tables``: the ``next``/``potential`` arrays of a document whose ``tables`` key names a
    sidecar (CompiledSpec.load reads it).  Raises CompiledFileError.
    """
    doc = read_document(data, source)
    p = Problems(source)
    if doc.tables is not None and tables is None:
        p.add(
            "tables",
            "C014",
            f"the dense tables are in the sidecar file {doc.tables['file']!r}",
            "read the file with CompiledSpec.load(path), which reads the sidecar too",
        )
        raise p.error()
    if doc.shape is not None and any(v["kind"] != "int" for v in doc.variables):
        p.add(
            "shape",
            "C009",
            "the file has dense tables but a real variable",
            "dense tables exist only when every variable is an int: recompile the spec",
        )
        raise p.error()
    auto = _automaton(doc, p)
    given = _given_tables(doc, tables, p)
    p.raise_if_any()
    fresh = compile_automaton(
        auto,
        doc.name,
        metric=doc.metric,  # type: ignore[arg-type]
        region_distance=doc.region_distance,  # type: ignore[arg-type]
        dense=doc.shape is not None,
        max_table_bytes=max_table_bytes,
    )
    _compare(doc, fresh, given, p)
    p.raise_if_any()
    return frozen(replace(fresh, merged=dict(doc.merged)))


# -- the spec the file describes ------------------------------------------------------------


def _automaton(doc: Document, p: Problems) -> SymbolicAutomaton:
    """Parse and check the spec rebuilt from the document, one JSON path per line."""
    from ..syntax import parse

    lines: list[tuple[str, str]] = []  # (JSON path, spec line)
    for i, v in enumerate(doc.variables):
        lines.append(
            (
                f"variables[{i}]",
                f"var {format_name(v['name'])} : {v['kind']} [{v['lo']}, {v['hi']}]",
            )
        )
    for name, text in doc.regions.items():
        lines.append((f"regions.{name}", f"region {format_name(name)} = {text}"))
    data = doc.data
    lines.append(("locations", "automaton {"))
    lines.append(("locations", "  locations " + ", ".join(map(format_name, doc.locations))))
    lines.append(("initial", f"  initial {format_name(data['initial'])}"))
    lines.append(("accepting", f"  accepting {format_name(data['accepting'])}"))
    for i, e in enumerate(doc.edges):
        src, dst = format_name(e["src"]), format_name(e["dst"])
        lines.append((f"edges[{i}].guard", f"  {src} -> {dst} on ({e['guard']})"))
    lines.append(("locations", "}"))
    text = "\n".join(line for _f, line in lines) + "\n"
    try:
        spec = parse(text, "<compiled>")
        result = analyse(spec)  # once: parse(check=True) and checked_automaton would both run it
        errors = [d for d in result.diagnostics if d.severity == "error"]
        if errors or result.automaton is None:
            raise SpecError(errors)
        auto = result.automaton
    except (SpecSyntaxError, SpecError) as exc:
        _spec_problems(exc, lines, p)
        if not p.items:  # pragma: no cover - analyse gives no automaton only with errors
            p.add("", "C008", "the spec described by the file is invalid")
        raise p.error() from None
    counts = (len(spec.variables), len(spec.regions), len(auto.locations), len(auto.edges))
    if counts != (len(doc.variables), len(doc.regions), len(doc.locations), len(doc.edges)):
        p.add(
            "",
            "C008",
            "the rebuilt spec does not have the file's variables, regions, locations and edges",
            "recompile the spec with sadsl compile",
        )
        raise p.error()
    return auto


def _spec_problems(exc: SadslError, lines: list[tuple[str, str]], p: Problems) -> None:
    for d in exc.diagnostics:
        line = d.span.line if d.span is not None else 0
        field, text = lines[line - 1] if 1 <= line <= len(lines) else ("", "")
        notes: tuple[str, ...] = (f"the spec's diagnostic is {d.code}",)
        if text:
            notes += (f"rebuilt spec line: {text.strip()}",)
        p.add(
            field,
            "C008",
            f"the spec described by the file is invalid: {d.message}",
            d.hint,
            notes + d.notes,
        )


# -- the dense tables the file holds ----------------------------------------------------------


def _given_tables(doc: Document, tables: Tables | None, p: Problems) -> Tables | None:
    if doc.shape is None:
        return None
    if tables is not None:
        return _checked_arrays(doc.shape, tables, p)
    nxt = nested_table(p, "next", doc.data["next"], doc.shape, integer=True)
    pot = nested_table(p, "potential", doc.data["potential"], doc.shape, integer=False)
    if nxt is None or pot is None:
        return None
    try:
        nxt_arr = np.array(nxt, dtype=np.int64).reshape(doc.shape)
    except OverflowError:
        p.add("next", "C006", "a location index is far out of range")
        return None
    try:
        pot_arr = np.array(pot, dtype=np.float64).reshape(doc.shape)
    except OverflowError:
        p.add("potential", "C006", "a value is too large for a float")
        return None
    return _checked_arrays(doc.shape, (nxt_arr, pot_arr), p)


def _checked_arrays(shape: tuple[int, ...], tables: Tables, p: Problems) -> Tables | None:
    nxt, pot = tables
    ok = True
    for key, arr, kinds in (("next", nxt, "iu"), ("potential", pot, "f")):
        if not isinstance(arr, np.ndarray) or arr.dtype.kind not in kinds:
            what = "integers" if key == "next" else "floats"
            p.add(
                key,
                "C013",
                f"the {key} table must hold {what}, got "
                f"{getattr(arr, 'dtype', type(arr).__name__)}",
            )
            ok = False
        elif arr.shape != shape:
            p.add(
                key,
                "C013",
                f"the {key} table has shape {list(arr.shape)}, the file says {list(shape)}",
            )
            ok = False
    if not ok:
        return None
    bad = ~np.isfinite(pot)
    if bad.any():
        at = np.unravel_index(int(np.argmax(bad)), shape)
        p.add(
            "potential" + "".join(f"[{i}]" for i in at),
            "C006",
            f"potential must be a finite number, got {float(pot[at])!r}",
        )
        return None
    return nxt, pot


# -- comparing with the recomputation ---------------------------------------------------------


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            return a is b
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)
    return bool(a == b)


def _mismatch(p: Problems, field: str, given: Any, expected: Any, label: str = "") -> None:
    label = label or field.rsplit(".", 1)[-1]
    p.add(
        field,
        "C010",
        f"{label} is {_json(given)}, but recompiling the file's automaton gives {_json(expected)}",
        "the file was edited or damaged: recompile the spec with sadsl compile",
    )


def _json(value: Any) -> str:
    import json

    text = json.dumps(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _compare(doc: Document, fresh: CompiledSpec, given: Tables | None, p: Problems) -> None:
    data, want = doc.data, fresh.to_dict()
    if list(doc.locations) != want["locations"]:
        p.add(
            "locations",
            "C010",
            "the file's automaton is not in normal form: recompiling it "
            f"gives the locations {_json(want['locations'])}",
            "the file was edited or damaged: recompile the spec with sadsl compile",
        )
        return
    for key in ("metric", "region_distance", "initial", "accepting", "rejecting"):
        if data[key] != want[key]:
            _mismatch(p, key, data[key], want[key])
    for i, (v, w) in enumerate(zip(doc.variables, want["variables"], strict=True)):
        for key in ("lo", "hi"):
            if v[key] != w[key] or type(v[key]) is not type(w[key]):
                _mismatch(p, f"variables[{i}].{key}", v[key], w[key])
    for name, text in doc.regions.items():
        if want["regions"].get(name) != text:
            _mismatch(p, f"regions.{name}", text, want["regions"].get(name))
    for q in doc.locations:
        if not _same(data["eta"][q], want["eta"][q]):
            _mismatch(p, f"eta.{q}", data["eta"][q], want["eta"][q], f"eta of {q!r}")
    for key in ("eta_max", "phi_rej"):
        if not _same(data[key], want[key]):
            _mismatch(p, key, data[key], want[key])
    _compare_edges(doc, want["edges"], p)
    if doc.shape is not None and list(doc.shape) != want["shape"]:
        _mismatch(p, "shape", list(doc.shape), want["shape"])
    elif doc.shape is not None and given is not None:
        assert fresh.next_table is not None and fresh.potential is not None
        _compare_table(p, "next", given[0], fresh.next_table, exact=True)
        _compare_table(p, "potential", given[1], fresh.potential, exact=False)


def _compare_edges(doc: Document, want: list[Mapping[str, Any]], p: Problems) -> None:
    pairs = [(e["src"], e["dst"]) for e in doc.edges]
    if pairs != [(w["src"], w["dst"]) for w in want]:
        p.add(
            "edges",
            "C010",
            "the file's edges are not in normal form (one edge per "
            "(src, dst), in the order the compiler writes them)",
            "the file was edited or damaged: recompile the spec with sadsl compile",
        )
        return
    for i, (e, w) in enumerate(zip(doc.edges, want, strict=True)):
        for key in ("guard", "phi_sym"):
            if not _same(e[key], w[key]):
                _mismatch(p, f"edges[{i}].{key}", e[key], w[key])


def _compare_table(
    p: Problems, key: str, given: NDArray[Any], want: NDArray[Any], exact: bool
) -> None:
    if exact:
        differ = given != want
    else:
        differ = ~np.isclose(given, want, rtol=1e-12, atol=0.0)
    count = int(np.count_nonzero(differ))
    if not count:
        return
    at = tuple(int(i) for i in np.argwhere(differ)[0])
    more = f" ({count - 1:,} more cell(s) of {key} differ)" if count > 1 else ""
    p.add(
        key + "".join(f"[{i}]" for i in at),
        "C010",
        f"{key} is {_json(given[at].item())}, but recompiling the file's automaton gives "
        f"{_json(want[at].item())}{more}",
        "the file was edited or damaged: recompile the spec with sadsl compile",
    )
