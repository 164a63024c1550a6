"""The box algebra against brute-force enumeration, and SEMANTICS.md D1.8 test vectors."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import eval_pred

import sadsl.regions.algebra as regions_module
from sadsl.ir import CMP_OPS, And, BoolConst, Compare, Expr, Implies, Not, Or
from sadsl.regions import (
    Interval,
    Region,
    Space,
    VarDomain,
    atom,
    contains,
    enumerate_points,
    equivalent,
    region_of,
    set_distance,
    vpd,
    witness,
)
from sadsl.regions._boxes import _subtract_many
from sadsl.syntax import parse

GRID = Space.of([("x", "int", 0, 4), ("y", "int", -1, 2)])
LINE = Space.of([("x", "real", 0, 4)])
POINTS = list(enumerate_points(GRID))
# Rational sample points of the real line: integers, halves and quarters (covers ends).
REAL_POINTS = [(Fraction(k, 4),) for k in range(0, 17)]


def int_predicates() -> st.SearchStrategy[Expr]:
    leaves = st.one_of(
        st.builds(BoolConst, st.booleans()),
        st.builds(
            Compare,
            st.sampled_from(["x", "y"]),
            st.sampled_from(CMP_OPS),
            st.builds(lambda n, d: Fraction(n, d), st.integers(-3, 7), st.sampled_from([1, 1, 2])),
            st.booleans(),
        ),
    )
    return st.recursive(
        leaves,
        lambda s: st.one_of(
            st.builds(Not, s), st.builds(And, s, s), st.builds(Or, s, s), st.builds(Implies, s, s)
        ),
        max_leaves=8,
    )


def real_predicates() -> st.SearchStrategy[Expr]:
    leaves = st.one_of(
        st.builds(BoolConst, st.booleans()),
        st.builds(
            Compare,
            st.just("x"),
            st.sampled_from(CMP_OPS),
            st.builds(lambda n: Fraction(n, 2), st.integers(-1, 9)),
            st.booleans(),
        ),
    )
    return st.recursive(
        leaves,
        lambda s: st.one_of(st.builds(Not, s), st.builds(And, s, s), st.builds(Or, s, s)),
        max_leaves=8,
    )


def members(region: Region, points: list[tuple[object, ...]]) -> set[tuple[object, ...]]:
    return {p for p in points if contains(region, p)}  # type: ignore[arg-type]


def truth(
    expr: Expr, names: tuple[str, ...], points: list[tuple[object, ...]]
) -> set[tuple[object, ...]]:
    return {p for p in points if eval_pred(expr, dict(zip(names, p, strict=True)), {})}  # type: ignore[arg-type]


def brute_distance(p: tuple[int, ...], cells: set[tuple[object, ...]], metric: str) -> float:
    if not cells:
        return math.inf
    if metric == "l1":
        return min(sum(abs(a - b) for a, b in zip(p, c, strict=True)) for c in cells)  # type: ignore[operator,misc]
    return min(max(abs(a - b) for a, b in zip(p, c, strict=True)) for c in cells)  # type: ignore[operator,type-var]


@settings(max_examples=400, deadline=None)
@given(int_predicates())
def test_region_matches_enumeration(expr: Expr) -> None:
    region = region_of(expr, GRID, {})
    assert members(region, POINTS) == truth(expr, GRID.names, POINTS)  # type: ignore[arg-type]
    w = witness(region)
    assert (w is None) == region.empty
    if w is not None:
        assert eval_pred(expr, dict(zip(GRID.names, w, strict=True)), {})
        assert GRID.in_domain(w)


@settings(max_examples=300, deadline=None)
@given(real_predicates())
def test_real_region_matches_sampling(expr: Expr) -> None:
    region = region_of(expr, LINE, {})
    assert members(region, REAL_POINTS) == truth(expr, ("x",), REAL_POINTS)  # type: ignore[arg-type]
    w = witness(region)
    if w is not None:
        assert eval_pred(expr, {"x": w[0]}, {})


@settings(max_examples=300, deadline=None)
@given(int_predicates(), int_predicates())
def test_algebra_is_set_algebra(a: Expr, b: Expr) -> None:
    ra, rb = region_of(a, GRID, {}), region_of(b, GRID, {})
    sa, sb = members(ra, POINTS), members(rb, POINTS)  # type: ignore[arg-type]
    assert members(ra & rb, POINTS) == sa & sb  # type: ignore[arg-type]
    assert members(ra | rb, POINTS) == sa | sb  # type: ignore[arg-type]
    assert members(ra - rb, POINTS) == sa - sb  # type: ignore[arg-type]
    assert members(~ra, POINTS) == set(POINTS) - sa  # type: ignore[arg-type]
    assert (ra - rb).empty == (not (sa - sb))
    assert equivalent(ra, rb) == (sa == sb)


@settings(max_examples=300, deadline=None)
@given(int_predicates(), st.sampled_from(POINTS), st.sampled_from(["l1", "linf"]))
def test_vpd_is_the_exact_infimum(expr: Expr, point: tuple[int, ...], metric: str) -> None:
    region = region_of(expr, GRID, {})
    cells = truth(expr, GRID.names, POINTS)  # type: ignore[arg-type]
    assert vpd(point, region, metric) == brute_distance(point, cells, metric)  # type: ignore[arg-type]


@settings(max_examples=200, deadline=None)
@given(int_predicates(), int_predicates(), st.sampled_from(["l1", "linf"]))
def test_set_distance_is_the_exact_infimum(a: Expr, b: Expr, metric: str) -> None:
    ca = truth(a, GRID.names, POINTS)  # type: ignore[arg-type]
    cb = truth(b, GRID.names, POINTS)  # type: ignore[arg-type]
    expected = min((brute_distance(p, cb, metric) for p in ca), default=math.inf)  # type: ignore[arg-type]
    got = set_distance(region_of(a, GRID, {}), region_of(b, GRID, {}), metric)  # type: ignore[arg-type]
    assert got == expected


def _vpd(
    point: tuple[int, ...],
    text: str,
    lo: int = 0,
    hi: int = 5,
    metric: str = "l1",
    kind: str = "int",
    names: tuple[str, ...] = ("x", "y"),
) -> float:
    decls = "\n".join(f"var {n} : {kind} [{lo}, {hi}]" for n in names)
    spec = parse(f"{decls}\nregion P = {text}\n")
    space = Space.of([(n, kind, lo, hi) for n in names])
    region = region_of(spec.regions[0].expr, space, {})
    return float(vpd(point, region, metric))  # type: ignore[arg-type]


# SEMANTICS.md D1.8: (valuation, predicate, exact L1, L-infinity); int [0,5]^2 unless stated.
D18 = [
    ((0, 0), "x >= 4 & y >= 4", 8, 4, {}),
    ((5, 1), "x >= 4 & y >= 4", 3, 3, {}),
    ((0,), "x >= 2 & x <= 5", 2, 2, {"hi": 10, "names": ("x",)}),
    ((7,), "x >= 2 & x <= 5", 2, 2, {"hi": 10, "names": ("x",)}),
    ((0,), "x >= 2 & x >= 4", 4, 4, {"names": ("x",)}),
    ((4,), "x >= 5 & x <= 3", math.inf, math.inf, {"names": ("x",)}),
    ((0,), "x != 3 & x >= 2", 2, 2, {"names": ("x",)}),
    ((3,), "x != 3", 1, 1, {"names": ("x",)}),
    ((0,), "x != 3", 0, 0, {"names": ("x",)}),
    ((3,), "x > 3", 1, 1, {"names": ("x",)}),
    ((3,), "x > 3", 0, 0, {"names": ("x",), "kind": "real"}),
    ((5,), "x < 3", 3, 3, {"names": ("x",)}),
    ((2, 2), "!(x == 2 & y == 2)", 1, 1, {}),
    ((0, 0), "!(x == 2 & y == 2)", 0, 0, {}),
    ((10, 10), "x >= 30", math.inf, math.inf, {"hi": 24}),
    ((3, 3), "x <= 1 | y >= 5", 2, 2, {}),
    ((0, 0), "(x == 2 & y == 2) | (x == 1 & y == 3)", 4, 2, {}),
    ((2, 3), "true", 0, 0, {}),
    ((2, 3), "false", math.inf, math.inf, {}),
    ((10, 10), "x >= 22 & y >= 22", 24, 12, {"hi": 24}),
    ((10, 10), "x >= 22 & y <= 2", 20, 12, {"hi": 24}),
]


@pytest.mark.parametrize(("point", "text", "l1", "linf", "kw"), D18)
def test_semantics_d18_vectors(
    point: tuple[int, ...], text: str, l1: float, linf: float, kw: dict[str, object]
) -> None:
    assert _vpd(point, text, metric="l1", **kw) == l1  # type: ignore[arg-type]
    assert _vpd(point, text, metric="linf", **kw) == linf  # type: ignore[arg-type]


def test_constant_first_comparisons_mean_what_they_say() -> None:
    spec = parse("var x : int [0, 5]\nregion A = 3 <= x\nregion B = 2 > x\n")
    sp = Space.of([("x", "int", 0, 5)])
    a = region_of(spec.regions[0].expr, sp, {})
    b = region_of(spec.regions[1].expr, sp, {})
    assert {p[0] for p in enumerate_points(sp) if contains(a, p)} == {3, 4, 5}
    assert {p[0] for p in enumerate_points(sp) if contains(b, p)} == {0, 1}


def test_vpd_zero_is_not_satisfaction_for_strict_reals() -> None:
    region = atom(LINE, "x", ">", 3)
    assert vpd((3,), region) == 0
    assert not contains(region, (3,))
    assert contains(region, (Fraction(13, 4),))


def test_int_atoms_round_non_integer_constants() -> None:
    sp = Space.of([("x", "int", 0, 9)])
    for op, k, expected in [
        ("<", 2.5, {0, 1, 2}),
        ("<=", 2.5, {0, 1, 2}),
        (">", 2.5, set(range(3, 10))),
        (">=", 2.5, set(range(3, 10))),
        ("==", 2.5, set()),
        ("!=", 2.5, set(range(10))),
    ]:
        got = {p[0] for p in enumerate_points(sp) if contains(atom(sp, "x", op, Fraction(k)), p)}  # type: ignore[arg-type]
        assert got == expected, (op, k)


def test_subtraction_produces_disjoint_boxes() -> None:
    full = GRID.full()
    hole = atom(GRID, "x", "==", 2) & atom(GRID, "y", "==", 0)
    rest = full - hole
    assert len(members(rest, POINTS)) == len(POINTS) - 1  # type: ignore[arg-type]
    for a, b in itertools.combinations(rest.boxes, 2):
        assert (Region(GRID, (a,)) & Region(GRID, (b,))).empty


def test_empty_domain_space_is_empty() -> None:
    sp = Space.of([("x", "int", 3, 1)])
    assert sp.full().empty
    assert atom(sp, "x", ">=", 0).empty


# -- the fast paths for large inputs (issue 19) -----------------------------------------------

CUBE = Space.of([("x", "int", 0, 5), ("y", "int", 0, 5), ("z", "int", 0, 3)])
CUBE_POINTS = list(enumerate_points(CUBE))
HALF = Space.of([("x", "real", 0, 4), ("y", "int", 0, 3)])
HALF_POINTS = [(Fraction(k, 4), j) for k in range(17) for j in range(4)]


def _boxes(space: Space) -> st.SearchStrategy[Region]:
    """Unions of up to 12 random boxes (with open ends on real axes)."""

    def interval(v: object, lo: int, hi: int, lo_open: bool, hi_open: bool) -> Interval:
        assert isinstance(v, VarDomain)
        a, b = sorted((lo, hi))
        if v.kind == "int":
            return Interval(max(a, int(v.lo)), min(b, int(v.hi)))
        return Interval(Fraction(a, 2), Fraction(b, 2), lo_open, hi_open)

    box = st.tuples(
        *[
            st.builds(
                interval,
                st.just(v),
                st.integers(-1, 8),
                st.integers(-1, 8),
                st.booleans(),
                st.booleans(),
            )
            for v in space.variables
        ]
    )
    return st.lists(box, max_size=12).map(
        lambda bs: Region(space, tuple(b for b in bs if not any(i.empty for i in b)))
    )


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_subtracting_many_boxes_is_set_difference(data: st.DataObject) -> None:
    """The near-linear A - B (used for large B) against enumeration and the plain loop."""
    for space, points in ((CUBE, CUBE_POINTS), (HALF, HALF_POINTS)):
        a, b = data.draw(_boxes(space)), data.draw(_boxes(space))
        fast = Region(space, _subtract_many(a.boxes, b.boxes, space.kinds))
        want = members(a, points) - members(b, points)  # type: ignore[arg-type]
        assert members(fast, points) == want  # type: ignore[arg-type]
        assert members(a - b, points) == want  # type: ignore[arg-type]
        assert len(set(fast.boxes)) == len(fast.boxes)


def test_large_subtractions_take_the_fast_path(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []
    real = regions_module._subtract_many

    def spy(*args: object) -> tuple[object, ...]:
        calls.append(1)
        return real(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(regions_module, "_subtract_many", spy)
    space = Space.of([("x", "int", 0, 9), ("y", "int", 0, 9), ("z", "int", 0, 3)])
    cells = {(i, j, (i * j) % 4) for i in range(10) for j in range(10)}
    union = Region(
        space, tuple((Interval(a, a), Interval(b, b), Interval(c, c)) for a, b, c in cells)
    )
    rest = space.full() - union
    assert calls, "100 x (1 + 100) box pairs should use the fast subtraction"
    every = list(enumerate_points(space))
    assert members(rest, every) == set(every) - cells  # type: ignore[arg-type]


def test_long_unions_are_joined_at_once() -> None:
    """A chain of 3,000 '|' (once quadratic) gives exactly its points, and fast."""
    pts = sorted({(i * 7 % 100, i * 13 % 100, i * 29 % 100) for i in range(3000)})
    space = Space.of([("x", "int", 0, 99), ("y", "int", 0, 99), ("z", "int", 0, 99)])
    text = " | ".join(f"(x == {a} & y == {b} & z == {c})" for a, b, c in pts)
    expr = parse(f"var x : int [0, 99]\nregion P = {text}\n").regions[0].expr
    region = region_of(expr, space, {})
    assert len(region.boxes) == len(pts)
    assert {witness(Region(space, (b,))) for b in region.boxes} == set(pts)
    rest = space.full() - region
    assert all(not contains(rest, p) for p in pts[:50])
    assert contains(rest, (0, 0, 1)) == ((0, 0, 1) not in pts)


@settings(max_examples=60, deadline=None)
@given(st.lists(int_predicates(), min_size=17, max_size=24))
def test_long_union_is_the_union(parts: list[Expr]) -> None:
    expr: Expr = parts[0]
    for p in parts[1:]:
        expr = Or(expr, p)
    want: set[tuple[object, ...]] = set()
    for p in parts:
        want |= truth(p, GRID.names, POINTS)  # type: ignore[arg-type]
    assert members(region_of(expr, GRID, {}), POINTS) == want  # type: ignore[arg-type]
