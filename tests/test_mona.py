"""The formula translator against an independent reference: ltlf2dfa's LTLf -> MSO encoding,
decided by MONA.

For a formula φ, ``ltlf2dfa`` (PyPI) writes the M2L-STR program of φ over finite traces (De
Giacomo & Vardi's LTLf) and ``mona -u -w`` prints the minimal DFA of the traces that satisfy
φ; we read that DFA here.  sadsl's automaton accepts a prefix when *every* finite trace
extending it satisfies φ, so the reference for it is the *good-prefix* automaton of MONA's
DFA: a state from which every continuation (the empty one included) accepts becomes an
accepting sink, the initial state is good when every non-empty trace is accepted (sadsl's
empty prefix, docs/formulas.md), and the result is minimised.  The two automata must be
language-equivalent and have the same number of reachable states (sadsl's is minimal).

sadsl's bounded operators have no LTLf syntax; they are expanded into chains of the strong
next, which is their definition (``F[0,2] a = a | X(a | X a)``, ``G[1,2] a = X(a & X a)``).

The test runs where ``mona`` and ``ltlf2dfa`` are installed and must run, not skip, when
``SADSL_CI=1`` (``.ci/run`` installs both).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import ROOT
from strategies import eval_pred

from sadsl.ir import (
    Always,
    And,
    Automaton,
    BoolConst,
    Bounds,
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
from sadsl.logic import translate_formula
from sadsl.regions import Region, Space, region_of, witness
from sadsl.syntax import format_expr, parse

MONA = shutil.which("mona")


def _reference() -> Any:
    """The ltlf2dfa formula module, or a skip (a failure when SADSL_CI=1)."""
    problem = None
    ltlf = None
    if MONA is None:
        problem = "the 'mona' program is not on PATH (apt-get install mona)"
    else:
        try:
            import ltlf2dfa.ltlf as ltlf
        except ImportError:
            problem = "ltlf2dfa is not installed (pip install 'sadsl[test]')"
    if problem is not None:
        if os.environ.get("SADSL_CI") == "1":
            pytest.fail(f"SADSL_CI=1 but {problem}")
        pytest.skip(problem)
    return ltlf


# -- sadsl formulas -> ltlf2dfa formulas ------------------------------------------------------


def to_ltlf(expr: Expr, lt: Any, names: dict[str, str]) -> Any:
    """The LTLf formula of a sadsl formula; bounded operators become strong-next chains.

    ``names`` renames the atoms (ltlf2dfa wants lower-case identifiers).
    """

    def nexts(k: int, f: Any) -> Any:
        for _ in range(k):
            f = lt.LTLfNext(f)
        return f

    def bounded(e: Eventually | Always | Until) -> tuple[int, int]:
        assert e.bounds is not None
        return int(e.bounds.lo), int(e.bounds.hi)

    match expr:
        case BoolConst(value):
            return lt.LTLfTrue() if value else lt.LTLfFalse()
        case RegionRef(name):
            return lt.LTLfAtomic(names[name])
        case Not(arg):
            return lt.LTLfNot(to_ltlf(arg, lt, names))
        case And(left, right):
            return lt.LTLfAnd([to_ltlf(left, lt, names), to_ltlf(right, lt, names)])
        case Or(left, right):
            return lt.LTLfOr([to_ltlf(left, lt, names), to_ltlf(right, lt, names)])
        case Implies(left, right):
            return lt.LTLfImplies([to_ltlf(left, lt, names), to_ltlf(right, lt, names)])
        case Next(arg):
            return lt.LTLfNext(to_ltlf(arg, lt, names))
        case Eventually(arg, None):
            return lt.LTLfEventually(to_ltlf(arg, lt, names))
        case Always(arg, None):
            return lt.LTLfAlways(to_ltlf(arg, lt, names))
        case Until(left, right, None):
            return lt.LTLfUntil([to_ltlf(left, lt, names), to_ltlf(right, lt, names)])
        case Eventually(arg, _) | Always(arg, _):
            lo, hi = bounded(expr)
            body = to_ltlf(arg, lt, names)
            join = lt.LTLfOr if isinstance(expr, Eventually) else lt.LTLfAnd
            chain = body
            for _ in range(hi - lo):
                chain = join([body, lt.LTLfNext(chain)])
            return nexts(lo, chain)
        case Until(left, right, _):
            lo, hi = bounded(expr)
            phi, psi = to_ltlf(left, lt, names), to_ltlf(right, lt, names)
            chain = psi  # phi U[0,k] psi = psi | (phi & X(phi U[0,k-1] psi))
            for _ in range(hi - lo):
                chain = lt.LTLfOr([psi, lt.LTLfAnd([phi, lt.LTLfNext(chain)])])
            for _ in range(lo):  # phi U[a,b] psi = phi & X(phi U[a-1,b-1] psi)
                chain = lt.LTLfAnd([phi, lt.LTLfNext(chain)])
            return chain
    raise TypeError(expr)


# -- MONA's DFA -----------------------------------------------------------------------------

_TRANSITION = re.compile(r"^State (\d+): ([01X]*) -> state (\d+)$", re.MULTILINE)


def mona_dfa(
    formula: Any, atoms: Sequence[str], workdir: Path
) -> tuple[list[list[int]], list[bool], int]:
    """(delta[state][letter], accepting, start) of MONA's minimal DFA for ``formula``.

    Letters are bitmasks over ``atoms`` (bit i: atoms[i] holds).  ``start`` is the state
    after the empty word: the target of MONA's initial state 0, whose one transition reads
    no letter of the trace in M2L-STR.
    """
    from ltlf2dfa.base import MonaProgram

    program = workdir / "formula.mona"
    program.write_text(MonaProgram(formula).mona_program(), encoding="utf-8")
    assert MONA is not None
    done = subprocess.run(
        [MONA, "-q", "-u", "-w", str(program)], capture_output=True, text=True, timeout=60
    )
    out = done.stdout
    assert done.returncode == 0, out + done.stderr
    free = re.search(r"free variables:(.*)$", out, re.MULTILINE)
    assert free is not None, out
    order = free.group(1).split()
    index = {a.upper(): i for i, a in enumerate(atoms)}
    accepting_line = re.search(r"^Accepting states:(.*)$", out, re.MULTILINE)
    assert accepting_line is not None, out
    accepting_states = {int(s) for s in accepting_line.group(1).split()}
    n_states = int(re.search(r"Automaton has (\d+) state", out).group(1))  # type: ignore[union-attr]
    letters = 1 << len(atoms)
    delta = [[-1] * letters for _ in range(n_states)]
    for m in _TRANSITION.finditer(out):
        src, bits, dst = int(m.group(1)), m.group(2), int(m.group(3))
        for letter in range(letters):
            if all(
                b == "X" or (letter >> index[v] & 1) == int(b)
                for v, b in zip(order, bits, strict=True)
            ):
                delta[src][letter] = dst
    assert all(t >= 0 for row in delta for t in row), out
    assert len(set(delta[0])) == 1, "MONA's state 0 moves to one state on every letter"
    return delta, [s in accepting_states for s in range(n_states)], delta[0][0]


def good_prefix(
    delta: list[list[int]], accepting: list[bool], start: int, letters: Sequence[int]
) -> tuple[list[list[int]], list[bool]]:
    """The good-prefix DFA over ``letters`` (indices into delta's rows); state 0 is initial.

    State ``s + 1`` is MONA's state ``s`` reached after a non-empty word; state 0 is the
    empty prefix, which is good when every non-empty word is accepted.
    """
    n = len(delta)
    good = list(accepting)  # greatest fixed point: all states reachable from s accept
    changed = True
    while changed:
        changed = False
        for s in range(n):
            if good[s] and not all(good[delta[s][x]] for x in letters):
                good[s] = False
                changed = True
    rows = [[delta[start][x] + 1 for x in letters]] + [
        [delta[s][x] + 1 for x in letters] for s in range(n)
    ]
    flags = [all(good[delta[start][x]] for x in letters), *good]
    return rows, flags


def minimal_size(rows: list[list[int]], flags: list[bool]) -> int:
    """The number of states of the minimal DFA (Moore refinement on the reachable part)."""
    reach = {0}
    stack = [0]
    while stack:
        s = stack.pop()
        for t in rows[s]:
            if t not in reach:
                reach.add(t)
                stack.append(t)
    block = {s: int(flags[s]) for s in reach}
    while True:
        sig = {s: (block[s], *(block[t] for t in rows[s])) for s in reach}
        names: dict[tuple[int, ...], int] = {}
        new = {s: names.setdefault(sig[s], len(names)) for s in sorted(reach)}
        if len(names) == len(set(block.values())):
            return len(names)
        block = new


# -- sadsl's automaton -------------------------------------------------------------------------


def sadsl_dfa(
    auto: Automaton, letters: Sequence[dict[str, Fraction | int]], regions: dict[str, Expr]
) -> tuple[list[list[int]], list[bool]]:
    """The translated automaton as a table over ``letters`` (points); row 0 is initial."""
    names = [auto.initial[0]] + [n for n in (auto.locations or ()) if n != auto.initial[0]]
    index = {n: i for i, n in enumerate(names)}
    rows = []
    for q in names:
        row = []
        for point in letters:
            (dst,) = [
                e.dst
                for e in auto.edges
                if e.src == q and eval_pred(e.guard, point, regions)  # type: ignore[arg-type]
            ]
            row.append(index[dst])
        rows.append(row)
    return rows, [n in auto.accepting for n in names]


def equivalent(
    a: tuple[list[list[int]], list[bool]], b: tuple[list[list[int]], list[bool]]
) -> bool:
    """Whether two complete DFAs over the same letters (initial state 0) accept the same words."""
    seen = {(0, 0)}
    stack = [(0, 0)]
    while stack:
        p, q = stack.pop()
        if a[1][p] != b[1][q]:
            return False
        for x in range(len(a[0][p])):
            nxt = (a[0][p][x], b[0][q][x])
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return True


def reachable_size(rows: list[list[int]]) -> int:
    reach = {0}
    stack = [0]
    while stack:
        for t in rows[stack.pop()]:
            if t not in reach:
                reach.add(t)
                stack.append(t)
    return len(reach)


def possible_letters(
    atoms: Sequence[str], space: Space, env: dict[str, Region]
) -> tuple[list[int], list[dict[str, Any]]]:
    """The valuations of the atoms that some point has (bitmasks), each with such a point."""
    masks, points = [], []
    for mask in range(1 << len(atoms)):
        cell = space.full()
        for i, a in enumerate(atoms):
            cell = cell & env[a] if mask >> i & 1 else cell - env[a]
        pt = witness(cell)
        if pt is not None:
            masks.append(mask)
            points.append(dict(zip(space.names, pt, strict=True)))
    return masks, points


def compare(expr: Expr, space: Space, regions: dict[str, Expr], workdir: Path) -> tuple[int, int]:
    """Check ``expr`` against MONA on the letters possible in ``space``.

    Asserts language equivalence; returns (sadsl's reachable locations, the minimal size of
    the good-prefix automaton of MONA's DFA).
    """
    lt = _reference()
    atoms = sorted({e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef)})
    env: dict[str, Region] = {}
    for name in atoms:
        env[name] = region_of(regions[name], space, env)
    auto = translate_formula(Formula(expr), space, env)
    masks, points = possible_letters(atoms, space, env)
    renamed = [f"v{i}" for i in range(len(atoms))]
    formula = to_ltlf(expr, lt, dict(zip(atoms, renamed, strict=True)))
    delta, acc, start = mona_dfa(formula, renamed, workdir)
    reference = good_prefix(delta, acc, start, masks)
    ours = sadsl_dfa(auto, points, regions)
    assert equivalent(ours, reference), f"the languages differ for {format_expr(expr)}"
    return reachable_size(ours[0]), minimal_size(*reference)


# -- the tests ---------------------------------------------------------------------------------

ATOMS = ("a", "b", "c")
PAPER = sorted((ROOT / "specs" / "formulas").glob("*.sa"))


def _space(spec: Spec) -> Space:
    return Space.of([(v.name, v.kind, v.lo, v.hi) for v in spec.variables])


def _independent(names: Sequence[str]) -> tuple[Space, dict[str, Expr]]:
    """A space where the named atoms are independent: every valuation is possible."""
    decls = "".join(f"var p{i} : int [0, 1]\nregion {n} = p{i} == 1\n" for i, n in enumerate(names))
    spec = parse(decls)
    return _space(spec), {r.name: r.expr for r in spec.regions}


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.stem)
def test_paper_formulas_match_mona(path: Path, tmp_path: Path) -> None:
    """The paper's four formulas, on their own regions and on independent atoms."""
    spec = parse(path.read_text(encoding="utf-8"), str(path))
    assert isinstance(spec.body, Formula)
    expr = spec.body.expr
    ours, reference = compare(expr, _space(spec), {r.name: r.expr for r in spec.regions}, tmp_path)
    assert ours == reference
    names = sorted({e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef)})
    ours, reference = compare(expr, *_independent(names), tmp_path)
    assert ours == reference


def test_recurrence_sizes(tmp_path: Path) -> None:
    """docs/formulas.md: 237 locations with disjoint A and B, 283 when they may overlap."""
    path = ROOT / "specs" / "formulas" / "recurrence.sa"
    spec = parse(path.read_text(encoding="utf-8"), str(path))
    assert isinstance(spec.body, Formula)
    regions = {r.name: r.expr for r in spec.regions}
    assert compare(spec.body.expr, _space(spec), regions, tmp_path) == (237, 237)
    assert compare(spec.body.expr, *_independent(["A", "B"]), tmp_path) == (283, 283)


_BOUNDS = st.builds(
    lambda lo, width: Bounds(Fraction(lo), Fraction(lo + width)),
    st.integers(0, 2),
    st.integers(0, 2),
)


def _formulas(atoms: Sequence[str]) -> st.SearchStrategy[Expr]:
    leaves = st.one_of(
        st.sampled_from([RegionRef(a) for a in atoms]), st.builds(BoolConst, st.booleans())
    )

    def extend(sub: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
        return st.one_of(
            st.builds(Not, sub),
            st.builds(And, sub, sub),
            st.builds(Or, sub, sub),
            st.builds(Implies, sub, sub),
            st.builds(Next, sub),
            st.builds(Eventually, sub, st.none() | _BOUNDS),
            st.builds(Always, sub, st.none() | _BOUNDS),
            st.builds(Until, sub, sub, st.none() | _BOUNDS),
        )

    return st.recursive(leaves, extend, max_leaves=6)


FORMULAS = st.integers(2, 3).flatmap(lambda n: st.tuples(st.just(n), _formulas(ATOMS[:n])))
COMPARED: set[str] = set()
MIN_FORMULAS = 200


@pytest.fixture(scope="module")
def tally() -> Any:
    """Collects the distinct generated formulas compared; at least MIN_FORMULAS must be."""
    yield COMPARED
    if COMPARED:  # not skipped
        assert len(COMPARED) >= MIN_FORMULAS, len(COMPARED)
        print(f"\n{len(COMPARED)} distinct generated formulas agree with MONA")


@settings(
    max_examples=260,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(FORMULAS)
def test_generated_formulas_match_mona(
    tally: set[str], tmp_path_factory: pytest.TempPathFactory, case: tuple[int, Expr]
) -> None:
    n, expr = case
    workdir = tmp_path_factory.mktemp("mona", numbered=True)
    ours, reference = compare(expr, *_independent(ATOMS[:n]), workdir)
    assert ours == reference, f"minimal sizes differ for {format_expr(expr)}: {ours} vs {reference}"
    tally.add(format_expr(expr))


def _dfas(ours: Expr, reference: Any, tmp_path: Path) -> tuple[Any, Any]:
    """sadsl's automaton of ``ours`` and the good-prefix DFA of the LTLf formula ``reference``
    (over the independent atom ``a``, renamed v0)."""
    space, regions = _independent(["a"])
    env = {"a": region_of(regions["a"], space, {})}
    masks, points = possible_letters(["a"], space, env)
    delta, acc, start = mona_dfa(reference, ["v0"], tmp_path)
    auto = translate_formula(Formula(ours), space, env)
    return sadsl_dfa(auto, points, regions), good_prefix(delta, acc, start, masks)


def test_the_comparison_can_fail(tmp_path: Path) -> None:
    """A wrong window, and LTLf's weak next in a bounded G, are caught as different languages."""
    lt = _reference()
    a = RegionRef("a")
    f3 = to_ltlf(Eventually(a, Bounds(Fraction(0), Fraction(3))), lt, {"a": "v0"})
    assert not equivalent(*_dfas(Eventually(a, Bounds(Fraction(0), Fraction(2))), f3, tmp_path))
    # sadsl's G[0,2] is strong: it needs three positions, even of 'true'.  Expanded with
    # LTLf's weak next it is valid; with the strong next it agrees with sadsl.
    g2 = Always(Or(a, Not(a)), Bounds(Fraction(0), Fraction(2)))
    true = lt.LTLfTrue()
    weak = lt.LTLfAnd([true, lt.LTLfWeakNext(lt.LTLfAnd([true, lt.LTLfWeakNext(true)]))])
    assert not equivalent(*_dfas(g2, weak, tmp_path))
    assert equivalent(*_dfas(g2, to_ltlf(g2, lt, {"a": "v0"}), tmp_path))
