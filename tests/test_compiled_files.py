"""Compiled files are checked, not trusted: every tampering of the issue is an error at its JSON
path; the JSON layout, the ``.npz`` sidecar, the shipped JSON Schema and the size limits."""

from __future__ import annotations

import copy
import hashlib
import io
import json
import math
import os
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.compile import DENSE_LIMIT, CompiledSpec
from sadsl.compile.files import npz_bytes
from sadsl.compile.layout import dumps
from sadsl.compile.limits import TABLE_MEMORY_LIMIT, table_bytes
from sadsl.errors import CompiledFileError, CompileError
from sadsl.schemas import schema, schema_text
from sadsl.support.sizes import format_bytes

SPECS = ROOT / "specs"
GOLDEN = sorted((ROOT / "tests" / "golden" / "compiled").glob("*.json"))
SEQ_DOC = json.loads((ROOT / "tests" / "golden" / "compiled" / "sequential.json").read_text())
REACH_AVOID = json.loads(
    (ROOT / "tests" / "golden" / "compiled" / "examples__reach_avoid.json").read_text()
)
Mutation = Callable[[dict[str, Any]], object]


def tampered(doc: dict[str, Any], change: Mutation) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    change(out)
    return out


def problems(data: object) -> list[tuple[str, str, str]]:
    """(JSON path, code, message) of every problem ``from_dict`` reports."""
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.from_dict(data)  # type: ignore[arg-type]
    exc = info.value
    assert isinstance(exc, ValueError)
    return [(f, d.code, d.message) for f, d in zip(exc.fields, exc.diagnostics, strict=True)]


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_every_golden_file_loads_exactly(path: Path) -> None:
    data = json.loads(path.read_text())
    c = CompiledSpec.from_dict(data)
    assert c.to_dict() == data
    assert CompiledSpec.load(path) == c


# -- the issue's tamperings, and more ------------------------------------------------------


def _set(*keys: Any) -> Callable[[Any], Mutation]:
    def with_value(value: Any) -> Mutation:
        def change(d: dict[str, Any]) -> None:
            target: Any = d
            for k in keys[:-1]:
                target = target[k]
            target[keys[-1]] = value

        return change

    return with_value


def _negate_potential(d: dict[str, Any]) -> None:
    d["potential"] = [[[-x for x in row] for row in t] for t in d["potential"]]


TAMPERINGS: list[tuple[str, Mutation, str, str, str]] = [
    # (name, change, JSON path, code, message fragment)
    ("next -1 wraps", _set("next", 0, 0, 0)(-1), "next[0][0][0]", "C010", "next is -1"),
    ("next out of range", _set("next", 1, 2, 3)(7), "next[1][2][3]", "C010", "gives 1"),
    (
        "NaN potential",
        _set("potential", 1, 3, 4)(math.nan),
        "potential[1][3][4]",
        "C006",
        "must be a finite number, got nan",
    ),
    ("inf potential", _set("potential", 0, 0, 0)(math.inf), "potential[0][0][0]", "C006", "finite"),
    (
        "negated potential",
        _negate_potential,
        "potential[0][0][0]",
        "C010",
        "potential is -104.0, but recompiling the file's automaton gives 104.0 (1,865 more",
    ),
    ("metric l7", _set("metric")("l7"), "metric", "C006", "got 'l7'"),
    (
        "region distance",
        _set("region_distance")("hausdorf"),
        "region_distance",
        "C006",
        "got 'hausdorf'",
    ),
    ("other metric", _set("metric")("linf"), "phi_rej", "C010", "phi_rej is 104"),
    (
        "newline injects a variable",
        _set("regions", "A")("x >= 22\nvar z : int [0, 1]"),
        "regions.A",
        "C007",
        "control character '\\n'",
    ),
    (
        "region text",
        _set("regions", "A")("x >= 21 & y >= 22"),
        "phi_rej",
        "C010",
        "phi_rej is 104, but recompiling the file's automaton gives 103",
    ),
    (
        "region spacing",
        _set("regions", "A")("x>=22 & y>=22"),
        "regions.A",
        "C010",
        'is "x>=22 & y>=22", but recompiling the file\'s automaton gives "x >= 22 & y >= 22"',
    ),
    ("phi_sym", _set("edges", 3, "phi_sym")(7), "edges[3].phi_sym", "C010", "gives 40"),
    (
        "negative phi_sym",
        _set("edges", 3, "phi_sym")(-40),
        "edges[3].phi_sym",
        "C006",
        "must be >= 0",
    ),
    ("eta", _set("eta", "q0")(9), "eta.q0", "C010", "eta of 'q0' is 9"),
    ("eta infinite", _set("eta", "q0")(None), "eta.q0", "C010", "eta of 'q0' is null"),
    ("eta_max", _set("eta_max")(5), "eta_max", "C010", "eta_max is 5"),
    ("phi_rej", _set("phi_rej")(1), "phi_rej", "C010", "phi_rej is 1"),
    ("phi_rej NaN", _set("phi_rej")(math.nan), "phi_rej", "C006", "finite"),
    ("domain", _set("variables", 0, "hi")(23), "shape", "C010", "gives [4, 24, 25]"),
    (
        "bound type",
        _set("variables", 0, "hi")(24.0),
        "variables[0].hi",
        "C005",
        "integer or a decimal string",
    ),
    ("bound text", _set("variables", 0, "hi")("24"), "variables[0].hi", "C010", 'hi is "24"'),
    ("kind", _set("variables", 0, "kind")("float"), "variables[0].kind", "C006", "'float'"),
    ("guard", _set("edges", 1, "guard")("A & "), "edges[1].guard", "C008", "unexpected ')'"),
    (
        "guard overlap",
        _set("edges", 0, "guard")("true"),
        "edges[1].guard",
        "C008",
        "not deterministic",
    ),
    ("guard spacing", _set("edges", 1, "guard")("(A)"), "edges[1].guard", "C010", 'guard is "(A)"'),
    ("accepting", _set("accepting")("q2"), "edges[5].guard", "C008", ""),
    ("unknown location", _set("initial")("q9"), "initial", "C006", "names no location: 'q9'"),
    ("rejecting", _set("rejecting")("q0"), "rejecting", "C010", 'rejecting is "q0"'),
    ("swap edges", lambda d: d["edges"].reverse(), "edges", "C010", "not in normal form"),
    (
        "location order",
        lambda d: d["locations"].reverse(),
        "locations",
        "C010",
        "not in normal form",
    ),
    (
        "duplicate location",
        lambda d: d["locations"].append("q0"),
        "locations[4]",
        "C006",
        "listed twice",
    ),
    ("shape", _set("shape")([4, 25]), "shape", "C009", "does not fit"),
    ("ragged", lambda d: d["next"][2].pop(), "next[2]", "C009", "must be a list of 25 entries"),
    (
        "bool in next",
        _set("next", 0, 0, 0)(False),
        "next[0][0][0]",
        "C005",
        "must be an integer, got bool False",
    ),
    ("float in next", _set("next", 0, 0, 0)(0.0), "next[0][0][0]", "C005", "integer"),
    (
        "string in potential",
        _set("potential", 0, 0, 0)("104"),
        "potential[0][0][0]",
        "C005",
        "must be a number",
    ),
    ("huge int", _set("next", 0, 0, 0)(10**30), "next", "C006", "far out of range"),
    ("tables half gone", lambda d: d.pop("potential"), "", "C009", "incomplete"),
    ("missing key", lambda d: d.pop("eta"), "eta", "C003", "'eta' is missing"),
    ("unknown key", _set("edgez")([]), "edgez", "C004", "unknown key 'edgez'"),
    (
        "format",
        _set("format")("sadsl-compiled/2"),
        "format",
        "C002",
        "not a sadsl-compiled/1 document",
    ),
    ("merged target", _set("merged", "q1")("zz"), "merged.q1", "C006", "names no location"),
    ("merged cover", lambda d: d["merged"].pop("q1"), "merged", "C015", "merged into 'q1'"),
    ("name type", _set("name")(3), "name", "C005", "must be a string, got 3"),
    ("locations type", _set("locations")("q0"), "locations", "C005", "must be a list"),
    ("edge type", _set("edges", 0)(None), "edges[0]", "C005", "must be an object"),
]


@pytest.mark.parametrize(
    ("name", "change", "field", "code", "message"), TAMPERINGS, ids=[t[0] for t in TAMPERINGS]
)
def test_tampered_files_are_refused(
    name: str, change: Mutation, field: str, code: str, message: str
) -> None:
    found = problems(tampered(SEQ_DOC, change))
    assert (field, code) == found[0][:2], found
    assert message in found[0][2], found


def test_the_rejecting_sink_is_checked_too() -> None:
    found = problems(tampered(REACH_AVOID, _set("rejecting")(None)))
    assert found[0][:2] == ("rejecting", "C010")  # 'burnt' is dead: it is the rejecting sink
    found = problems(tampered(REACH_AVOID, _set("phi_rej")(0)))
    assert found[0][:2] == ("phi_rej", "C010")


def test_a_file_describing_another_valid_automaton_is_that_automaton() -> None:
    """What cannot be recomputed - the spec itself - is taken as written: a file whose
    initial location is changed describes another (valid) automaton, and loads as exactly
    that one; every number in it is still checked against it."""
    doc = tampered(SEQ_DOC, _set("initial")("q1"))
    c = CompiledSpec.from_dict(doc)
    assert c.to_dict() == doc and c.initial == 1
    doc["name"], doc["merged"] = "renamed", {"a": "q0", "b": "q1", "c": "q2", "d": "qF"}
    assert CompiledSpec.from_dict(doc).to_dict() == doc


def test_every_problem_is_reported_at_once() -> None:
    doc = tampered(SEQ_DOC, _set("metric")("l7"))
    doc["name"] = 3
    doc["eta_max"] = -1
    assert {f for f, _c, _m in problems(doc)} == {"metric", "name", "eta_max"}


def test_the_rendered_message_names_file_path_and_fix(tmp_path: Path) -> None:
    path = tmp_path / "seq.json"
    path.write_text(json.dumps(tampered(SEQ_DOC, _set("edges", 3, "phi_sym")(7))))
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.load(path)
    assert str(info.value) == (
        f"{path}: edges[3].phi_sym: error: phi_sym is 7, but recompiling the file's automaton "
        "gives 40 [C010]\n"
        "hint: the file was edited or damaged: recompile the spec with sadsl compile"
    )


def test_spec_errors_in_a_file_point_at_the_field() -> None:
    doc = tampered(SEQ_DOC, _set("edges", 1, "guard")("Q"))
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.from_dict(doc)
    text = str(info.value)
    assert text.startswith("<compiled>: edges[1].guard: error: the spec described by the file")
    assert "note: the spec's diagnostic is E105" in text
    assert "note: rebuilt spec line: q0 -> q1 on (Q)" in text


def test_json_syntax_errors_are_positioned() -> None:
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.from_json('{\n "format": ,\n}')
    assert str(info.value).splitlines()[:3] == [
        "<compiled>:2:12: error: not valid JSON: Expecting value [C001]",
        '    2 |  "format": ,',
        "      |            ^",
    ]
    for text in ("1" * 5000, "[" * 100_000, b"\xff\xfe"):
        with pytest.raises(CompiledFileError, match=r"not valid JSON.*\[C001\]"):
            CompiledSpec.from_json(text)
    with pytest.raises(CompiledFileError, match=r"metric.*got 'l7'"):
        CompiledSpec.from_json(json.dumps(tampered(SEQ_DOC, _set("metric")("l7"))))


def test_nan_literals_in_json_are_refused() -> None:
    text = json.dumps(SEQ_DOC).replace('"phi_rej": 104', '"phi_rej": NaN')
    assert "NaN" in text
    with pytest.raises(CompiledFileError, match="phi_rej must be a finite number"):
        CompiledSpec.from_json(text)


def test_load_names_an_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(CompiledFileError, match=r"cannot read .*missing.json.*\[C001\]"):
        CompiledSpec.load(tmp_path / "missing.json")


# -- the layout ----------------------------------------------------------------------------


def test_rows_are_one_line_and_the_file_is_smaller(tmp_path: Path) -> None:
    out = tmp_path / "seq.json"
    assert main(["compile", str(SPECS / "sequential.sa"), "-o", str(out)]) == 0
    text = out.read_text()
    row = "   [" + ", ".join(["0"] * 25) + "],"
    assert row in text.splitlines()
    assert len(text.splitlines()) < 300  # 200 rows of 25 numbers, not 5,000 lines
    one_per_line = json.dumps(json.loads(text), indent=1)
    assert len(text) < len(one_per_line) / 2
    assert json.loads(text) == sadsl.compile_spec(sadsl.load(SPECS / "sequential.sa")).to_dict()
    assert main(["compile", str(SPECS / "sequential.sa"), "--compact", "-o", str(out)]) == 0
    assert out.read_text().count("\n") == 1


def test_layout_of_edges_and_variables() -> None:
    text = dumps(SEQ_DOC)
    assert '  {"src": "q0", "dst": "q1", "guard": "A", "phi_sym": 60},' in text.splitlines()
    assert '  {"name": "x", "kind": "int", "lo": 0, "hi": 24},' in text.splitlines()
    assert json.loads(text) == SEQ_DOC
    assert dumps({}) == "{}" and dumps({"a": [], "b": {}}) == '{\n "a": [],\n "b": {}\n}'


# -- the npz sidecar -----------------------------------------------------------------------


def compile_npz(tmp_path: Path, spec: str = "sequential.sa", name: str = "seq.json") -> Path:
    out = tmp_path / name
    assert main(["compile", str(SPECS / spec), "--tables", "npz", "-o", str(out)]) == 0
    return out


def test_npz_sidecar_round_trip(tmp_path: Path) -> None:
    out = compile_npz(tmp_path)
    data = json.loads(out.read_text())
    side = tmp_path / "seq.npz"
    assert "next" not in data and "potential" not in data
    assert data["tables"] == {
        "file": "seq.npz",
        "sha256": hashlib.sha256(side.read_bytes()).hexdigest(),
    }
    assert out.stat().st_size < 3000
    c = CompiledSpec.load(out)
    assert c == sadsl.compile_spec(sadsl.load(SPECS / "sequential.sa"))
    with np.load(side, allow_pickle=False) as npz:
        assert sorted(npz.files) == ["next", "potential"]
        assert npz["next"].dtype == np.int16 and npz["potential"].dtype == np.float64
    first = side.read_bytes()
    compile_npz(tmp_path)
    assert side.read_bytes() == first  # byte-stable (no zip timestamps)
    with pytest.raises(CompiledFileError, match=r"tables: .*sidecar.*\[C014\]"):
        CompiledSpec.from_dict(data)


def test_a_mismatched_sidecar_is_detected(tmp_path: Path) -> None:
    out = compile_npz(tmp_path)
    other = compile_npz(tmp_path, "branching.sa", "other.json")
    (tmp_path / "seq.npz").write_bytes((tmp_path / "other.npz").read_bytes())
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.load(out)
    assert info.value.fields[0] == "tables.sha256" and info.value.diagnostics[0].code == "C012"
    assert "is not the one this file was written with" in str(info.value)
    assert CompiledSpec.load(other).name == "branching"


def _rewrite(out: Path, arrays: dict[str, Any]) -> None:
    """Replace the sidecar *and* fix its hash in the JSON, as a deliberate tamperer would."""
    blob = npz_bytes(arrays)
    data = json.loads(out.read_text())
    (out.parent / data["tables"]["file"]).write_bytes(blob)
    data["tables"]["sha256"] = hashlib.sha256(blob).hexdigest()
    out.write_text(json.dumps(data))


def test_a_tampered_sidecar_with_a_fixed_hash_is_still_refused(tmp_path: Path) -> None:
    out = compile_npz(tmp_path)
    c = CompiledSpec.load(out)
    assert c.next_table is not None and c.potential is not None
    nxt = c.next_table.copy()
    nxt[0, 0, 0] = -1
    _rewrite(out, {"next": nxt, "potential": c.potential})
    with pytest.raises(CompiledFileError, match=r"next\[0\]\[0\]\[0\]: error: next is -1"):
        CompiledSpec.load(out)
    _rewrite(out, {"next": c.next_table, "potential": -c.potential})
    with pytest.raises(CompiledFileError, match=r"potential\[0\]\[0\]\[0\]: .*\[C010\]"):
        CompiledSpec.load(out)
    _rewrite(out, {"next": c.next_table.astype(np.float64), "potential": c.potential})
    with pytest.raises(CompiledFileError, match=r"next: error: .*integers.*\[C013\]"):
        CompiledSpec.load(out)
    _rewrite(out, {"next": c.next_table[:, :3], "potential": c.potential})
    with pytest.raises(CompiledFileError, match=r"next table has shape \[4, 3, 25\].*\[C013\]"):
        CompiledSpec.load(out)
    _rewrite(out, {"next": c.next_table, "potential": c.potential, "extra": c.potential})
    with pytest.raises(CompiledFileError, match=r"not a valid table archive.*\[C011\]"):
        CompiledSpec.load(out)


def test_sidecar_names_and_contents_are_not_trusted(tmp_path: Path) -> None:
    out = compile_npz(tmp_path)
    data = json.loads(out.read_text())
    for name in ("../seq.npz", "/etc/passwd", "", ".."):
        out.write_text(json.dumps({**data, "tables": {**data["tables"], "file": name}}))
        with pytest.raises(CompiledFileError, match=r"tables.file: error: .*\[C011\]"):
            CompiledSpec.load(out)
    out.write_text(json.dumps(data))
    (tmp_path / "seq.npz").unlink()
    with pytest.raises(CompiledFileError, match=r"cannot read the sidecar .*seq.npz"):
        CompiledSpec.load(out)
    blob = b"not a zip file"
    (tmp_path / "seq.npz").write_bytes(blob)
    out.write_text(
        json.dumps(
            {**data, "tables": {"file": "seq.npz", "sha256": hashlib.sha256(blob).hexdigest()}}
        )
    )
    with pytest.raises(CompiledFileError, match="not a valid table archive"):
        CompiledSpec.load(out)
    # a member that claims far more bytes than the shape allows (a zip bomb) is not inflated
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("next.npy", b"\0" * 10_000_000)
        zf.writestr("potential.npy", b"\0" * 10)
    blob = buf.getvalue()
    (tmp_path / "seq.npz").write_bytes(blob)
    out.write_text(
        json.dumps(
            {**data, "tables": {"file": "seq.npz", "sha256": hashlib.sha256(blob).hexdigest()}}
        )
    )
    with pytest.raises(CompiledFileError, match="larger than the shape"):
        CompiledSpec.load(out)


def test_npz_through_a_link_goes_beside_the_real_file(tmp_path: Path) -> None:
    (tmp_path / "real").mkdir()
    (tmp_path / "real" / "seq.json").write_text("{}")
    (tmp_path / "link.json").symlink_to("real/seq.json")
    compile_npz(tmp_path, name="link.json")
    assert (tmp_path / "real" / "seq.npz").is_file() and not (tmp_path / "link.npz").exists()
    assert CompiledSpec.load(tmp_path / "link.json").name == "sequential"


def test_npz_needs_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    seq = str(SPECS / "sequential.sa")
    assert main(["compile", seq, "--tables", "npz"]) == 2
    assert "--tables npz writes a sidecar file: give -o OUT.json" in capsys.readouterr().err
    assert main(["compile", seq, "--tables", "npz", "-o", str(tmp_path / "x.npz")]) == 2
    assert "does not end in .npz" in capsys.readouterr().err
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert main(["compile", seq, "--tables", "npz", "-o", str(fifo)]) == 2
    assert "needs a regular file" in capsys.readouterr().err
    fifo.unlink()
    out = tmp_path / "thermo.json"  # no dense tables: nothing to put beside it
    assert (
        main(
            [
                "compile",
                str(SPECS / "examples" / "thermostat.sa"),
                "--tables",
                "npz",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thermo.json"]
    assert CompiledSpec.load(out).name == "thermostat"


# -- the JSON Schema -----------------------------------------------------------------------


def test_sadsl_schema_prints_the_shipped_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "compiled"]) == 0
    assert capsys.readouterr().out == schema_text("compiled")
    assert main(["schema", "nosuch"]) == 2  # the registry decides what exists
    jsonschema.Draft202012Validator.check_schema(schema("compiled"))


@pytest.mark.parametrize("path", GOLDEN, ids=[p.stem for p in GOLDEN])
def test_golden_files_follow_the_schema(path: Path) -> None:
    jsonschema.Draft202012Validator(schema("compiled")).validate(json.loads(path.read_text()))


def test_npz_files_follow_the_schema(tmp_path: Path) -> None:
    data = json.loads(compile_npz(tmp_path).read_text())
    jsonschema.Draft202012Validator(schema("compiled")).validate(data)


def test_the_schema_refuses_what_the_issue_lists() -> None:
    validator = jsonschema.Draft202012Validator(schema("compiled"))
    for change in (
        _set("metric")("l7"),
        _set("regions", "A")("x >= 1\nvar z : int [0, 1]"),
        _set("eta_max")(0),
        _set("next", 0, 0, 0)("x"),
        lambda d: d.pop("eta"),
    ):
        assert not validator.is_valid(tampered(SEQ_DOC, change))


def test_the_package_does_not_need_jsonschema() -> None:
    import ast

    for path in (ROOT / "sadsl").rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                names = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                )
                assert not any(n.split(".")[0] == "jsonschema" for n in names), path


# -- size limits ---------------------------------------------------------------------------

HUGE = "var x, y : int [0, 1000000000]\nregion A = x >= 5\nformula F A\n"


def test_huge_dense_tables_are_refused_before_allocating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "huge.sa"
    spec.write_text(HUGE)
    assert main(["compile", str(spec), "--dense", "yes", "-o", str(tmp_path / "h.json")]) == 1
    err = capsys.readouterr().err
    need = format_bytes(table_bytes(2, (1_000_000_001, 1_000_000_001)))
    assert (
        f"error: the dense tables would need about {need} (2 locations x 1,000,000,001 x "
        f"1,000,000,001 cells), more than the limit of 2.00 GiB [E604]"
    ) in err
    assert "--max-table-memory" in err and "Traceback" not in err
    assert not (tmp_path / "h.json").exists()
    assert main(["compile", str(spec), "-o", str(tmp_path / "h.json")]) == 0  # auto: left out
    assert "the dense tables were left out: 2,000,000,004,000,000,002 location-cells" in (
        capsys.readouterr().err
    )


def test_the_memory_limit_is_overridable() -> None:
    spec = sadsl.load(SPECS / "sequential.sa")
    need = table_bytes(4, (25, 25))
    assert sadsl.compile_spec(spec, max_table_bytes=need).dense
    with pytest.raises(CompileError, match=r"more than the limit of 43.9 KiB \[E604\]"):
        sadsl.compile_spec(spec, max_table_bytes=need - 1)
    assert main(["compile", str(SPECS / "sequential.sa"), "--max-table-memory", "1K"]) == 1
    assert main(["compile", str(SPECS / "sequential.sa"), "--max-table-memory", "lots"]) == 2


def test_docs_state_the_limits_the_code_uses() -> None:
    doc = (ROOT / "docs" / "compiled-format.md").read_text()
    assert f"{DENSE_LIMIT:,}" in doc and "4·10^8" not in doc
    assert format_bytes(TABLE_MEMORY_LIMIT) in doc


def test_every_c_o_and_e6_code_in_the_package_is_documented() -> None:
    import re

    errors = (ROOT / "docs" / "errors.md").read_text()
    documented = set(re.findall(r"^\| ([A-Z]\d{3}) \|", errors, re.MULTILINE))
    emitted: set[str] = set()
    for path in (ROOT / "sadsl").rglob("*.py"):
        emitted |= set(re.findall(r'"([CO]\d{3}|E6\d\d)"', path.read_text(encoding="utf-8")))
    assert {"C001", "C010", "C090", "C091", "O001", "O003", "E603", "E604"} <= emitted
    assert emitted <= documented, sorted(emitted - documented)


def test_sadsl_schema_loads_no_numpy() -> None:
    import subprocess
    import sys

    code = (
        "import sys\nfrom sadsl.cli import main\nmain(['schema', 'compiled'])\n"
        "print('NUMPY', 'numpy' in sys.modules, file=sys.stderr)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0 and "NUMPY False" in done.stderr, done.stderr
    assert json.loads(done.stdout)["$id"] == "urn:sadsl:schema:compiled:1"
