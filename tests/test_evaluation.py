"""The evaluation kernels (issue 13) against the dense evaluator they replaced and a
backward dynamic programme, on every paper task and on random small finite MDPs, for
both state layouts ((s, q) and (t, s, q)), in both engines; the exact estimator of
issue 24 (ties averaged uniformly, or the first maximiser) against a dense stochastic
oracle and, without ties, against the previous estimator to the bit; and the reuse of
exact values.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import SPECS

from sadsl import load_task
from sadsl.experiments.run import train
from sadsl.rl import build_product
from sadsl.rl.learners import TIE_POOL, greedy_policy, product_tables
from sadsl.rl.learners.dense import dense_exact_acceptance
from sadsl.rl.learners.evaluate import (
    Evaluator,
    exact_acceptance,
    greedy_caches,
    to_published,
    to_storage,
)
from sadsl.rl.learners.qlearning import kernel_inputs, make_engine
from sadsl.rl.learners.tables import ProductTables, start_cumulative
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables

PAPER = ["reach", "recurrence", "sequential", "branching"]


def backward_value(tables: ProductTables, q: np.ndarray, pool: np.ndarray, tis: bool) -> float:
    """P(accepted within the horizon) of the greedy policy of ``q`` (published rows) by
    backward induction: V_H = 0; V_t(x) = sum_k p_k [accept(x_k) or (not stop(x_k) and
    V_{t+1}(x_k))].  Another algorithm than the forward sweep, over the same tables."""
    t = tables
    n, a, k = t.n_states, t.n_actions, t.n_outcomes
    policy = greedy_policy(q, pool)
    ns = t.next_state.reshape(n, a, k)
    pr = t.probs.reshape(n, a, k)
    value = np.zeros(n)
    for step in range(t.horizon - 1, -1, -1):
        acts = policy[step * n : (step + 1) * n] if tis else policy
        succ = ns[np.arange(n), acts]  # (n, k)
        gain = np.where(t.accept[succ], 1.0, np.where(t.stop[succ], 0.0, value[succ]))
        value = (pr[np.arange(n), acts] * gain).sum(axis=1)
    return float(np.dot(t.start_probs, value[t.starts]))


def uniform_value(tables: ProductTables, q: np.ndarray, tis: bool) -> float:
    """The oracle of the exact estimator: P(accepted within the horizon) of the greedy
    policy that takes each of a row's k maximisers with probability 1/k, by backward
    induction over the dense stochastic policy (another algorithm than the forward mass
    propagation, over the same tables)."""
    t = tables
    n, a, k = t.n_states, t.n_actions, t.n_outcomes
    ties = q == q.max(axis=1, keepdims=True)
    weights = ties / ties.sum(axis=1, keepdims=True)
    ns = t.next_state.reshape(n, a, k)
    pr = t.probs.reshape(n, a, k)
    value = np.zeros(n)
    for step in range(t.horizon - 1, -1, -1):
        w = weights[step * n : (step + 1) * n] if tis else weights
        gain = np.where(t.accept[ns], 1.0, np.where(t.stop[ns], 0.0, value[ns]))
        value = (w[:, :, None] * pr * gain).sum(axis=(1, 2))
    return float(np.dot(t.start_probs, value[t.starts]))


def evaluators(
    tables: ProductTables, q: np.ndarray, pool: np.ndarray, tis: bool, ties: str = "uniform"
) -> list[Any]:
    """One evaluator per engine, at a checkpoint of the greedy policy of ``q``."""
    flat, m, c, f, masks = greedy_caches(q, tables.n_states)
    numba = Evaluator(tables, tis, "numba", ties)
    numba.checkpoint(flat, m, c.astype(np.int8), f.astype(np.int8), masks, pool)
    python = Evaluator(tables, tis, "python", ties)
    python.checkpoint(flat.tolist(), m.tolist(), c.tolist(), f.tolist(), [], pool.tolist())
    return [numba, python]


def check_all(tables: ProductTables, q: np.ndarray, pool: np.ndarray, tis: bool) -> float:
    """The estimator in both engines: ``first`` is the previous estimator's value with a
    pool of zeros (its dense sweep), bit for bit (the same sums in the same order; the
    evaluator caps the probability at 1, where a few million products round past it);
    ``uniform`` is the tie average, equal in both engines to the bit and to the oracle."""
    zeros = np.zeros(TIE_POOL)
    first = [ev.exact() for ev in evaluators(tables, q, pool, tis, "first")]
    dense = dense_exact_acceptance(tables, q, zeros, tis)
    assert first == [min(dense, 1.0)] * 2
    assert dense == pytest.approx(backward_value(tables, q, zeros, tis), abs=1e-12)
    uniform = [ev.exact() for ev in evaluators(tables, q, pool, tis)]
    assert uniform[0] == uniform[1]
    assert uniform[0] == pytest.approx(min(uniform_value(tables, q, tis), 1.0), abs=1e-12)
    no_ties = q + np.arange(q.shape[1]) * 1e-3  # the previous estimator, to the bit
    assert [ev.exact() for ev in evaluators(tables, no_ties, pool, tis)] == [
        min(dense_exact_acceptance(tables, no_ties, pool, tis), 1.0)
    ] * 2
    return uniform[0]


@pytest.mark.parametrize("tis", [False, True], ids=["s-q", "t-s-q"])
@pytest.mark.parametrize("name", PAPER)
def test_exact_kernel_equals_dense_and_backward_dp_on_the_paper_tasks(name: str, tis: bool) -> None:
    task = load_task(SPECS / f"{name}.toml")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, time_in_state=tis))
    product = build_product(task)
    tables = product_tables(product)
    rng = np.random.default_rng(5)
    for episodes in (1, 150):  # untrained (all ties) and partly trained (partial ties)
        q = train(task, "symbolic", 0, episodes=episodes).q
        assert q is not None
        check_all(tables, q, rng.random(TIE_POOL), tis)


@pytest.mark.parametrize("tis", [False, True], ids=["s-q", "t-s-q"])
def test_sampled_rollouts_are_the_same_in_both_engines(tis: bool) -> None:
    task = load_task(SPECS / "reach.toml")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, time_in_state=tis))
    tables = product_tables(build_product(task))
    q = train(task, "symbolic", 0, episodes=200).q
    assert q is not None
    rng = np.random.default_rng(2)
    pool, u = rng.random(TIE_POOL), rng.random((500, tables.horizon))
    hits = [ev.sampled(u, None) for ev in evaluators(tables, q, pool, tis)]
    assert hits[0] == hits[1]
    assert 0 < hits[0] < 500


# -- random small finite MDPs ------------------------------------------------------------


@st.composite
def small_tables(draw: Any) -> tuple[ProductTables, np.ndarray, np.ndarray, bool]:
    """A random product (states, actions, outcomes, flags, starts) and a Q table with ties."""
    n = draw(st.integers(1, 9))
    a = draw(st.integers(1, 5))
    k = draw(st.integers(1, 3))
    horizon = draw(st.integers(1, 7))
    tis = draw(st.booleans())
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    ns = rng.integers(0, n, (n, a, k))
    weights = rng.random((n, a, k)) * (rng.random((n, a, k)) < 0.8)
    weights[..., 0] += 1e-3  # every row has some outcome
    probs = weights / weights.sum(axis=2, keepdims=True)
    cum = np.cumsum(probs, axis=2)
    cum[..., -1] = 1.0
    accept = rng.random(n) < 0.25
    fail = ~accept & (rng.random(n) < 0.2)
    reject = ~accept & (rng.random(n) < 0.15)
    n_starts = draw(st.integers(1, min(3, n)))
    starts = np.sort(rng.choice(n, n_starts, replace=False)).astype(np.int64)
    start_probs = rng.random(n_starts) + 0.1
    start_probs /= start_probs.sum()
    tables = ProductTables(
        ns.reshape(-1).astype(np.int64),
        cum.reshape(-1),
        probs.reshape(-1),
        accept,
        fail,
        reject,
        starts,
        start_probs,
        start_cumulative(start_probs),
        horizon,
        n,
        a,
        k,
    )
    rows = n * (horizon if tis else 1)
    q = rng.integers(0, draw(st.integers(1, 3)), (rows, a)).astype(np.float64)  # ties
    return tables, q, rng.random(TIE_POOL), tis


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_tables())
def test_exact_kernel_equals_dense_and_backward_dp_on_random_mdps(case: Any) -> None:
    tables, q, pool, tis = case
    value = check_all(tables, q, pool, tis)
    assert 0.0 <= value <= 1.0 + 1e-12


@settings(max_examples=60, deadline=None)
@given(small_tables())
def test_sampled_rollouts_on_random_mdps(case: Any) -> None:
    tables, q, pool, tis = case
    rng = np.random.default_rng(0)
    u = rng.random((300, tables.horizon))
    us = rng.random(300)
    hits = [ev.sampled(u, us) for ev in evaluators(tables, q, pool, tis)]
    assert hits[0] == hits[1]
    exact = dense_exact_acceptance(tables, q, pool, tis)
    if exact in (0.0, 1.0):  # certain outcomes are sampled exactly
        assert hits[0] == 300 * exact


@pytest.mark.parametrize("ties", ["uniform", "first"])
@pytest.mark.parametrize("engine", [0, 1], ids=["numba", "python"])
def test_reused_only_when_the_maximisers_are_unchanged_where_it_was_read(
    ties: str, engine: int
) -> None:
    task = load_task(SPECS / "reach.toml")
    tis = task.train.time_in_state
    tables = product_tables(build_product(task))
    n, horizon = tables.n_states, tables.horizon
    q = train(task, "symbolic", 0, episodes=400).q
    assert q is not None
    rng = np.random.default_rng(4)
    ev = evaluators(tables, q, rng.random(TIE_POOL), tis, ties)[engine]
    first = ev.exact()
    assert (ev.full, ev.reused) == (1, 0)
    assert ev._read > 0
    stored = [int(r) for r in ev._rows[: ev._read]]
    read = {(r % horizon) * n + r // horizon for r in stored}  # the published rows
    # the same tables, a new pool (the estimator draws nothing): reused
    ev.checkpoint(*caches(q, tables, engine), rng.random(TIE_POOL))
    assert ev.exact() == first and ev.reused == 1
    # a row the sweep never read changes: still reused, and still the exact value
    unread = sorted(set(range(q.shape[0])) - read)
    assert unread
    q2 = q.copy()
    q2[unread[0]] = np.arange(tables.n_actions)[::-1]
    ev.checkpoint(*caches(q2, tables, engine), rng.random(TIE_POOL))
    assert ev.exact() == first and ev.reused == 2
    assert exact_acceptance(tables, q2, None, tis, ties) == first
    # read rows change their values but keep their maximisers: reused
    q4 = q.copy()
    rows = sorted(read)
    q4[rows] = np.where(q[rows] == q[rows].max(axis=1, keepdims=True), q[rows] + 1, q[rows])
    ev.checkpoint(*caches(q4, tables, engine), rng.random(TIE_POOL))
    assert ev.exact() == first and ev.reused == 3
    # a read row changes its maximisers: evaluated afresh
    row = min(read)
    q3 = q.copy()
    q3[row] = 0.0
    q3[row, (int(np.argmax(q[row])) + 1) % tables.n_actions] = 1.0
    ev.checkpoint(*caches(q3, tables, engine), rng.random(TIE_POOL))
    assert ev.exact() == exact_acceptance(tables, q3, None, tis, ties)
    assert ev.full == 2
    # and back: evaluated afresh again, to the first value
    ev.checkpoint(*caches(q, tables, engine), rng.random(TIE_POOL))
    assert ev.exact() == first and ev.full == 3


def caches(q: np.ndarray, tables: ProductTables, engine: int = 0) -> tuple[Any, ...]:
    """The row caches of ``q`` as the numba (0) or the reference (1) engine keeps them."""
    flat, m, c, f, masks = greedy_caches(q, tables.n_states)
    if engine:
        return flat.tolist(), m.tolist(), c.tolist(), f.tolist(), []
    return flat, m, c.astype(np.int8), f.astype(np.int8), masks


def test_an_untrained_table_is_reused_whatever_the_pool() -> None:
    task = load_task(SPECS / "reach.toml")
    tables = product_tables(build_product(task))
    q = np.zeros((tables.n_states * tables.horizon, tables.n_actions))
    rng = np.random.default_rng(9)
    ev = evaluators(tables, q, rng.random(TIE_POOL), True)[0]
    value = ev.exact()
    ev.checkpoint(*caches(q, tables), rng.random(TIE_POOL))
    assert ev.exact() == value
    assert (ev.full, ev.reused) == (1, 1)
    assert value == pytest.approx(uniform_value(tables, q, True), abs=1e-12)


# -- the engines' caches -------------------------------------------------------------------


@pytest.mark.parametrize("tis", [False, True], ids=["s-q", "t-s-q"])
def test_the_engines_row_caches_and_tie_masks_stay_exact(tis: bool) -> None:
    """After training, M, C, F (both engines) and the numba engine's tie masks T are what
    the Q table says; the state-major storage round-trips to the published order."""
    task = load_task(SPECS / "recurrence.toml")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, time_in_state=tis))
    product = build_product(task)
    inputs = kernel_inputs(
        product, reward_tables(product, get_method("symbolic"), task.train), task.train, 300
    )
    rand = np.random.default_rng(0).random((300, product.horizon, 3))
    for name in ("numba", "python"):
        engine = make_engine(name, inputs, task.train.q_init)
        engine.train(rand, 0)
        flat, m, c, f, masks = (np.asarray(x) for x in engine.caches())
        q = flat.reshape(-1, product.n_actions)
        assert np.array_equal(to_published(q, product.n_states), engine.q_table())
        assert np.array_equal(to_storage(engine.q_table(), product.n_states), q)
        want = greedy_caches(q)
        assert np.array_equal(m, want[1])
        assert np.array_equal(c, want[2])
        assert np.array_equal(f, want[3])
        assert (c < product.n_actions).any()  # training did break some ties
        if name == "numba":
            assert np.array_equal(masks, want[4])
        else:
            assert masks.size == 0  # the reference engine scans Q rows instead


def test_rows_too_wide_for_a_mask_scan_the_q_row() -> None:
    """More actions than a 64-bit mask holds: the kernels find tied maxima in Q itself."""
    rng = np.random.default_rng(1)
    n, a, k, horizon = 6, 70, 2, 4
    ns = rng.integers(0, n, (n, a, k))
    probs = np.full((n, a, k), 0.5)
    cum = np.cumsum(probs, axis=2)
    accept = np.zeros(n, dtype=bool)
    accept[5] = True
    none = np.zeros(n, dtype=bool)
    one = np.ones(1)
    tables = ProductTables(
        ns.reshape(-1), cum.reshape(-1), probs.reshape(-1), accept, none, none,
        np.zeros(1, dtype=np.int64), one, one, horizon, n, a, k,
    )  # fmt: skip
    q = rng.integers(0, 2, (n, a)).astype(np.float64)
    pool = rng.random(TIE_POOL)
    flat, m, c, f, masks = greedy_caches(q)
    assert masks.size == 0
    zeros = np.zeros(TIE_POOL)
    ev = Evaluator(tables, False, ties="first")
    ev.checkpoint(flat, m, c.astype(np.int8), f.astype(np.int8), masks, pool)
    assert ev.exact() == dense_exact_acceptance(tables, q, zeros)
    assert ev.exact() == pytest.approx(backward_value(tables, q, zeros, False), abs=1e-12)
    ev = Evaluator(tables, False)
    ev.checkpoint(flat, m, c.astype(np.int8), f.astype(np.int8), masks, pool)
    assert ev.exact() == pytest.approx(uniform_value(tables, q, False), abs=1e-12)
