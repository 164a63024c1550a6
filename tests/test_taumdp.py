"""The tau-MDP baseline: STL robustness, the history MDP, its state counts, the learner, docs."""

from __future__ import annotations

import io
import itertools
import math
import re
from collections.abc import Sequence
from contextlib import redirect_stdout
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gridtasks import grid_of
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import ROOT
from strategies import trace_holds

import sadsl
from sadsl import load_task
from sadsl.errors import NotApplicableError
from sadsl.experiments.run import CURVE_COLUMNS, RunRecord, checkpoints, train
from sadsl.ir import (
    Always,
    And,
    BoolConst,
    Bounds,
    Compare,
    Eventually,
    Expr,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    RegionRef,
    Until,
)
from sadsl.logic.alphabet import make_alphabet
from sadsl.logic.residual import Residuals
from sadsl.logic.robustness import (
    horizon,
    robustness,
    robustness_bounds,
    robustness_signal,
    spec_regions,
)
from sadsl.logic.tau import tau_shape as _tau_shape
from sadsl.regions import Region, Space, contains, enumerate_points, region_of
from sadsl.rl import build_product, solve_product
from sadsl.rl.learners import TIE_POOL, policy_q, product_tables
from sadsl.rl.learners.evaluate import exact_acceptance as product_exact
from sadsl.rl.learners.taumdp import (
    CLIP,
    build_taumdp,
    exact_acceptance,
    reachable_histories,
    sampled_acceptance,
)
from sadsl.rl.learners.taumdp import greedy as _greedy
from sadsl.rl.learners.taumdp import learner as tau_learner
from sadsl.rl.tasks import Task
from sadsl.rl.tasks.loading import parse_task


def tau_shape(task: Task) -> Any:
    return _tau_shape(task.spec, task.name)


def greedy(q: dict[int, list[float]], key: int, pool: Any) -> int:
    return _greedy(q, key, pool, 9)


def train_taumdp(
    task: Task, seed: int, *, episodes: int | None = None, max_states: int | None = None
) -> RunRecord:
    """One tau-MDP run, optionally with a smaller enumeration limit."""
    if max_states is None:
        return train(task, "taumdp", seed, episodes=episodes)
    saved = tau_learner.STATE_LIMIT
    tau_learner.STATE_LIMIT = max_states
    try:
        return train(task, "taumdp", seed, episodes=episodes)
    finally:
        tau_learner.STATE_LIMIT = saved


SPECS = ROOT / "specs"
INF = math.inf

# -- helpers ---------------------------------------------------------------------------------


def fx(text: str, header: str = "var x : int [0, 5]\nvar y : int [0, 5]\n") -> Expr:
    """The formula of a spec text (regions allowed in ``header``)."""
    body = sadsl.parse(f"{header}formula {text}\n", check=False).body
    assert isinstance(body, Formula)
    return body.expr


REACH = "var x : int [0, 5]\nvar y : int [0, 5]\nregion A = x >= 4 & y >= 4\n"
RECUR = (
    "var x : int [0, 3]\nvar y : int [0, 3]\n"
    "region A = x == 2 & y == 2\nregion B = x == 1 & y == 3\n"
)


def rho(text: str, trace: Sequence[tuple[int, ...]], header: str = REACH, at: int = 0) -> float:
    spec = sadsl.parse(f"{header}formula true\n", check=False)
    names = tuple(v.name for v in spec.variables)
    return robustness(fx(text, header), trace, names, spec_regions(spec), at)


def holds(e: Expr, tr: Sequence[Sequence[Any]], i: int, names: Sequence[str], regions: Any) -> bool:
    """The Boolean finite-trace semantics (tests/strategies.py), regions by their definitions."""
    return trace_holds(
        e, tr, i, list(names).index, lambda name, j: holds(regions[name], tr, j, names, regions)
    )


# -- 1. robustness on hand-worked traces ------------------------------------------------------


def test_atoms_by_hand() -> None:
    # A = x >= 4 & y >= 4 at (2, 5): min(2 - 4, 5 - 4) = min(-2, 1) = -2
    assert rho("A", [(2, 5)]) == -2
    assert rho("A", [(5, 4)]) == 0  # min(1, 0): satisfied on the boundary
    assert rho("A", [(5, 5)]) == 1
    # x == 2 at x = 5: -|5 - 2| = -3; x != 2: +3; at x = 2 both are 0 (== holds, != fails)
    assert rho("x == 2", [(5, 0)]) == -3
    assert rho("x != 2", [(5, 0)]) == 3
    assert rho("x == 2", [(2, 0)]) == 0 == rho("x != 2", [(2, 0)])
    # strict atoms have the non-strict robustness: x > 4 at x = 4 is 0 (and false), at 5 it is 1
    assert rho("x > 4", [(4, 0)]) == 0 and rho("x > 4", [(5, 0)]) == 1
    assert rho("x < 4", [(4, 0)]) == 0 and rho("x < 4", [(1, 0)]) == 3
    # constant first: 3 <= x means x >= 3; at x = 5: 5 - 3 = 2
    assert rho("3 <= x", [(5, 0)]) == 2
    assert rho("3 > x", [(5, 0)]) == -2  # x < 3: 3 - 5
    # (x >= 1) -> (y <= 0) at (2, 3): max(-(2 - 1), 0 - 3) = max(-1, -3) = -1
    assert rho("x >= 1 -> y <= 0", [(2, 3)]) == -1
    assert rho("!A", [(2, 5)]) == 2
    assert rho("true", [(0, 0)]) == INF and rho("false", [(0, 0)]) == -INF


def test_eventually_and_always_by_hand() -> None:
    trace = [(0, 0), (3, 4), (4, 5), (5, 5)]
    # rho(A) per position: min(-4,-4) = -4, min(-1, 0) = -1, min(0, 1) = 0, min(1, 1) = 1
    assert [rho("A", trace, at=i) for i in range(4)] == [-4, -1, 0, 1]
    # F[0,2] A: max over [i, i+2] clipped at the end: max(-4,-1,0)=0, max(-1,0,1)=1, 1, 1
    assert [rho("F[0,2] A", trace, at=i) for i in range(4)] == [0, 1, 1, 1]
    assert rho("F[0,14] A", trace) == 1
    # F[3,5] A at 1: positions 4.. do not exist -> -inf (F is strong)
    assert rho("F[3,5] A", trace, at=1) == -INF
    # G[0,1] (x >= 1) on x = 2, 1, 0: r = 1, 0, -1; at 0 min(1, 0) = 0; at 1 min(0, -1) = -1;
    # at 2 the window [2, 3] leaves the trace: -inf (bounded G is strong)
    xs = [(2, 0), (1, 0), (0, 0)]
    assert [rho("G[0,1] x >= 1", xs, at=i) for i in range(3)] == [0, -1, -INF]
    # unbounded G is weak: G (x >= 1) on x = 2, 1 is min(1, 0) = 0 at 0 and 0 at 1
    assert rho("G x >= 1", [(2, 0), (1, 0)]) == 0 and rho("G x >= 1", [(2, 0), (1, 0)], at=1) == 0
    assert rho("F x >= 3", [(0, 0), (1, 0)]) == -2  # max(-3, -2)
    # X (x >= 1) on x = 0, 3: at 0 it is 3 - 1 = 2; at the last position -inf
    assert rho("X x >= 1", [(0, 0), (3, 0)]) == 2
    assert rho("X x >= 1", [(0, 0), (3, 0)], at=1) == -INF


def test_until_by_hand() -> None:
    # (x >= 1) U[0,2] (y >= 1) on (2,0) (1,0) (0,1): left 1, 0, -1; right -1, -1, 1
    #   j=0: min(-1, +inf) = -1; j=1: min(-1, 1) = -1; j=2: min(1, min(1, 0)) = 0  -> max = 0
    trace = [(2, 0), (1, 0), (0, 1)]
    assert rho("x >= 1 U[0,2] y >= 1", trace) == 0
    assert rho("x >= 1 U[1,2] y >= 1", trace) == 0  # j in {1, 2}
    assert rho("x >= 1 U[0,1] y >= 1", trace) == -1  # j in {0, 1}
    # on (2,0) (0,0) (0,1): j=2 needs x >= 1 at 1 too: min(1, min(1, -1)) = -1 -> -1, violated
    trace = [(2, 0), (0, 0), (0, 1)]
    assert rho("x >= 1 U[0,2] y >= 1", trace) == -1
    assert not holds(fx("x >= 1 U[0,2] y >= 1"), trace, 0, ("x", "y"), {})
    assert rho("x >= 1 U y >= 1", [(2, 0), (1, 0), (0, 1)]) == 0  # unbounded: same as [0,2]


def test_recurrence_windows_by_hand() -> None:
    phi = "F[0,5] A & F[0,5] B"
    # (1,2) (2,2) (2,3) (1,3) (1,2) (0,2):
    #   rho(A) = min(-|x-2|, -|y-2|): -1, 0, -1, -1, -1, -2 -> F[0,5] A = 0
    #   rho(B) = min(-|x-1|, -|y-3|): -1, -1, -1, 0, -1, -1 -> F[0,5] B = 0;  Phi = 0, satisfied
    w = [(1, 2), (2, 2), (2, 3), (1, 3), (1, 2), (0, 2)]
    assert rho(phi, w, RECUR) == 0 and holds(fx(phi, RECUR), w, 0, ("x", "y"), _recur_regions())
    # no B in the window: F[0,5] B = max(-1, ...) = -1, Phi = min(0, -1) = -1
    assert rho(phi, [(1, 2)] + [(2, 2)] * 5, RECUR) == -1
    # (0,0) throughout: A = min(-2, -2) = -2, B = min(-1, -3) = -3, Phi = -3 (the minimum)
    assert rho(phi, [(0, 0)] * 6, RECUR) == -3


def _recur_regions() -> dict[str, Expr]:
    return spec_regions(sadsl.parse(RECUR + "formula true\n", check=False))


def test_regions_resolve_through_definitions() -> None:
    header = REACH + "region C = A & x <= 4\n"
    # C = (x >= 4 & y >= 4) & x <= 4 at (4, 5): min(min(0, 1), 0) = 0; at (5, 5): min(1, -1) = -1
    assert rho("C", [(4, 5)], header) == 0 and rho("C", [(5, 5)], header) == -1
    with pytest.raises(ValueError, match="unknown region 'Z'"):
        robustness(RegionRef("Z"), [(0, 0)], ("x", "y"), {})


def test_horizon() -> None:
    regions = _recur_regions()
    assert horizon(fx("F[0,5] A & F[0,5] B", RECUR), regions) == 5
    assert horizon(fx("G[0,10] (F[0,5] A & F[0,5] B)", RECUR), regions) == 15
    assert horizon(fx("X X A", RECUR), regions) == 2
    assert horizon(fx("A U[1,3] X B", RECUR), regions) == 4
    assert horizon(fx("F A", RECUR), regions) is None


def test_bounds_are_sound_and_exact_on_the_tasks() -> None:
    pts = np.array([(x, y) for x in range(4) for y in range(4)], dtype=float)
    phi = fx("F[0,5] A & F[0,5] B", RECUR)
    assert robustness_bounds(phi, pts, ("x", "y"), _recur_regions()) == (-3.0, 0.0)
    pts6 = np.array([(x, y) for x in range(6) for y in range(6)], dtype=float)
    reach = spec_regions(sadsl.parse(REACH + "formula true\n", check=False))
    assert robustness_bounds(fx("A", REACH), pts6, ("x", "y"), reach) == (-4.0, 1.0)


# -- 2. sign agreement with the Boolean semantics (hypothesis) ---------------------------------

TINY = "var x : int [0, 2]\nvar y : int [0, 1]\nregion A = x == 0\nregion B = x == 1 & y == 1\n"
TINY_SPEC = sadsl.parse(TINY + "region C = y == 0 | B\nformula true\n", check=False)
TINY_SPACE = Space.of([(v.name, v.kind, v.lo, v.hi) for v in TINY_SPEC.variables])
TINY_ENV: dict[str, Region] = {}
for _r in TINY_SPEC.regions:
    TINY_ENV[_r.name] = region_of(_r.expr, TINY_SPACE, TINY_ENV)
TINY_REGIONS = spec_regions(TINY_SPEC)
TINY_POINTS = list(enumerate_points(TINY_SPACE))

_atoms = st.one_of(
    st.sampled_from([RegionRef("A"), RegionRef("B"), RegionRef("C"), BoolConst(True)]),
    st.builds(
        Compare,
        st.sampled_from(["x", "y"]),
        st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
        st.sampled_from([Fraction(0), Fraction(1), Fraction(1, 2), Fraction(3)]),
    ),
)
_bounds = st.one_of(
    st.none(),
    st.tuples(st.integers(0, 2), st.integers(0, 2)).map(
        lambda p: Bounds(Fraction(min(p)), Fraction(max(p)))
    ),
)


def _extend(sub: st.SearchStrategy[Expr]) -> st.SearchStrategy[Expr]:
    return st.one_of(
        st.builds(Not, sub),
        st.builds(And, sub, sub),
        st.builds(Or, sub, sub),
        st.builds(Implies, sub, sub),
        st.builds(Next, sub),
        st.builds(Eventually, sub, _bounds),
        st.builds(Always, sub, _bounds),
        st.builds(Until, sub, sub, _bounds),
    )


formulas = st.recursive(_atoms, _extend, max_leaves=8)
traces = st.lists(st.sampled_from(TINY_POINTS), min_size=1, max_size=6)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas, traces)
def test_sign_agrees_with_the_boolean_semantics(expr: Expr, trace: list[Any]) -> None:
    """rho > 0 => satisfied, rho < 0 => violated, at every position; the Boolean verdict is
    both the recursive semantics above and the library's progression (emptiness test)."""
    names = ("x", "y")
    values = np.array([[float(c) for c in v] for v in trace])[None]
    r = robustness_signal(expr, values, names, TINY_REGIONS)[0]
    alpha = make_alphabet(expr, TINY_SPACE, TINY_ENV)
    res = Residuals(expr, alpha.atoms)
    d = res.initial()
    for v in trace:
        (m,) = [m for m, c in zip(alpha.letters, alpha.cells, strict=True) if contains(c, v)]
        d = res.progress(d, m)
    assert res.emp(d) == holds(expr, trace, 0, names, TINY_REGIONS)
    for i in range(len(trace)):
        sat = holds(expr, trace, i, names, TINY_REGIONS)
        assert not (r[i] > 0 and not sat) and not (r[i] < 0 and sat), (expr, trace, i, r[i])
    # negation is exact, and the scalar API agrees with the batch API
    assert robustness(Not(expr), trace, names, TINY_REGIONS) == -r[0]


@settings(max_examples=60, deadline=None)
@given(formulas, st.lists(traces, min_size=2, max_size=4))
def test_batch_rows_are_independent(expr: Expr, ts: list[list[Any]]) -> None:
    n = min(map(len, ts))
    batch = np.array([[[float(c) for c in v] for v in t[:n]] for t in ts])
    r = robustness_signal(expr, batch, ("x", "y"), TINY_REGIONS)
    for b, t in enumerate(ts):
        one = [robustness(expr, t[:n], ("x", "y"), TINY_REGIONS, i) for i in range(n)]
        assert list(r[b]) == one


def test_equality_atoms_are_never_positive_on_the_recurrence_grid() -> None:
    """P18: on the int grid, Phi's robustness is <= 0 even when it holds; decide with Booleans."""
    task = load_task(SPECS / "recurrence.toml")
    mdp = build_taumdp(task)
    hist = reachable_histories(mdp)
    assert hist is not None
    windows = mdp.decode(np.array(sorted(set(np.concatenate(hist[mdp.tau - 1 :]).tolist()))))
    r = robustness_signal(mdp.shape.phi, mdp.values[windows], mdp.names, mdp.regions)[:, 0]
    assert r.max() == 0 and r.min() == -3
    sample = windows[:: max(1, len(windows) // 3000)]
    sat = [holds(mdp.shape.phi, mdp.values[w].tolist(), 0, mdp.names, mdp.regions) for w in sample]
    rs = r[:: max(1, len(windows) // 3000)]
    assert any(sat) and not all(sat)
    assert all((rs == 0) == np.array(sat))  # here rho == 0 exactly when Phi holds


# -- 3. applicability ------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["sequential", "branching"])
def test_automaton_tasks_are_not_applicable(name: str) -> None:
    with pytest.raises(NotApplicableError) as err:
        train(load_task(SPECS / f"{name}.toml"), "taumdp", 0)
    msg = str(err.value)
    assert f"the tau-MDP baseline does not apply to task '{name}'" in msg
    assert "explicit automaton, not a temporal formula" in msg and "[T014]" in msg


def _task(tmp_path: Path, formula: str, size: str = "[3, 3]", start: str = "[0, 0]",
          horizon: int = 6, extra: str = "", header: str = "") -> Task:  # fmt: skip
    sx, sy = (int(v) for v in size.strip("[]").split(","))
    (tmp_path / "t.sa").write_text(
        f"var x : int [0, {sx - 1}]\nvar y : int [0, {sy - 1}]\n"
        f"region A = x == 1 & y == 1\nregion B = x == {sx - 1}\n{header}formula {formula}\n"
    )
    text = (
        f'[task]\nname = "t"\nspec = "t.sa"\n[env]\nsize = {size}\nstart = {start}\n'
        f"horizon = {horizon}\n[train]\nepisodes = 40\neval_every = 10\n{extra}"
    )
    return parse_task(text, "t.toml", base=tmp_path)


@pytest.mark.parametrize(
    ("formula", "why"),
    [
        ("F A", "the outer F is unbounded"),
        ("F[1,4] A", "the outer interval [1, 4] does not start at 0"),
        ("G[0,3] F A", "has an unbounded operator"),
        ("F[0,2] A & F[0,3] B", "is not of the form F[0,T] Phi or G[0,T] Phi"),
    ],
)
def test_other_formula_shapes_are_not_applicable(tmp_path: Path, formula: str, why: str) -> None:
    with pytest.raises(NotApplicableError, match=re.escape(why)):
        train_taumdp(_task(tmp_path, formula), 0)


def test_shapes_of_the_paper_tasks() -> None:
    reach = tau_shape(load_task(SPECS / "reach.toml"))
    recur = tau_shape(load_task(SPECS / "recurrence.toml"))
    assert (reach.op, reach.T, reach.tau) == ("F", 14, 1)
    assert (recur.op, recur.T, recur.tau) == ("G", 10, 6)


# -- 4. state counts: exact forward enumeration against brute force ----------------------------


def brute_histories(task: Task, tau: int, steps: int) -> list[set[tuple[int | None, ...]]]:
    """Tuples of the last tau cells (None-padded) reachable at each t, by plain sets."""
    g = grid_of(task)
    start = (None,) * (tau - 1) + (g.cell(g.start),)
    out = [{start}]
    for _ in range(steps):
        out.append(
            {
                (*h[1:], int(g.succ[h[-1], a, k]))
                for h in out[-1]
                for a in range(9)
                for k in range(3)
                if g.probs[a, k] > 0
            }
        )
    return out


def test_reach_state_count() -> None:
    task = load_task(SPECS / "reach.toml")
    mdp = build_taumdp(task)
    hist = reachable_histories(mdp)
    assert hist is not None and mdp.steps == 14
    brute = brute_histories(task, 1, 14)
    assert [h.size for h in hist] == [len(b) for b in brute]
    assert [h.size for h in hist] == [1, 4, 9, 16, 25] + [36] * 10
    assert sum(h.size for h in hist[:-1]) == 379  # (cell, t) decision states, t = 0..13


def test_recurrence_state_count_and_walks() -> None:
    """217,156 reachable 6-windows (= walks of 5 moves; SEMANTICS's 16 * 9^5 ~ 9.4e5 assumes
    9 distinct successors everywhere, but the border clamps them) and 1,903,653 (history, t)."""
    task = load_task(SPECS / "recurrence.toml")
    mdp = build_taumdp(task)
    hist = reachable_histories(mdp)
    assert hist is not None
    counts = [h.size for h in hist]
    assert counts[:7] == [1, 9, 64, 441, 3025, 20736, 142129] and set(counts[7:]) == {217156}
    assert sum(counts[:-1]) == 1_903_653
    assert len(set(np.concatenate(hist).tolist())) == 220_696
    g = grid_of(task)
    adj = np.zeros((g.n_cells, g.n_cells), dtype=np.int64)
    for c in range(g.n_cells):
        adj[c, np.unique(g.succ[c])] = 1
    one = np.ones(g.n_cells, dtype=np.int64)
    assert int(one @ np.linalg.matrix_power(adj, 5) @ one) == 217_156


def test_shorter_windows_match_brute_force(tmp_path: Path) -> None:
    task = _task(tmp_path, "G[0,4] (F[0,2] A & F[0,2] B)", size="[4, 4]", start="[1, 2]", horizon=7)
    mdp = build_taumdp(task)
    hist = reachable_histories(mdp)
    assert hist is not None and mdp.tau == 3
    brute = brute_histories(task, 3, mdp.steps)
    none = mdp.product.n_env_states
    for h, b in zip(hist, brute, strict=True):
        got = {tuple(None if c == none else c for c in mdp.cells(int(code))) for code in h}
        assert got == b
    assert reachable_histories(mdp, limit=100) is None


# -- 5. rewards ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["reach", "recurrence"])
def test_rewards_are_finite_at_beta_50(name: str) -> None:
    mdp = build_taumdp(load_task(SPECS / f"{name}.toml"))
    assert mdp.beta == 50
    hist = reachable_histories(mdp)
    assert hist is not None
    r = mdp.rewards(mdp.decode(np.array(sorted(set(np.concatenate(hist[mdp.tau - 1 :]).tolist())))))
    assert np.all(np.isfinite(r))
    if name == "reach":  # exp(50 (rho - 1)): rho = 1 -> 1, rho = -4 -> e^-250
        assert r.max() == 1.0 and r.min() == pytest.approx(math.exp(-250), rel=1e-12)
    else:  # -exp(-50 (rho + 3)): rho = -3 -> -1, rho = 0 -> -e^-150
        assert r.min() == -1.0 and r.max() == pytest.approx(-math.exp(-150), rel=1e-12)


def test_reward_values_by_hand() -> None:
    task = load_task(SPECS / "reach.toml")
    mdp = build_taumdp(task)
    g = grid_of(task)
    cells = np.array([[g.cell((5, 5))], [g.cell((4, 4))], [g.cell((3, 5))]])
    # rho = 1, 0, -1  ->  e^0, e^-50, e^-100 (the paper's e^(50 rho) times e^-50)
    assert mdp.rewards(cells).tolist() == [1.0, math.exp(-50), math.exp(-100)]


def test_clipping_keeps_huge_betas_finite(tmp_path: Path) -> None:
    mdp = build_taumdp(_task(tmp_path, "G[0,3] F[0,1] B", extra="beta = 1000000.0\n"))
    r = mdp.rewards(np.array([[0, 0], [2 * 3, 2 * 3], [0, 2 * 3]]))
    assert np.all(np.isfinite(r)) and r.min() == -1.0 and r.max() == -math.exp(-CLIP)


# -- 6. evaluation of greedy history policies --------------------------------------------------


def brute_acceptance(task: Task, mdp: Any, q: dict[int, list[float]], pool: Any) -> float:
    """Sum over every outcome sequence of its probability times [the whole trace satisfies
    phi] (Boolean semantics, no automaton): valid because the horizon covers hrz(phi)."""
    g = grid_of(task)
    body = task.spec.body
    assert isinstance(body, Formula)
    names, regions = mdp.names, mdp.regions

    def rec(t: int, code: int, trace: list[tuple[int, int]], p: float) -> float:
        if t == mdp.product.horizon:
            return p if holds(body.expr, trace, 0, names, regions) else 0.0
        a = greedy(q, t * mdp.width + code, pool)
        total = 0.0
        for k in range(3):
            if g.probs[a, k] > 0:
                c2 = int(g.succ[g.cell(trace[-1]), a, k])
                total += rec(t + 1, (code % mdp.keep) * mdp.base + c2, [*trace, g.pos(c2)],
                             p * g.probs[a, k])  # fmt: skip
        return total

    return rec(0, mdp.start_codes[0], [g.start], 1.0)


@pytest.mark.parametrize(
    ("formula", "horizon"),
    [("F[0,3] (A & X B)", 4), ("G[0,2] F[0,1] B", 4), ("G[0,1] (F[0,2] A | G[0,1] B)", 5)],
)
def test_exact_acceptance_matches_enumeration_of_outcomes(
    tmp_path: Path, formula: str, horizon: int
) -> None:
    task = _task(tmp_path, formula, horizon=horizon)
    mdp = build_taumdp(task)
    rng = np.random.default_rng(7)
    pool = rng.random(TIE_POOL)
    hist = reachable_histories(mdp)
    assert hist is not None
    for trial in range(4):
        # random Q rows on a random half of the keys; ties and unvisited keys use the pool
        q = {
            t * mdp.width + int(c): rng.integers(0, 3, 9).astype(float).tolist()
            for t, h in enumerate(hist)
            for c in h
            if rng.random() < 0.5 or trial == 0
        }
        exact = exact_acceptance(mdp, q, pool)
        assert exact == pytest.approx(brute_acceptance(task, mdp, q, pool), abs=1e-12)


def test_reach_exact_matches_the_product_evaluator() -> None:
    """With tau = 1 a history policy is a (t, cell) policy: evaluate it on the product too."""
    task = load_task(SPECS / "reach.toml")
    mdp = build_taumdp(task)
    product = build_product(task)
    rng = np.random.default_rng(3)
    pool = rng.random(TIE_POOL)
    n, h = product.n_states, product.horizon
    policy = rng.integers(0, 9, (h, product.n_env_states))
    policy[:, :] = np.where(rng.random(policy.shape) < 0.6, 1, policy)  # mostly NE
    q = {t * mdp.width + c: np.eye(9)[policy[t, c]].tolist() for t in range(h) for c in range(36)}
    flat = np.array([policy[t, s % product.n_env_states] for t in range(h) for s in range(n)])
    theirs = product_exact(product_tables(product), policy_q(flat, 9), pool, True)
    assert exact_acceptance(mdp, q, pool) == pytest.approx(theirs, abs=1e-12)
    u = rng.random((20_000, h))
    p = sampled_acceptance(mdp, q, pool, u) / len(u)
    assert abs(p - theirs) < 4 * math.sqrt(theirs * (1 - theirs) / len(u)) + 1e-9


def solve_tau_objective(task: Task, mdp: Any) -> tuple[dict[int, list[float]], float]:
    """Backward induction of the tau-MDP objective itself (expected sum of window rewards)
    over the enumerated (t, history) states: its optimal Q table and value."""
    hist = reachable_histories(mdp)
    assert hist is not None
    g = grid_of(task)
    paid = np.array(sorted(set(np.concatenate(hist[mdp.tau - 1 :]).tolist())))
    rew = mdp.rewards(mdp.decode(paid))
    v = np.zeros(hist[-1].size)
    q: dict[int, list[float]] = {}
    for t in range(mdp.steps - 1, -1, -1):
        h = hist[t]
        qt = np.zeros((h.size, 9))
        for a, k in itertools.product(range(9), range(3)):
            if g.probs[a, k] > 0:
                h2 = (h % mdp.keep) * mdp.base + g.succ[h % mdp.base, a, k]
                r = rew[np.searchsorted(paid, h2)] if t + 1 >= mdp.tau - 1 else 0.0
                qt[:, a] += g.probs[a, k] * (r + v[np.searchsorted(hist[t + 1], h2)])
        q.update(zip((t * mdp.width + h).tolist(), qt.tolist(), strict=True))
        v = qt.max(axis=1)
    return q, float(v[0])


def _variant(tmp_path: Path, name: str, old: str, new: str) -> Task:
    """A paper task with its formula edited (spec and task file copied to tmp_path)."""
    (tmp_path / f"{name}.sa").write_text((SPECS / f"{name}.sa").read_text().replace(old, new))
    return parse_task((SPECS / f"{name}.toml").read_text(), f"{name}.toml", base=tmp_path)


@pytest.mark.parametrize(
    ("name", "old", "new", "p_star"),
    [
        ("reach", "", "", 1.0),
        ("reach", "F[0,14]", "F[0,4]", 0.6561),  # SEMANTICS.md 7.4: N = 4 gives 0.9^4
        ("recurrence", "F[0,5]", "F[0,2]", 0.708790),  # SEMANTICS.md 7.4
    ],
)
def test_the_tau_objective_is_aligned_with_acceptance(
    tmp_path: Path, name: str, old: str, new: str, p_star: float
) -> None:
    """The optimal policy of the tau-MDP objective (beta = 50, windows as paid) attains p*:
    the reward windows, the rescaling and the history coding lose nothing."""
    task = _variant(tmp_path, name, old, new)
    mdp = build_taumdp(task)
    q, value = solve_tau_objective(task, mdp)
    assert math.isfinite(value)
    pool = np.random.default_rng(0).random(TIE_POOL)
    assert exact_acceptance(mdp, q, pool) == pytest.approx(p_star, abs=5e-7)
    assert solve_product(mdp.product).p_star == pytest.approx(p_star, abs=5e-7)


# -- 7. training runs ------------------------------------------------------------------------


def test_reach_run_record() -> None:
    task = load_task(SPECS / "reach.toml")
    record = train(task, "taumdp", 0)
    assert record.method == "taumdp" and record.episodes == 500 and record.horizon == 25
    assert list(record.curve) == list(CURVE_COLUMNS)
    assert record.curve["episode"] == checkpoints(500, 5)
    assert record.steps == 500 * 14 == record.curve["steps"][-1]
    assert record.p_star == pytest.approx(1.0)
    e = record.extra
    assert (e["tau"], e["beta"], e["reachable_states"]) == (1, 50, 379)
    assert e["reachable_histories"] == 36
    assert 0 < e["visited_states"] <= 379 and e["reward_clip"] == CLIP
    assert e["formula"] == "F[0,14] (A)" and e["reward_scale_log"] == -50
    assert all(0 <= v <= 1 for v in record.curve["exact_acceptance"])
    assert record.final_exact > 0.5  # learns something within the paper's 500 episodes
    again = train(task, "taumdp", 0)
    assert again.curve == record.curve  # seeded: bit-identical curves
    other = train(task, "taumdp", 100)
    assert other.curve != record.curve


def test_recurrence_smoke() -> None:
    task = load_task(SPECS / "recurrence.toml")
    record = train_taumdp(task, 0, episodes=30)
    assert record.curve["episode"] == [1, 11, 21, 30]
    assert record.extra["tau"] == 6 and record.extra["reachable_states"] == 1_903_653
    assert record.steps == 30 * 15
    assert all(0 <= v <= 1 for v in record.curve["exact_acceptance"])


def test_without_enumeration_exact_is_nan(tmp_path: Path) -> None:
    task = _task(tmp_path, "G[0,2] F[0,1] B", horizon=4)
    record = train_taumdp(task, 1, max_states=10)
    assert all(math.isnan(v) for v in record.curve["exact_acceptance"])
    assert record.extra["reachable_states"] is None and record.extra["visited_states"] > 0
    full = train_taumdp(task, 1)
    assert full.curve["sampled_acceptance"] == record.curve["sampled_acceptance"]


def test_stationary_histories_option(tmp_path: Path) -> None:
    task = _task(tmp_path, "G[0,2] F[0,1] B", horizon=4, extra="time_in_state = false\n")
    record = train_taumdp(task, 0)
    mdp = build_taumdp(task)
    hist = reachable_histories(mdp)
    assert hist is not None
    assert record.extra["reachable_states"] == np.unique(np.concatenate(hist[:-1])).size
    assert record.extra["time_in_state"] is False


# -- 8. docs ---------------------------------------------------------------------------------


def test_docs_code_blocks_run(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every python block of docs/taumdp.md runs from the repo root; its output is in the doc."""
    monkeypatch.chdir(ROOT)
    text = (ROOT / "docs" / "taumdp.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    for block in blocks:
        out = io.StringIO()
        with redirect_stdout(out):
            exec(compile(block, "docs/taumdp.md", "exec"), {})
        assert out.getvalue().strip() in text
