"""sadsl.logic: formula -> minimal automaton (sizes, semantics oracles, specs, CLI, errors)."""

from __future__ import annotations

import functools
import io
import re
from collections.abc import Callable, Mapping, Sequence
from contextlib import redirect_stdout
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import ROOT
from strategies import trace_holds

import sadsl
from sadsl import cli
from sadsl.checks import analyse
from sadsl.errors import FormulaTooLargeError
from sadsl.ir import (
    Always,
    And,
    Automaton,
    BoolConst,
    Bounds,
    Compare,
    Else,
    Eventually,
    Expr,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    RegionRef,
    Spec,
    Until,
    iter_subexprs,
)
from sadsl.logic import DEFAULT_MAX_LOCATIONS, expand_spec, translate_formula
from sadsl.logic.alphabet import make_alphabet
from sadsl.logic.guards import guard_maker
from sadsl.logic.residual import Residuals, ResidualTooLarge
from sadsl.regions import Point, Region, Space, contains, enumerate_points, region_of
from sadsl.symbolic import SymbolicAutomaton
from sadsl.syntax import format_expr, format_spec, parse

SPECS = ROOT / "specs"

# -- helpers ---------------------------------------------------------------------------------

DISJOINT = """
var x : int [0, 4]
var y : int [0, 1]
region A = x == 0
region B = x == 1
region C = x == 2
region p = x == 3
"""


def space_env(spec: Spec) -> tuple[Space, dict[str, Region]]:
    """The domain and regions of a spec whose regions are declared in dependency order."""
    space = Space.of([(v.name, v.kind, v.lo, v.hi) for v in spec.variables])
    env: dict[str, Region] = {}
    for r in spec.regions:
        env[r.name] = region_of(r.expr, space, env)
    return space, env


def translate(text: str, **kw: int) -> tuple[Automaton, Space, dict[str, Region]]:
    spec = parse(text)
    space, env = space_env(spec)
    assert isinstance(spec.body, Formula)
    return translate_formula(spec.body, space, env, **kw), space, env


def size(formula: str, header: str = DISJOINT) -> int:
    auto, _, _ = translate(header + f"formula {formula}\n")
    assert auto.locations is not None
    return len(auto.locations)


Step = Callable[[str, Point], str]


def stepper(auto: Automaton, space: Space, env: Mapping[str, Region]) -> Step:
    """delta(q, v), checking that exactly one guard of q holds at v (D6.5 grid oracle)."""
    regions: dict[str, list[tuple[Region, str]]] = {}
    for e in auto.edges:
        assert not isinstance(e.guard, Else)
        regions.setdefault(e.src, []).append((region_of(e.guard, space, env), e.dst))

    @functools.cache
    def step(q: str, v: Point) -> str:
        hits = [dst for r, dst in regions[q] if contains(r, v)]
        assert len(hits) == 1, (q, v, hits)
        return hits[0]

    return step


def run(auto: Automaton, step: Step, word: Sequence[Point]) -> str:
    q = auto.initial[0]
    for v in word:
        q = step(q, v)
    return q


# -- 1. minimal sizes ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("formula", "expected"),
    [
        ("F[0,14] p", 17),
        ("F[0,3] p", 6),
        ("G[0,10] (F[0,2] A & F[0,2] B)", 64),
        ("G[0,10] (F[0,5] A & F[0,5] B)", 237),
        *[
            (f"F[0,{n}] (A & F[0,{n}] (B & F[0,{n}] C))", (n**3 + 3 * n**2 + 8 * n + 9) // 3)
            for n in (1, 2, 3, 5, 10)
        ],
    ],
)
def test_minimal_sizes(formula: str, expected: int) -> None:
    assert size(formula) == expected


def test_nested_sizes_are_the_documented_numbers() -> None:
    assert [(n**3 + 3 * n**2 + 8 * n + 9) // 3 for n in (1, 2, 3, 5, 10, 50)] == [
        7,
        15,
        29,
        83,
        463,
        44_303,
    ]


def test_bounded_reach_structure() -> None:
    """F[0,14] p: counters q0..q14, c_k -> qF on p, c_k -> c_k+1 on !p, q14 -> qR on !p."""
    auto, _, _ = translate(DISJOINT + "formula F[0,14] p\n")
    assert auto.initial == ("q0",) and auto.accepting == ("qF",)
    assert auto.locations == (*(f"q{k}" for k in range(15)), "qF", "qR")
    edges = {(e.src, e.dst): format_expr(e.guard) for e in auto.edges}  # type: ignore[arg-type]
    expected = {(f"q{k}", "qF"): "p" for k in range(15)}
    expected |= {(f"q{k}", f"q{k + 1}"): "!p" for k in range(14)}
    expected |= {("q14", "qR"): "!p", ("qF", "qF"): "true", ("qR", "qR"): "true"}
    assert edges == expected
    assert len(edges) == len(auto.edges)  # exactly one edge per (src, dst)


def test_recurrence_spec_is_237_and_checks() -> None:
    for path in (SPECS / "recurrence.sa", SPECS / "formulas" / "recurrence.sa"):
        spec = sadsl.load(path)
        expanded = expand_spec(spec)
        assert isinstance(expanded.body, Automaton)
        assert expanded.body.locations is not None and len(expanded.body.locations) == 237
        assert not [d for d in sadsl.check(spec) if d.severity == "error"]


def test_locations_are_named_in_breadth_first_order() -> None:
    auto, _, _ = translate(DISJOINT + "formula G[0,4] (F[0,2] A & F[0,2] B)\n")
    assert auto.locations is not None
    live = [q for q in auto.locations if q not in ("qF", "qR")]
    assert live == [f"q{k}" for k in range(len(live))]
    order, seen = ["q0"], {"q0"}
    for q in order:
        for e in auto.edges:
            if e.src == q and e.dst not in seen:
                seen.add(e.dst)
                order.append(e.dst)
    assert [q for q in order if q in live] == live
    pairs = [(e.src, e.dst) for e in auto.edges]
    assert len(pairs) == len(set(pairs))
    assert all(not isinstance(e.guard, type(None)) for e in auto.edges)


# -- 2. guards -------------------------------------------------------------------------------


def test_guards_use_impossible_minterms_as_dont_cares() -> None:
    make = guard_maker((RegionRef("A"), RegionRef("B")), (0b01, 0b10, 0b00))
    assert format_expr(make({0})) == "A"
    assert format_expr(make({2})) == "!A & !B"
    assert format_expr(make({0, 2})) == "!B"
    assert format_expr(make({0, 1, 2})) == "true"
    assert make({0, 1, 2}) == BoolConst(True)


def test_recurrence_letters_and_guards() -> None:
    auto, _, _ = translate(DISJOINT + "formula G[0,10] (F[0,5] A & F[0,5] B)\n")
    guards = {format_expr(e.guard) for e in auto.edges}  # type: ignore[arg-type]
    assert guards <= {"A", "B", "!A & !B", "!A", "!B", "A | B", "true"}


def test_guards_are_over_the_atoms_as_written() -> None:
    text = DISJOINT + "formula F[0,3] (x >= 3 & 1 <= y) U[0,2] !B\n"
    auto, _, _ = translate(text)
    written = {format_expr(a) for a in (Compare("x", ">=", Fraction(3)),)}
    texts = " ".join(format_expr(e.guard) for e in auto.edges)  # type: ignore[arg-type]
    assert "1 <= y" in texts and written.pop() in texts and "B" in texts


# -- 3. the paper specs as formulas ------------------------------------------------------


PAPER = ["reach", "recurrence", "sequential", "branching"]


@pytest.mark.parametrize("name", PAPER)
def test_paper_formula_specs_check(name: str) -> None:
    spec = sadsl.load(SPECS / "formulas" / f"{name}.sa")
    assert isinstance(spec.body, Formula)
    diags = sadsl.check(spec)
    assert not [d for d in diags if d.severity == "error"], diags
    assert cli.main(["check", "-q", str(SPECS / "formulas" / f"{name}.sa")]) == 0


def _joint_letters(a: SymbolicAutomaton, b: SymbolicAutomaton) -> list[Point]:
    """One witness per non-empty cell of the partition by every guard of both automata."""
    cells = [a.space.full()]
    for e in (*a.edges, *b.edges):
        cells = [c for cell in cells for c in (cell & e.region, cell - e.region) if not c.empty]
    return [tuple(i.pick() for i in c.boxes[0]) for c in cells]


def _equivalent(a: SymbolicAutomaton, b: SymbolicAutomaton) -> bool:
    """Product BFS: acceptance agrees at every reachable pair of locations."""
    letters = _joint_letters(a, b)
    start = (a.initial, b.initial)
    seen, todo = {start}, [start]
    while todo:
        p, q = todo.pop()
        if (p in a.accepting) != (q in b.accepting):
            return False
        for v in letters:
            nxt = (a.step(p, v), b.step(q, v))
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return True


def _checked(path: Path) -> SymbolicAutomaton:
    result = analyse(sadsl.load(path))
    assert result.automaton is not None
    return result.automaton


@pytest.mark.parametrize("name", ["sequential", "branching"])
def test_formula_equals_hand_written_automaton(name: str) -> None:
    formula = _checked(SPECS / "formulas" / f"{name}.sa")
    hand = _checked(SPECS / f"{name}.sa")
    assert _equivalent(formula, hand)
    assert formula.n_locations == hand.n_locations == 4


def test_equivalence_check_detects_a_difference() -> None:
    seq = _checked(SPECS / "formulas" / "sequential.sa")
    text = (SPECS / "formulas" / "sequential.sa").read_text().replace("F C", "F[0,3] C")
    other = analyse(parse(text)).automaton
    assert other is not None and not _equivalent(seq, other)


# -- 4. expansion round trip and the CLI -------------------------------------------------


FORMULA_SPECS = sorted(
    p for p in SPECS.rglob("*.sa") if isinstance(sadsl.load(p, check=False).body, Formula)
)


@pytest.mark.parametrize("path", FORMULA_SPECS, ids=lambda p: str(p.relative_to(SPECS)))
def test_expand_round_trip(path: Path) -> None:
    spec = sadsl.load(path)
    expanded = expand_spec(spec)
    assert expanded.regions == spec.regions and expanded.variables == spec.variables
    again = parse(format_spec(expanded))
    assert again.body == expanded.body
    assert not [d for d in sadsl.check(again) if d.severity == "error"]
    assert expand_spec(expanded) is expanded  # automaton specs are unchanged


def test_cli_fmt_expand(tmp_path: Path) -> None:
    out = io.StringIO()
    with redirect_stdout(out):
        assert cli.main(["fmt", "--expand", str(SPECS / "recurrence.sa")]) == 0
    text = out.getvalue()
    assert "formula" not in text and "automaton {" in text
    spec = parse(text)
    assert spec.body == expand_spec(sadsl.load(SPECS / "recurrence.sa")).body
    target = tmp_path / "recurrence_expanded.sa"
    target.write_text(text)
    with redirect_stdout(io.StringIO()):
        assert cli.main(["check", str(target)]) == 0


# -- 5. errors: never accepted (E403), too large (E404) ------------------------------------


def test_unbounded_always_is_never_accepted() -> None:
    spec = parse(DISJOINT + "formula G A\n")
    errors = [d for d in sadsl.check(spec) if d.severity == "error"]
    assert [d.code for d in errors] == ["E403"]
    assert "bound it: G[0,T]" in (errors[0].hint or "")
    auto, _, _ = translate(DISJOINT + "formula G A\n")
    assert auto.initial == ("qR",) and auto.accepting == ("qF",)


def test_valid_formula_is_accepted_at_once() -> None:
    auto, _, _ = translate(DISJOINT + "formula F[0,3] A | !F[0,3] A\n")
    assert auto.initial == ("qF",) and auto.locations == ("qF",)
    codes = [d.code for d in sadsl.check(parse(DISJOINT + "formula F[0,3] A | !F[0,3] A\n"))]
    assert "W304" in codes and not [c for c in codes if c.startswith("E")]


def test_size_limit_raises_e404_naming_the_operator() -> None:
    text = DISJOINT + "formula G[0,2000] (F[0,1000] A & F[0,1000] B)\n"
    with pytest.raises(FormulaTooLargeError) as info:
        translate(text, max_locations=500)
    (diag,) = info.value.diagnostics
    assert diag.code == "E404" and diag.severity == "error"
    assert "500" in diag.message and "G[0,2000]" in diag.message
    assert diag.hint is not None and "G[0,2000]" in diag.hint and "limit" in diag.hint
    assert diag.span is not None and diag.span.column == len("formula ") + 1


def test_size_limit_is_reported_by_the_checks() -> None:
    spec = parse(DISJOINT + "formula F[0,400] A\n")
    result = analyse(spec, translate=lambda f, s, e: translate_formula(f, s, e, max_locations=50))
    assert [d.code for d in result.errors] == ["E404"]
    assert DEFAULT_MAX_LOCATIONS == 200_000


def test_residual_size_guard() -> None:
    f = parse(DISJOINT + "formula G[0,3] (F[0,2] A | F[0,2] B | X X C)\n").body
    assert isinstance(f, Formula)
    res = Residuals(f.expr, (RegionRef("A"), RegionRef("B"), RegionRef("C")), max_terms=1)
    with pytest.raises(ResidualTooLarge):
        d = res.initial()
        for _ in range(3):
            d = res.progress(d, 0)


def test_real_variables() -> None:
    text = "var t : real [0, 10]\nregion hot = t > 7.5\nformula F[0,2] hot & G[0,2] t >= 1\n"
    auto, space, env = translate(text)
    step = stepper(auto, space, env)
    assert run(auto, step, [(Fraction(8),)]) != "qF"
    assert run(auto, step, [(Fraction(8),), (Fraction(1),), (Fraction(1),)]) == "qF"
    assert run(auto, step, [(Fraction(15, 2),), (Fraction(8),), (Fraction(1, 2),)]) == "qR"


# -- 6. semantics: an independent finite-trace evaluator as the oracle ----------------------
#
# ``holds`` is the plain recursive semantics of docs/formulas.md on a list of valuations.
# ``accepted_oracle`` decides "every finite extension of w satisfies the formula" exactly,
# also for unbounded operators: the truth of the formula on w.u depends on u only through
# the *type* of u (the truth, at u's first position, of every subformula with every smaller
# window, or "u is empty"), and the type of l.u depends only on l and the type of u; so a
# breadth-first search over types, keeping one witness suffix per type, finds them all.

Trace = Sequence[Point]


def holds(
    e: Expr,
    tr: Trace,
    i: int,
    space: Space,
    env: Mapping[str, Region],
    memo: dict[tuple[int, int], bool],
) -> bool:
    return trace_holds(e, tr, i, space.index, lambda name, j: contains(env[name], tr[j]), memo)


def closure(expr: Expr) -> list[Expr]:
    """Every subformula, and every bounded one with every window [a', b'], b' <= b."""
    out: dict[Expr, None] = {}
    for e in iter_subexprs(expr):
        out[e] = None
        if isinstance(e, Eventually | Always | Until) and e.bounds is not None:
            hi = int(e.bounds.hi)
            for b in range(hi + 1):
                for a in range(b + 1):
                    bd = Bounds(Fraction(a), Fraction(b))
                    if isinstance(e, Until):
                        out[Until(e.left, e.right, bd)] = None
                    elif isinstance(e, Eventually):
                        out[Eventually(e.arg, bd)] = None
                    else:
                        out[Always(e.arg, bd)] = None
    return list(out)


class Oracle:
    """accepted(w) iff every finite trace w.u (non-empty) satisfies ``expr`` at 0."""

    def __init__(self, expr: Expr, space: Space, env: Mapping[str, Region]) -> None:
        self.expr, self.space, self.env = expr, space, env
        self.points = list(enumerate_points(space))
        cl = closure(expr)
        suffixes: dict[object, tuple[Point, ...]] = {"empty": ()}
        todo: list[tuple[Point, ...]] = [()]
        while todo:
            u = todo.pop()
            for v in self.points:
                w = (v, *u)
                memo: dict[tuple[int, int], bool] = {}
                t = tuple(holds(f, w, 0, space, env, memo) for f in cl)
                if t not in suffixes:
                    suffixes[t] = w
                    todo.append(w)
        self.suffixes = list(suffixes.values())

    def sat(self, tr: Trace) -> bool:
        return holds(self.expr, tr, 0, self.space, self.env, {})

    def accepted(self, w: Trace) -> bool:
        return all(self.sat([*w, *u]) for u in self.suffixes if w or u)


def horizon(e: Expr) -> float:
    """The last position (relative) a formula can look at; inf with unbounded operators."""
    match e:
        case Not(a):
            return horizon(a)
        case And(a, b) | Or(a, b) | Implies(a, b):
            return max(horizon(a), horizon(b))
        case Next(a):
            return 1 + horizon(a)
        case Eventually(a, b) | Always(a, b):
            return float("inf") if b is None else int(b.hi) + horizon(a)
        case Until(a, c, b):
            return float("inf") if b is None else int(b.hi) + max(horizon(a), horizon(c))
    return 0


def accepted_bruteforce(expr: Expr, w: Trace, space: Space, env: Mapping[str, Region]) -> bool:
    """For a bounded formula of horizon h: check every extension up to length h + 1."""
    h = int(horizon(expr))
    points = list(enumerate_points(space))
    exts: list[tuple[Point, ...]] = [()]
    frontier: list[tuple[Point, ...]] = [()]
    for _ in range(max(0, h + 1 - len(w))):
        frontier = [(*u, v) for u in frontier for v in points]
        exts.extend(frontier)
    return all(holds(expr, [*w, *u], 0, space, env, {}) for u in exts if w or u)


TINY = parse(
    """
var x : int [0, 2]
var y : int [0, 1]
region A = x == 0
region B = x == 1 & y == 1
region C = y == 0
formula true
"""
)
TINY_SPACE, TINY_ENV = space_env(TINY)
TINY_POINTS = list(enumerate_points(TINY_SPACE))

_ATOMS: list[Expr] = [
    RegionRef("A"),
    RegionRef("B"),
    RegionRef("C"),
    Compare("x", ">=", Fraction(1)),
    BoolConst(True),
    BoolConst(False),
]
_atoms = st.sampled_from(_ATOMS)


def _bounds(max_hi: int) -> st.SearchStrategy[Bounds | None]:
    pairs = st.tuples(st.integers(0, max_hi), st.integers(0, max_hi))
    return st.one_of(st.none(), pairs.map(lambda p: Bounds(Fraction(min(p)), Fraction(max(p)))))


def formulas(max_hi: int, unbounded: bool) -> st.SearchStrategy[Expr]:
    bounds = _bounds(max_hi) if unbounded else _bounds(max_hi).filter(lambda b: b is not None)

    def extend(sub: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
        return st.one_of(
            st.builds(Not, sub),
            st.builds(And, sub, sub),
            st.builds(Or, sub, sub),
            st.builds(Implies, sub, sub),
            st.builds(Next, sub),
            st.builds(Eventually, sub, bounds),
            st.builds(Always, sub, bounds),
            st.builds(Until, sub, sub, bounds),
        )

    return st.recursive(_atoms, extend, max_leaves=8)


words = st.lists(st.lists(st.sampled_from(TINY_POINTS), max_size=6), min_size=1, max_size=6)
PROPERTY = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _tiny_automaton(expr: Expr) -> tuple[Automaton, Step]:
    auto = translate_formula(Formula(expr), TINY_SPACE, TINY_ENV)
    return auto, stepper(auto, TINY_SPACE, TINY_ENV)


@PROPERTY
@given(formulas(2, unbounded=False), words)
def test_bounded_formulas_agree_with_brute_force(expr: Expr, ws: list[list[Point]]) -> None:
    auto, step = _tiny_automaton(expr)
    oracle = Oracle(expr, TINY_SPACE, TINY_ENV)
    for w in [[], *ws]:
        expected = accepted_bruteforce(expr, w, TINY_SPACE, TINY_ENV)
        assert oracle.accepted(w) == expected  # the two oracles agree
        assert (run(auto, step, w) == "qF") == expected, (format_expr(expr), w)


@PROPERTY
@given(formulas(2, unbounded=True), words)
def test_all_formulas_agree_with_the_type_oracle(expr: Expr, ws: list[list[Point]]) -> None:
    auto, step = _tiny_automaton(expr)
    oracle = Oracle(expr, TINY_SPACE, TINY_ENV)
    for w in [[], *ws]:
        verdict = run(auto, step, w) == "qF"
        if verdict:  # soundness, directly: w and all its short extensions satisfy
            assert all(oracle.sat([*w, *u]) for u in [(), *((v,) for v in TINY_POINTS)] if w or u)
        assert verdict == oracle.accepted(w), (format_expr(expr), w)


@PROPERTY
@given(formulas(2, unbounded=True), words)
def test_progression_decides_satisfaction(expr: Expr, ws: list[list[Point]]) -> None:
    """emp(residual after w) == holds(formula, w, 0): strong/weak ends of trace exactly."""
    alpha = make_alphabet(expr, TINY_SPACE, TINY_ENV)
    res = Residuals(expr, alpha.atoms)

    def letter(v: Point) -> int:
        (m,) = [m for m, c in zip(alpha.letters, alpha.cells, strict=True) if contains(c, v)]
        return m

    for w in ws:
        d = res.initial()
        for k, v in enumerate(w):
            d = res.progress(d, letter(v))
            expected = holds(expr, w[: k + 1], 0, TINY_SPACE, TINY_ENV, {})
            assert res.emp(d) == expected, (format_expr(expr), w[: k + 1])


def _distinguishable(auto: Automaton, step: Step, points: Sequence[Point]) -> set[frozenset[str]]:
    """Naive Moore fixpoint over all pairs (independent of the translator's minimiser)."""
    assert auto.locations is not None
    locs = list(auto.locations)
    acc = set(auto.accepting)
    dist = {frozenset((p, q)) for p in locs for q in locs if p != q and (p in acc) != (q in acc)}
    changed = True
    while changed:
        changed = False
        for i, p in enumerate(locs):
            for q in locs[i + 1 :]:
                pair = frozenset((p, q))
                if pair in dist:
                    continue
                if any(
                    frozenset((step(p, v), step(q, v))) in dist
                    for v in points
                    if step(p, v) != step(q, v)
                ):
                    dist.add(pair)
                    changed = True
    return dist


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(2, unbounded=True))
def test_results_are_minimal_and_checked(expr: Expr) -> None:
    auto, step = _tiny_automaton(expr)
    assert auto.locations is not None
    n = len(auto.locations)
    dist = _distinguishable(auto, step, TINY_POINTS)
    assert len(dist) == n * (n - 1) // 2, format_expr(expr)
    spec = Spec(None, TINY.variables, TINY.regions, Formula(expr))
    result = analyse(spec)
    codes = {d.code for d in result.errors}
    never = run(auto, step, []) == "qR"
    assert codes == ({"E403"} if never else set()), (format_expr(expr), result.diagnostics)
    reachable = {auto.initial[0]} | {e.dst for e in auto.edges}
    assert set(auto.locations) - reachable <= ({"qF"} if never else set())
    # exactly the sinks are sinks, each with one 'true' self-loop
    for sink in ("qF", "qR"):
        out = [e for e in auto.edges if e.src == sink]
        if sink in auto.locations:
            assert [(e.dst, e.guard) for e in out] == [(sink, BoolConst(True))]


@pytest.mark.parametrize(
    "formula",
    [
        "G[0,3] (A -> F[0,2] B)",
        "!(A U[1,3] B) & F[0,2] C",
        "X X A | G[1,2] !C",
        "(A U B) | G[0,2] C",
        "F G[0,1] A",
        "G (A -> X B) & F[0,2] C",
        "!F !A",
        "A R B",
        "G[0,2] G[0,2] A",
        "F[0,2] F[0,2] A",
        "!G[0,2] !G[0,1] A",
        "G[0,2] (A | X A)",
        "!X !true",
        "X true",
        "F[1,2] true",
        "G[1,2] true",
        "!G[1,2] true",
        "true U[1,2] A",
        "!(true U[1,2] !A)",
        "!(!A U !B)",
        "G[0,1] X !X A",
        "F[0,1] (A & X X true)",
        "(A U[0,1] B) & (A U[0,2] B)",
        "!(A U[0,1] B) | !(A U[0,2] B)",
        "G !X false",
        "G[0,2] F[0,1] A & G[1,3] F[0,1] A",
        "X (!X !A & X A)",
        "X (X A & !X !A)",
        "X true & !X !A",
        "!X !A & X true",
        "X ((A U[0,2] B) | B)",
        "X (B & !(!A U[0,2] !B))",
        "X ((A U[1,2] B) | B) & X (C | F[0,2] C)",
    ],
)
def test_named_formulas_agree_with_the_oracle(formula: str) -> None:
    text = formula.replace("A R B", "!(!A U !B)")
    expr = parse(f"var x : int [0, 2]\nformula {text}\n").body
    assert isinstance(expr, Formula)
    auto, step = _tiny_automaton(expr.expr)
    oracle = Oracle(expr.expr, TINY_SPACE, TINY_ENV)
    alpha = make_alphabet(expr.expr, TINY_SPACE, TINY_ENV)
    res = Residuals(expr.expr, alpha.atoms)
    cell = {
        v: m
        for v in TINY_POINTS
        for m, c in zip(alpha.letters, alpha.cells, strict=True)
        if contains(c, v)
    }
    for length in range(5):
        for w in _all_words(length):
            assert (run(auto, step, w) == "qF") == oracle.accepted(w), (formula, w)
            if w:
                d = res.initial()
                for v in w:
                    d = res.progress(d, cell[v])
                assert res.emp(d) == oracle.sat(w), (formula, w)


def _all_words(length: int) -> list[list[Point]]:
    out: list[list[Point]] = [[]]
    for _ in range(length):
        out = [[*w, v] for w in out for v in TINY_POINTS]
    return out


# -- 7. docs ----------------------------------------------------------------------------------


def test_docs_code_blocks_run() -> None:
    """Every python block of docs/formulas.md runs, and what it prints is in the doc."""
    text = (ROOT / "docs" / "formulas.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    for block in blocks:
        out = io.StringIO()
        with redirect_stdout(out):
            exec(compile(block, "docs/formulas.md", "exec"), {})
        assert out.getvalue().strip() in text


def test_location_limit_applies_to_the_checks_and_is_not_cached_across_limits() -> None:
    from sadsl.logic import location_limit

    spec = parse(DISJOINT + "formula F[0,60] A\n")
    with location_limit(20):
        assert [d.code for d in analyse(spec).errors] == ["E404"]
    assert analyse(spec).errors == ()
    with location_limit(20):
        assert [d.code for d in analyse(spec).errors] == ["E404"]
    with pytest.raises(ValueError, match="at least 1"), location_limit(0):
        pass
