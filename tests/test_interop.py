"""HOA export and import (sadsl.interop): round trips over every spec in specs/, the CLI, the API.

The exported file is read back with sadsl's own HOA reader and compared letter by letter:
for every state and every valuation of the atomic propositions that some point of the domain
has, the HOA edge that applies must lead where the compiled automaton goes.  The import of
that file (``automaton from``, bindings from its ``sadsl-`` headers) must give the same
locations, edges, eta and Phi_sym, and a language-equivalent automaton.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import ROOT
from strategies import NAMES, predicates

import sadsl
from sadsl.checks import analyse
from sadsl.checks.hoa.labels import label_region
from sadsl.checks.hoa.read import read_graph
from sadsl.cli import main
from sadsl.compile import CompiledSpec, compile_automaton
from sadsl.errors import SpecError, SpecSyntaxError
from sadsl.interop import from_hoa, import_stub, to_hoa
from sadsl.interop.hoa_atoms import atom_exprs, letters
from sadsl.ir import AutomatonImport, Binding, Spec
from sadsl.regions import Region, contains, region_of, witness
from sadsl.symbolic import SymbolicAutomaton
from sadsl.syntax import format_spec, parse
from sadsl.syntax.hoa import parse_hoa

SPECS = sorted((ROOT / "specs").rglob("*.sa"))
IDS = [str(p.relative_to(ROOT / "specs")) for p in SPECS]


@pytest.fixture(scope="module")
def compiled() -> dict[Path, CompiledSpec]:
    return {p: sadsl.compile_spec(sadsl.load(p), dense=False) for p in SPECS}


def _cells(auto: SymbolicAutomaton, regions: list[Region]) -> list[tuple[int, tuple[object, ...]]]:
    """Every non-empty cell of the partition of the domain by ``regions``, with a point."""
    return letters(regions, auto.space)  # type: ignore[return-value]


def test_letters_are_exactly_the_possible_valuations() -> None:
    """Brute force on a small int domain: the letters are the valuations some point has."""
    c = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "examples" / "patrol.sa"))
    auto = c.automaton
    exprs, _ = atom_exprs([e.guard for e in auto.edges], auto.region_exprs)
    regions = [region_of(e, auto.space, auto.regions) for e in exprs]
    from sadsl.regions import enumerate_points

    seen = {
        sum(1 << i for i, r in enumerate(regions) if contains(r, p))
        for p in enumerate_points(auto.space)
    }
    assert {m for m, _ in letters(regions, auto.space)} == seen


@pytest.mark.parametrize("path", SPECS, ids=IDS)
def test_export_is_the_same_automaton_on_every_letter(
    path: Path, compiled: dict[Path, CompiledSpec]
) -> None:
    c = compiled[path]
    auto = c.automaton
    text = to_hoa(c)
    graph = read_graph(parse_hoa(text, "export.hoa"))
    assert graph.n_states == c.n_locations and graph.initial == c.initial
    assert graph.state_names == c.locations
    assert graph.marked_states == {c.accepting} and graph.acceptance == "buchi"
    exprs, _ = atom_exprs([e.guard for e in auto.edges], auto.region_exprs)
    regions = [region_of(e, auto.space, auto.regions) for e in exprs]
    space = auto.space
    lets = letters(regions, space)
    assert lets, "a checked domain is not empty"
    for q in range(c.n_locations):
        for mask, point in lets:
            hoa = {
                t.dst
                for t in graph.transitions
                if t.src == q and contains(label_region(t.label, regions, {}, space), point)
            }
            assert hoa == {auto.step(q, point)}, (path.name, q, mask)
    if "deterministic complete" in text:  # claimed: a partition of every valuation
        from sadsl.syntax.hoa_model import LabelAnd, LabelAP, LabelConst, LabelNot, LabelOr

        def holds(label: object, m: int) -> bool:
            match label:
                case LabelConst(value):
                    return value
                case LabelAP(i):
                    return bool(m >> i & 1)
                case LabelNot(a):
                    return not holds(a, m)
                case LabelAnd(a, b):
                    return holds(a, m) and holds(b, m)
                case LabelOr(a, b):
                    return holds(a, m) or holds(b, m)
            raise TypeError(label)

        for q in range(c.n_locations):
            out = [t for t in graph.transitions if t.src == q]
            for m in range(1 << len(regions)):
                assert sum(holds(t.label, m) for t in out) == 1, (path.name, q, m)


def _language_equivalent(a: SymbolicAutomaton, b: SymbolicAutomaton) -> bool:
    """Product exploration over the cells of both automata's guards (exhaustive)."""
    regions = [e.region for e in a.edges] + [e.region for e in b.edges]
    cells = [a.space.full()]
    for r in regions:
        cells = [c for cell in cells for c in (cell & r, cell - r) if not c.empty]
    points = [witness(c) for c in cells]
    seen = {(a.initial, b.initial)}
    stack = list(seen)
    while stack:
        p, q = stack.pop()
        if (p in a.accepting) != (q in b.accepting):
            return False
        for pt in points:
            assert pt is not None
            nxt = (a.step(p, pt), b.step(q, pt))
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return True


@pytest.mark.parametrize("path", SPECS, ids=IDS)
def test_round_trip_through_hoa(path: Path, compiled: dict[Path, CompiledSpec]) -> None:
    """.sa -> HOA -> .sa (automaton from ...): the same automaton, eta and Phi_sym."""
    c = compiled[path]
    text = to_hoa(c)
    stub = import_stub(text, "exported.hoa")
    spec = parse(stub, "stub.sa")
    assert isinstance(spec.body, AutomatonImport)
    result = analyse(spec, read_hoa=lambda p: (text, p))
    assert result.ok, [d.message for d in result.diagnostics]
    assert result.automaton is not None
    back = compile_automaton(result.automaton, c.name, dense=False)
    assert back.locations == c.locations
    assert np.array_equal(back.edge_src, c.edge_src) and np.array_equal(back.edge_dst, c.edge_dst)
    assert np.array_equal(back.eta, c.eta) and np.array_equal(back.phi_sym, c.phi_sym)
    assert _language_equivalent(back.automaton, c.automaton)
    assert format_spec(spec) == stub  # the stub is canonical: `sadsl fmt` keeps it


def test_language_check_can_fail(compiled: dict[Path, CompiledSpec]) -> None:
    import dataclasses

    seq = compiled[ROOT / "specs" / "sequential.sa"].automaton
    formula = compiled[ROOT / "specs" / "formulas" / "sequential.sa"].automaton
    assert _language_equivalent(seq, formula)  # the paper's two forms of one task
    shortcut = dataclasses.replace(seq, accepting=frozenset({2, 3}))  # accept after A, B
    assert not _language_equivalent(seq, shortcut)


# -- the CLI --------------------------------------------------------------------------------


def test_export_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "reach.hoa"
    assert main(["export", "specs/reach.sa", "--format", "hoa", "-o", str(out)]) == 0
    assert out.read_text().startswith("HOA: v1\n")
    capsys.readouterr()
    assert main(["export", "specs/reach.sa"]) == 0
    assert capsys.readouterr().out == out.read_text()
    assert main(["export", "specs/reach.sa", "--format", "dot"]) == 2


def test_import_in_a_spec_file_and_fmt(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "sub").mkdir()
    hoa = tmp_path / "sub" / "task.hoa"
    assert main(["export", "specs/examples/reach_avoid.sa", "-o", str(hoa)]) == 0
    stub = import_stub(hoa.read_text(), "sub/task.hoa")
    spec_file = tmp_path / "task.sa"
    spec_file.write_text(stub)
    capsys.readouterr()
    assert main(["check", str(spec_file)]) == 0
    assert main(["fmt", "--check", str(spec_file)]) == 0
    capsys.readouterr()
    assert main(["fmt", "--expand", str(spec_file)]) == 0
    expanded = capsys.readouterr().out
    assert "automaton {" in expanded and "start -> done on goal" in expanded
    again = sadsl.compile_spec(parse(expanded))
    original = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "examples" / "reach_avoid.sa"))
    assert list(again.eta) == list(original.eta) and list(again.phi_sym) == list(original.phi_sym)
    # the path is relative to the spec file, not to the working directory
    done = subprocess.run(
        [sys.executable, "-m", "sadsl", "check", "task.sa"], cwd=tmp_path, capture_output=True
    )
    assert done.returncode == 0


def test_export_needs_a_valid_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.sa"
    bad.write_text("var x : int [0, 5]\nformula F y\n")
    assert main(["export", str(bad)]) == 1
    assert "E105" in capsys.readouterr().err


# -- the API ----------------------------------------------------------------------------------

SPOT_FA = (ROOT / "tests" / "hoa" / "good" / "spot_fa.hoa").read_text()


def test_from_hoa_builds_a_checked_spec() -> None:
    spec = from_hoa(SPOT_FA, {"a": "goal"}, "var x : int [0, 9]\nregion goal = x >= 8")
    c = sadsl.compile_spec(spec)
    assert c.locations == ("s1", "s0") and c.accepting == 1
    assert c.step(0, {"x": 8}) == 1 and c.step(0, {"x": 7}) == 0
    assert list(c.eta) == [1, 0]


def test_from_hoa_takes_ir_predicates_and_reports_every_problem() -> None:
    from sadsl.ir import Compare

    spec = from_hoa(SPOT_FA, {"a": Compare("x", ">=", 8)}, "var x : int [0, 9]")  # type: ignore[arg-type]
    assert sadsl.compile_spec(spec).n_locations == 2
    with pytest.raises(SpecError) as info:
        from_hoa(SPOT_FA, {"b": "x >= 1"}, "var x : int [0, 9]")
    assert [d.code for d in info.value.diagnostics] == ["H102", "H103"]
    with pytest.raises(SpecError) as info:
        from_hoa(SPOT_FA.replace("Inf(0)", "Fin(0)"), {"a": "x >= 1"}, "var x : int [0, 9]")
    assert [d.code for d in info.value.diagnostics] == ["H019"]
    with pytest.raises(SpecError) as info:
        from_hoa("HOA: v1 --BODY--", {}, "")
    assert [d.code for d in info.value.diagnostics] == ["H003"]
    with pytest.raises(SpecSyntaxError):  # the predicates are .sa text
        from_hoa(SPOT_FA, {"a": "x >=="}, "var x : int [0, 9]")


def test_to_hoa_of_a_symbolic_automaton_and_the_public_names() -> None:
    c = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "sequential.sa"))
    assert sadsl.to_hoa(c.automaton, "x").startswith('HOA: v1\nname: "x"\n')
    assert sadsl.from_hoa is from_hoa


# -- printing ``automaton from`` ------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(
    st.text(st.characters(blacklist_categories=("Cs", "Cc")), max_size=12),
    st.lists(st.tuples(NAMES, predicates()), max_size=4),
)
def test_imports_print_and_parse_back(path: str, binds: list[tuple[str, object]]) -> None:
    body = AutomatonImport(path, tuple(Binding(a, e) for a, e in binds))  # type: ignore[arg-type]
    spec = Spec(None, (), (), body)
    assert parse(format_spec(spec)) == spec


def test_long_bindings_get_one_line_each() -> None:
    binds = ", ".join(f"near{i} = x >= {i} & x <= 9" for i in range(6))
    spec = parse(f'var x : int [0, 9]\nautomaton from "f.hoa" with {binds}\n')
    text = format_spec(spec)
    assert 'automaton from "f.hoa" with\n  near0 = x >= 0 & x <= 9,\n' in text
    assert parse(text) == spec


def _many_comparisons(n: int, independent: bool) -> str:
    """A spec whose guard compares ``n`` times (one variable, or n independent ones)."""
    if independent:
        decls = "".join(f"var v{i} : int [0, 1]\n" for i in range(n))
        guard = " | ".join(f"v{i} == 1" for i in range(n))
    else:
        decls = "var x : int [0, 20]\n"
        guard = " | ".join(f"x == {i}" for i in range(n))
    return decls + (
        f"automaton {{\n  initial q0\n  accepting q1\n  q0 -> q1 on {guard}\n"
        "  q0 -> q0 on else\n  q1 -> q1 on true\n}\n"
    )


def test_export_with_many_propositions_is_exact_on_possible_letters() -> None:
    """Past 12 APs the labels are not made a partition of every valuation (and the header
    does not claim it), but they still agree with the automaton on every possible letter."""
    c = sadsl.compile_spec(parse(_many_comparisons(13, independent=False)))
    text = to_hoa(c)
    assert "AP: 13" in text and "deterministic" not in text
    graph = read_graph(parse_hoa(text))
    auto = c.automaton
    exprs, _ = atom_exprs([e.guard for e in auto.edges], auto.region_exprs)
    regions = [region_of(e, auto.space, auto.regions) for e in exprs]
    for _, point in letters(regions, auto.space):
        for q in range(c.n_locations):
            hoa = {
                t.dst
                for t in graph.transitions
                if t.src == q and contains(label_region(t.label, regions, {}, auto.space), point)
            }
            assert hoa == {auto.step(q, point)}


def test_export_refuses_too_many_valuations(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "wide.sa"
    spec.write_text(_many_comparisons(13, independent=True))
    assert main(["export", str(spec)]) == 1
    err = capsys.readouterr().err
    assert "[H112]" in err and "more than 4096 possible valuations" in err
