"""Fuzzing ``CompiledSpec.from_dict`` / ``from_json`` with mutations of the golden compiled files.

The oracle: a mutated document either raises a :class:`~sadsl.errors.SadslError` (never any
other exception) whose message renders, or it loads as *exactly* what it says
(``loaded.to_dict() == document``) - so nothing tampered is ever loaded silently, and
nothing is silently repaired.  Whatever the shipped JSON Schema refuses, ``from_dict``
refuses too (the loader is at least as strict as the schema).
"""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import jsonschema
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from paths import GOLDEN_COMPILED as GOLDEN

from sadsl.compile import CompiledSpec
from sadsl.errors import CompiledFileError, SadslError
from sadsl.schemas import schema

SOURCES = {
    name: json.loads((GOLDEN / f"{name}.json").read_text())
    for name in (
        "sequential",
        "examples__reach_avoid",
        "examples__thermostat",
        "examples__quoted_names",
        "reach",
    )
}
VALIDATOR = jsonschema.Draft202012Validator(schema("compiled"))
FUZZ = settings(
    max_examples=250,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

_TEXT = st.sampled_from(
    [
        "",
        "q0",
        "qF",
        "A",
        "!A",
        "true",
        "x",
        "l1",
        "int",
        "real",
        "\n",
        "x >= 1\nvar z : int [0, 1]",
        '"',
        "\\",
        "é",
        "x >= 22 & y >= 22",
        "sadsl-compiled/1",
        "0.5",
        "1e400",
        "\x00",
    ]
)
_NUMBER = st.sampled_from(
    [
        0,
        1,
        -1,
        2,
        3,
        24,
        25,
        60,
        104,
        2**15,
        2**31,
        10**30,
        0.5,
        -0.0,
        1e300,
        math.nan,
        math.inf,
        -math.inf,
    ]
)
_SCALAR = st.one_of(st.none(), st.booleans(), _NUMBER, _TEXT)
_VALUE = st.recursive(
    _SCALAR,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_TEXT, inner, max_size=3),
    max_leaves=6,
)


def _walk(data: st.DataObject, doc: Any) -> tuple[Any, Any]:
    """A random (container, key) in ``doc``: descend while the draw says so."""
    parent, key = None, None
    node = doc
    while isinstance(node, dict | list) and node:
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        if parent is not None and data.draw(st.integers(0, 3)) == 0:
            break
        parent, key = node, data.draw(st.sampled_from(keys))
        node = node[key]
    return parent, key


def _mutate(data: st.DataObject, doc: dict[str, Any]) -> None:
    parent, key = _walk(data, doc)
    if parent is None:
        doc[data.draw(_TEXT)] = data.draw(_VALUE)
        return
    value = parent[key]
    op = data.draw(st.sampled_from(["replace", "tweak", "delete", "insert", "swap"]))
    if op == "replace":
        parent[key] = data.draw(_VALUE)
    elif op == "tweak" and isinstance(value, bool):
        parent[key] = not value
    elif op == "tweak" and isinstance(value, int | float):
        parent[key] = data.draw(
            st.sampled_from([value + 1, value - 1, -value, value * 2, value + 0.5, float(value)])
        )
    elif op == "tweak" and isinstance(value, str):
        parent[key] = value + data.draw(_TEXT)
    elif op == "delete":
        del parent[key]
    elif op == "insert" and isinstance(parent, list):
        parent.insert(key, copy.deepcopy(value))
    elif op == "insert":
        parent[data.draw(_TEXT)] = copy.deepcopy(value)
    elif op == "swap" and isinstance(parent, list) and len(parent) > 1:
        other = data.draw(st.integers(0, len(parent) - 1))
        parent[key], parent[other] = parent[other], parent[key]
    else:
        parent[key] = data.draw(_VALUE)


def _same(a: Any, b: Any) -> bool:
    """JSON equality that also tells 1 from 1.0 from True (a load may not change types)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return False
    return bool(a == b) and (type(a) is type(b) or {type(a), type(b)} <= {int, float})


def check_oracle(doc: dict[str, Any]) -> None:
    try:
        loaded = CompiledSpec.from_dict(doc)
    except SadslError as exc:
        text = str(exc)
        assert text and all(d.code[0] in "CE" for d in exc.diagnostics), text
        if isinstance(exc, CompiledFileError):
            assert len(exc.fields) == len(exc.diagnostics)
        return
    assert _same(loaded.to_dict(), doc), "a changed document loaded as something else"
    assert VALIDATOR.is_valid(doc), "the schema refuses a document that loaded"


@FUZZ
@given(st.data(), st.sampled_from(sorted(SOURCES)), st.integers(1, 3))
def test_mutated_documents_never_load_silently(
    data: st.DataObject, source: str, n_mutations: int
) -> None:
    doc = copy.deepcopy(SOURCES[source])
    for _ in range(n_mutations):
        _mutate(data, doc)
    assume(not _same(doc, SOURCES[source]))
    check_oracle(doc)


@FUZZ
@given(st.data(), st.sampled_from(["sequential", "examples__reach_avoid", "reach"]))
def test_every_cell_of_the_tables_is_checked(data: st.DataObject, source: str) -> None:
    """The random walk above rarely reaches a table cell: change one on purpose."""
    doc = copy.deepcopy(SOURCES[source])
    key = data.draw(st.sampled_from(["next", "potential"]))
    shape = doc["shape"]
    cell = [data.draw(st.integers(0, n - 1)) for n in shape]
    row = doc[key]
    for i in cell[:-1]:
        row = row[i]
    old = row[cell[-1]]
    row[cell[-1]] = data.draw(_VALUE)
    assume(not _same(row[cell[-1]], old))
    try:
        CompiledSpec.from_dict(doc)
    except CompiledFileError as exc:
        assert exc.fields[0].startswith(key), exc.fields
        return
    raise AssertionError(f"{key}{cell} = {row[cell[-1]]!r} (was {old!r}) loaded")


@FUZZ
@given(st.data(), st.integers(0, 20))
def test_mutated_json_text_never_loads_silently(data: st.DataObject, cuts: int) -> None:
    text = json.dumps(SOURCES["examples__reach_avoid"])
    for _ in range(cuts):
        i = data.draw(st.integers(0, len(text)))
        kind = data.draw(st.sampled_from(["delete", "insert", "truncate"]))
        if kind == "delete":
            text = text[:i] + text[i + 1 :]
        elif kind == "insert":
            text = text[:i] + data.draw(st.sampled_from(list('{}[]",:0-.e \n\\u'))) + text[i:]
        else:
            text = text[:i]
    try:
        loaded = CompiledSpec.from_json(text)
    except SadslError as exc:
        assert str(exc)
        return
    assert _same(loaded.to_dict(), json.loads(text))


def test_the_oracle_can_fail() -> None:
    """Guard against a vacuous oracle: a silent repair is caught."""
    doc = copy.deepcopy(SOURCES["sequential"])
    doc["phi_rej"] = 104.0  # same value, other type: allowed (JSON has one number type)
    check_oracle(doc)
    assert not _same({"a": True}, {"a": 1}) and not _same({"a": math.nan}, {"a": math.nan})
    assert not _same([1, 2], [1, 2, 3]) and _same({"a": [1, 2.0]}, {"a": [1.0, 2]})
