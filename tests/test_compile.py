"""The compiler: SEMANTICS.md vectors (D2.5, D2.6, D3.5, D3.6, D4.3) and brute-force oracles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from paths import ROOT

import sadsl
from sadsl.checks import analyse
from sadsl.compile import CompiledSpec, compile_spec, hausdorff, lavaei_potential
from sadsl.errors import CompileError
from sadsl.regions import contains, enumerate_points, set_distance, vpd
from sadsl.symbolic import SymbolicAutomaton

SPECS = ROOT / "specs"


def load(name: str) -> sadsl.Spec:
    return sadsl.load(SPECS / name)


def edge(c: CompiledSpec, src: str, dst: str) -> int:
    s, d = c.location_index(src), c.location_index(dst)
    for i, (a, b) in enumerate(zip(c.edge_src, c.edge_dst, strict=True)):
        if (a, b) == (s, d):
            return i
    raise KeyError((src, dst))


def regions_of(spec: sadsl.Spec) -> dict[str, object]:
    auto = analyse(spec).automaton
    assert auto is not None
    return dict(auto.regions)


SEQ_PAPER = (
    (SPECS / "sequential.sa").read_text().replace("y <= 2", "y <= 3").replace("x <= 2", "x <= 3")
)


# -- D2.5 / D2.6: region distances --------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "pair", "d_set", "d_h"),
    [
        ("code", ("A", "B"), 20, 22),
        ("code", ("B", "C"), 40, 44),
        ("code", ("A", "C"), 20, None),
        ("paper", ("A", "B"), 19, 22),
        ("paper", ("B", "C"), 38, 43),
        ("paper", ("A", "C"), 19, None),
    ],
)
def test_d25_sequential_distances(
    text: str, pair: tuple[str, str], d_set: int, d_h: int | None
) -> None:
    spec = load("sequential.sa") if text == "code" else sadsl.parse(SEQ_PAPER)
    r = regions_of(spec)
    a, b = r[pair[0]], r[pair[1]]
    assert set_distance(a, b) == d_set  # type: ignore[arg-type]
    if d_h is not None:
        assert hausdorff(a, b) == d_h  # type: ignore[arg-type]


def test_d25_complement_distances() -> None:
    r = regions_of(load("sequential.sa"))
    a = r["A"]
    assert set_distance(~a, a) == 1  # type: ignore[operator]
    assert hausdorff(~a, a) == 44  # type: ignore[operator,arg-type]


def test_d26_branching_distances() -> None:
    r = regions_of(load("branching.sa"))
    a, b, c, d = (r[k] for k in "ABCD")
    assert set_distance(a, b | c) == 4 and hausdorff(a, b | c) == 28  # type: ignore[operator,arg-type]
    assert set_distance(b | c, d) == 6 and hausdorff(b | c, d) == 14  # type: ignore[operator,arg-type]
    assert set_distance(c, d) == 13 and hausdorff(c, d) == 14  # type: ignore[arg-type]


# -- D3.6: eta, Phi_sym, Phi ----------------------------------------------------------------


def test_d36_sequential() -> None:
    c = compile_spec(load("sequential.sa"))
    assert c.eta.tolist() == [3, 2, 1, 0]
    expect = {
        ("q0", "q1"): 60,
        ("q1", "q2"): 40,
        ("q2", "qF"): 0,
        ("q0", "q0"): 61,
        ("q1", "q1"): 41,
        ("q2", "q2"): 1,
    }
    for (s, d), v in expect.items():
        assert c.phi_sym[edge(c, s, d)] == v
    assert c.potential is not None
    q = c.location_index
    assert c.potential[q("q0"), 10, 10] == 84
    assert c.potential[q("q0"), 0, 0] == 104
    assert c.potential[q("q1"), 23, 23] == 61
    assert c.potential[q("q1"), 12, 12] == 60
    assert c.potential[q("q2"), 23, 1] == 42
    assert c.potential[q("q2"), 12, 12] == 20
    assert (c.potential[q("qF")] == 0).all()


def test_d36_sequential_hausdorff() -> None:
    c = compile_spec(load("sequential.sa"), region_distance="hausdorff")
    expect = {
        ("q0", "q1"): 66,
        ("q1", "q2"): 44,
        ("q2", "qF"): 0,
        ("q0", "q0"): 110,
        ("q1", "q1"): 88,
        ("q2", "q2"): 44,
    }
    for (s, d), v in expect.items():
        assert c.phi_sym[edge(c, s, d)] == v
    assert c.potential is not None
    assert c.potential[0, 10, 10] == 90


def test_d36_sequential_paper_regions() -> None:
    c = compile_spec(sadsl.parse(SEQ_PAPER))
    assert c.phi_sym[edge(c, "q0", "q1")] == 57
    assert c.phi_sym[edge(c, "q1", "q2")] == 38
    assert c.potential is not None
    assert c.potential[0, 10, 10] == 81


def test_d36_branching() -> None:
    c = compile_spec(load("branching.sa"))
    assert c.eta.tolist() == [2, 2, 1, 0]
    expect = {
        ("q0", "q1"): 10,
        ("q0", "q2"): 13,
        ("q1", "q2"): 6,
        ("q2", "qF"): 0,
        ("q0", "q0"): 11,
        ("q1", "q1"): 7,
        ("q2", "q2"): 1,
    }
    for (s, d), v in expect.items():
        assert c.phi_sym[edge(c, s, d)] == v
    assert c.potential is not None
    assert c.potential[0, 0, 0] == 24
    assert c.potential[1, 0, 14] == 11
    assert c.potential[2, 14, 0] == 14
    assert c.potential[2, 6, 14] == 8
    h = compile_spec(load("branching.sa"), region_distance="hausdorff")
    expect_h = {
        ("q0", "q1"): 42,
        ("q0", "q2"): 14,
        ("q1", "q2"): 14,
        ("q2", "qF"): 0,
        ("q0", "q0"): 40,
        ("q1", "q1"): 30,
        ("q2", "q2"): 28,
    }
    for (s, d), v in expect_h.items():
        assert h.phi_sym[edge(h, s, d)] == v
    assert h.potential is not None
    assert h.potential[0, 0, 0] == 28
    assert h.potential[1, 0, 14] == 19


def test_d35_real_strict_filter() -> None:
    spec = sadsl.parse(
        "var x : real [0, 10]\nautomaton {\n initial q0\n accepting qF\n"
        " q0 -> qF on x >= 9\n q0 -> q1 on x > 5 & x < 9\n q0 -> q0 on x <= 5\n"
        " q1 -> qF on x >= 9\n q1 -> q1 on x < 9\n qF -> qF on true\n}\n"
    )
    c = compile_spec(spec)
    assert not c.dense
    assert c.eta.tolist() == [1, 1, 0]
    assert c.phi_sym[edge(c, "q0", "q1")] == 0
    assert c.potential_at(c.location_index("q0"), {"x": 5}) == 0  # the paper keeps q0 -> q1
    assert c.potential_at(c.location_index("q0"), {"x": 9}) == 0
    assert c.potential_at(c.location_index("q0"), {"x": 2}) == 3
    assert c.step(0, {"x": 5}) == c.location_index("q0")
    assert c.step(0, {"x": 5.5}) == c.location_index("q1")
    with pytest.raises(ValueError, match="outside the domain"):
        c.step(0, {"x": 11})


def test_d35_int_not_equal() -> None:
    spec = sadsl.parse(
        "var x : int [0, 4]\nautomaton {\n initial q0\n accepting qF\n"
        " q0 -> qF on x != 2\n q0 -> q0 on x == 2\n qF -> qF on true\n}\n"
    )
    c = compile_spec(spec)
    assert c.potential is not None
    assert c.potential[0, 2] == 1
    assert c.potential[0, 0] == 0


def test_normalisation_merges_sinks_and_keeps_names() -> None:
    c = compile_spec(load("examples/reach_avoid.sa"))
    assert c.rejecting is not None
    assert c.locations[c.rejecting] == "burnt"
    assert c.locations[c.accepting] == "done"
    assert math.isinf(c.eta[c.rejecting])
    assert math.isinf(c.phi_sym[edge(c, "start", "burnt")])
    assert c.potential is not None
    live_max = c.potential[c.location_index("start")].max()
    assert c.phi_rej == live_max
    assert (c.potential[c.rejecting] == live_max).all()
    spec = sadsl.parse(
        "var x : int [0, 3]\nautomaton {\n initial a\n accepting f1, f2\n"
        " a -> f1 on x == 0\n a -> f2 on x == 1\n a -> d1 on x == 2\n a -> d2 on x == 3\n"
        " f1 -> f2 on true\n f2 -> f2 on true\n d1 -> d2 on true\n d2 -> d1 on true\n}\n"
    )
    m = compile_spec(spec)
    assert m.locations == ("a", "qF", "qR")
    assert dict(m.merged) == {"a": "a", "f1": "qF", "f2": "qF", "d1": "qR", "d2": "qR"}
    assert m.next_table is not None
    assert m.next_table[0].tolist() == [1, 1, 2, 2]
    assert m.edge_guard[edge(m, "a", "qF")] == "x == 0 | x == 1"


def test_lavaei_d43() -> None:
    seq = compile_spec(load("sequential.sa"))
    assert np.allclose(lavaei_potential(seq.eta, seq.initial, 0.5), [0, 1 / 6, 1 / 3, 1])
    br = compile_spec(load("branching.sa"))
    assert np.allclose(lavaei_potential(br.eta, br.initial, 0.5), [0, 0, 1 / 4, 1])
    reach = compile_spec(load("reach.sa"))
    lav = lavaei_potential(reach.eta, reach.initial, 0.5)
    assert reach.rejecting is not None
    assert lav[reach.accepting] == 1
    assert lav[reach.rejecting] == -0.5
    others = [q for q in range(reach.n_locations) if q not in (reach.accepting, reach.rejecting)]
    assert np.all(lav[others] == 0)


def test_d36_bounded_reach() -> None:
    c = compile_spec(load("reach.sa"))
    assert c.n_locations == 17
    assert c.rejecting is not None
    counters = [q for q in range(c.n_locations) if q not in (c.accepting, c.rejecting)]
    assert all(c.eta[q] == 1 for q in counters)
    assert c.eta_max == 2
    for i in range(len(c.edge_src)):
        s, d = int(c.edge_src[i]), int(c.edge_dst[i])
        if s in counters and d == c.accepting:
            assert c.phi_sym[i] == 0
        elif s in counters and d in counters:
            assert c.phi_sym[i] == 1
        elif s in counters and d == c.rejecting:
            assert math.isinf(c.phi_sym[i])
    assert c.potential is not None
    for q in counters:
        for (x, y), v in {(0, 0): 8, (3, 3): 2, (4, 3): 1, (2, 5): 2}.items():
            assert c.potential[q, x, y] == v
    assert c.phi_rej == 8
    assert c.next_table is not None
    assert c.next_table[c.initial, 0, 0] != c.initial  # reading s0 = (0,0) moves c0 -> c1


def test_d36_recurrence_informative() -> None:
    c = compile_spec(load("recurrence.sa"))
    assert c.n_locations == 237
    assert c.eta[c.initial] == 12
    assert c.next_table is not None and c.potential is not None
    q1 = int(c.next_table[c.initial, 1, 2])
    assert c.potential[q1, 1, 2] == 6


def test_d36_bounded_reach_hausdorff() -> None:
    c = compile_spec(load("reach.sa"), region_distance="hausdorff")
    counters = [q for q in range(c.n_locations) if q not in (c.accepting, c.rejecting)]
    for i in range(len(c.edge_src)):
        if int(c.edge_src[i]) in counters and int(c.edge_dst[i]) in counters:
            assert c.phi_sym[i] == 8


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(["x >= 2", "x <= 1", "y >= 2 | x == 0", "x != 1", "x >= 3 & y >= 3", "y <= 0"]),
    st.sampled_from(["x >= 2", "x <= 1", "y >= 2 | x == 0", "x != 1", "x >= 3 & y >= 3", "y <= 0"]),
    st.sampled_from(["l1", "linf"]),
)
def test_hausdorff_matches_brute_force(a: str, b: str, metric: str) -> None:
    spec = sadsl.parse(
        f"var x : int [0, 3]\nvar y : int [0, 3]\nregion A = {a}\nregion B = {b}\n"
        "formula F A & F B\n"
    )
    r = regions_of(spec)
    ra, rb = r["A"], r["B"]
    pts = list(enumerate_points(ra.space))  # type: ignore[attr-defined]
    ca = [p for p in pts if contains(ra, p)]  # type: ignore[arg-type]
    cb = [p for p in pts if contains(rb, p)]  # type: ignore[arg-type]

    def d(p: tuple[int, ...], q: tuple[int, ...]) -> int:
        diffs = [abs(u - v) for u, v in zip(p, q, strict=True)]
        return sum(diffs) if metric == "l1" else max(diffs)

    def directed(xs: list[tuple[int, ...]], ys: list[tuple[int, ...]]) -> int:
        return max(min(d(p, q) for q in ys) for p in xs)

    expected = max(directed(ca, cb), directed(cb, ca)) if ca and cb else math.inf
    assert hausdorff(ra, rb, metric) == expected  # type: ignore[arg-type]


def test_zero_variable_specs_compile() -> None:
    c = compile_spec(
        sadsl.parse("automaton {\n initial a\n accepting b\n a -> b on true\n b -> b on true\n}\n")
    )
    assert c.next_table is not None and c.next_table.tolist() == [1, 1]
    assert c.step(c.initial, {}) == c.accepting
    assert c.potential_at(c.initial, {}) == 0.0


def test_compiled_arrays_are_read_only() -> None:
    c = compile_spec(load("sequential.sa"))
    assert c.potential is not None
    with pytest.raises(ValueError, match="read-only"):
        c.potential[0, 0, 0] = 5.0


def test_hausdorff_refuses_huge_domains() -> None:
    spec = sadsl.parse(
        "var x : int [0, 100000]\nvar y : int [0, 1000]\nregion A = x >= 5\nformula F A\n"
    )
    with pytest.raises(CompileError, match="enumerates the domain"):
        compile_spec(spec, region_distance="hausdorff")


def test_phi_rej_does_not_depend_on_keeping_the_tables() -> None:
    spec = load("reach.sa")
    dense, sparse = compile_spec(spec), compile_spec(spec, dense=False)
    assert sparse.potential is None and sparse.next_table is None
    assert dense.phi_rej == sparse.phi_rej == 8
    assert dense.rejecting is not None
    assert sparse.potential_at(dense.rejecting, {"x": 0, "y": 0}) == 8


def test_hausdorff_refuses_real_domains() -> None:
    with pytest.raises(CompileError, match="only supported for int"):
        compile_spec(load("examples/thermostat.sa"), region_distance="hausdorff")


# -- brute-force oracles --------------------------------------------------------------------


def bellman_ford_phi_sym(auto: SymbolicAutomaton, metric: str = "l1") -> list[float]:
    """Phi_sym by value iteration of the paper's recursion on the line graph (least fixed point)."""
    edges = auto.edges
    val = [0.0 if e.dst in auto.accepting else math.inf for e in edges]
    for _ in range(len(edges) + 1):
        changed = False
        for i, e in enumerate(edges):
            if e.dst in auto.accepting:
                continue
            best = val[i]
            for j, f in enumerate(edges):
                if f.src == e.dst and f.dst != f.src:
                    best = min(best, float(set_distance(e.region, f.region, metric)) + val[j])  # type: ignore[arg-type]
            if best < val[i]:
                val[i], changed = best, True
        if not changed:
            break
    return val


def brute_potential(c: CompiledSpec, q: int, point: tuple[int, ...]) -> float:
    auto = c.automaton
    if q == c.accepting:
        return 0.0
    if math.isinf(c.eta[q]):
        return c.phi_rej
    best = math.inf
    for i, e in enumerate(auto.edges):
        if e.src != q:
            continue
        if c.eta[q] == c.eta[e.dst] and contains(e.region, point):
            continue
        best = min(best, float(vpd(point, e.region, c.metric)) + c.phi_sym[i])
    return best


def check_against_oracles(c: CompiledSpec) -> None:
    auto = c.automaton
    assert c.phi_sym.tolist() == bellman_ford_phi_sym(auto, c.metric)
    if c.next_table is None or c.potential is None:
        return
    lo = [int(v.lo) for v in c.space.variables]
    live_values = []
    for q in range(c.n_locations):
        for point in enumerate_points(c.space):
            idx = (q, *(p - base for p, base in zip(point, lo, strict=True)))
            matches = [e.dst for e in auto.edges if e.src == q and contains(e.region, point)]
            assert matches == [int(c.next_table[idx])]
            assert c.potential[idx] == brute_potential(c, q, point)
            if q != c.accepting and not math.isinf(c.eta[q]):
                live_values.append(float(c.potential[idx]))
    assert c.phi_rej == max(live_values, default=0.0)


@pytest.mark.parametrize(
    "name", ["sequential.sa", "branching.sa", "reach.sa", "examples/reach_avoid.sa"]
)
def test_tables_match_oracles(name: str) -> None:
    check_against_oracles(compile_spec(load(name)))


def test_recurrence_tables_match_oracles() -> None:
    check_against_oracles(compile_spec(load("recurrence.sa")))


@st.composite
def random_automata(draw: st.DrawFn) -> str:
    n = draw(st.integers(2, 5))
    preds = st.sampled_from(
        ["x >= 2", "x <= 1", "y >= 2", "y <= 0", "x == 2 | y == 1", "x != 1", "x >= 3 & y >= 3"]
    )
    acc = draw(st.integers(0, n - 1))
    lines = [
        "var x : int [0, 3]",
        "var y : int [0, 3]",
        "automaton {",
        "  initial q0",
        f"  accepting q{acc}",
    ]
    for q in range(n):
        if q == acc:
            lines.append(f"  q{q} -> q{q} on true")
            continue
        k = draw(st.integers(0, 2))
        used: list[str] = []
        for _ in range(k):
            p = draw(preds)
            guard = p if not used else f"({p}) & !({' | '.join(used)})"
            used.append(p)
            lines.append(f"  q{q} -> q{draw(st.integers(0, n - 1))} on {guard}")
        lines.append(f"  q{q} -> q{draw(st.integers(0, n - 1))} on else")
    lines.append("}")
    return "\n".join(lines) + "\n"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_automata(), st.sampled_from(["l1", "linf"]))
def test_random_automata_match_oracles(text: str, metric: str) -> None:
    spec = sadsl.parse(text, check=False)
    assume(analyse(spec).automaton is not None)
    check_against_oracles(compile_spec(spec, metric=metric))  # type: ignore[arg-type]


# -- export -----------------------------------------------------------------------------------


def all_specs() -> list[Path]:
    return sorted(p for p in SPECS.rglob("*.sa"))


@pytest.mark.parametrize("path", all_specs(), ids=lambda p: str(p.relative_to(SPECS)))
def test_json_round_trip(path: Path) -> None:
    c = compile_spec(sadsl.load(path))
    again = CompiledSpec.from_json(c.to_json())
    assert again == c
    if c.dense:
        assert again.next_table is not None and c.next_table is not None
        assert np.array_equal(again.next_table, c.next_table)
    data = c.to_dict()
    assert data["format"] == "sadsl-compiled/1"
    for key in ("locations", "initial", "accepting", "rejecting", "eta", "edges"):
        assert key in data
    for e in data["edges"]:
        assert set(e) == {"src", "dst", "guard", "phi_sym"}


def test_dense_layout_is_declaration_order() -> None:
    c = compile_spec(load("sequential.sa"))
    data = c.to_dict()
    assert data["shape"] == [4, 25, 25]
    x, y = 23, 1  # in B
    assert data["next"][c.location_index("q1")][x][y] == c.location_index("q2")
    assert data["potential"][0][10][10] == 84


def test_inputs_are_not_mutated() -> None:
    spec = load("sequential.sa")
    before = sadsl.format_spec(spec)
    compile_spec(spec)
    assert sadsl.format_spec(spec) == before
