"""The RL backend against brute-force models built directly from SEMANTICS.md 6 and 7.1."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from gridtasks import grid_of
from paths import ROOT

import sadsl
from sadsl import load_task
from sadsl.experiments.analysis.statistics import wilson
from sadsl.experiments.run import checkpoints, train
from sadsl.rl import build_product, solve_product
from sadsl.rl.envs.gridworld import GridWorld, parse_ascii_map
from sadsl.rl.learners import (
    TIE_POOL,
    exact_acceptance,
    greedy_policy,
    policy_q,
    product_tables,
    sampled_acceptance,
)
from sadsl.rl.learners.qlearning import kernel_inputs, make_engine
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables

SPECS = ROOT / "specs"
TASKS = ["reach", "recurrence", "sequential", "branching"]

# Compass directions as (dx, dy) with NORTH = +x, listed clockwise from NORTH.
COMPASS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def brute_outcomes(
    size: tuple[int, int],
    walls: set[tuple[int, int]],
    slip: float,
    pos: tuple[int, int],
    action: int,
) -> dict[tuple[int, int], float]:
    """SEMANTICS.md 7.1 written out: slip to the +-45 degree neighbours, clamp, walls cancel."""
    if action == 8:
        return {pos: 1.0}
    out: dict[tuple[int, int], float] = {}
    for direction, p in (
        (action, 1 - slip),
        ((action + 1) % 8, slip / 2),
        ((action + 7) % 8, slip / 2),
    ):
        dx, dy = COMPASS[direction]
        x = max(0, min(size[0] - 1, pos[0] + dx))
        y = max(0, min(size[1] - 1, pos[1] + dy))
        target = pos if (x, y) in walls else (x, y)
        out[target] = out.get(target, 0.0) + p
    return out


def table_outcomes(g: GridWorld, pos: tuple[int, int], action: int) -> dict[tuple[int, int], float]:
    out: dict[tuple[int, int], float] = {}
    cell = g.cell(pos)
    for k in range(3):
        p = g.probs[action, k]
        if p > 0:
            target = g.pos(int(g.succ[cell, action, k]))
            out[target] = out.get(target, 0.0) + float(p)
    return out


@pytest.mark.parametrize("name", TASKS)
def test_grid_dynamics_match_the_written_rules(name: str) -> None:
    g = grid_of(load_task(SPECS / f"{name}.toml"))
    for cell in range(g.n_cells):
        pos = g.pos(cell)
        if pos in g.walls:
            continue
        for a in range(9):
            got = table_outcomes(g, pos, a)
            want = brute_outcomes(g.size, set(g.walls), g.slip, pos, a)
            assert got.keys() == want.keys(), (pos, a)
            for k, v in want.items():
                assert math.isclose(got[k], v), (pos, a, k)


def test_grid_examples() -> None:
    g = GridWorld((3, 3), (0, 0), 0.1)
    assert g.move((2, 2), 1) == (2, 2)  # NE at the corner
    assert g.move((2, 1), 1) == (2, 2)  # NE on the top row moves E
    w = GridWorld((3, 3), (0, 0), 0.1, frozenset({(1, 1)}))
    assert w.move((0, 0), 1) == (0, 0)  # into a wall: cancelled
    assert w.move((0, 1), 0) == (0, 1)
    assert table_outcomes(g, (1, 1), 8) == {(1, 1): 1.0}


def test_ascii_map_orientation() -> None:
    size, walls, start = parse_ascii_map("..#\n...\nS..\n")
    assert size == (3, 3)
    assert walls == {(2, 2)}  # first line is the northernmost row (x = 2)
    assert start == (0, 0)
    t = load_task(SPECS / "branching.toml")
    walls_b = set(grid_of(t).walls)
    assert all((x, 13) in walls_b for x in range(2, 16))
    assert (0, 13) not in walls_b and (1, 13) not in walls_b
    assert all((x, y) in walls_b for x in range(4, 11) for y in range(4, 11))
    assert len(walls_b) == 14 + 49


@pytest.mark.parametrize("name", TASKS)
def test_product_reads_guards_on_the_next_state(name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    p = build_product(task)
    c = p.compiled
    g = grid_of(task)
    # Reset reads the first observation (D6.2).
    q0 = c.step(c.initial, {"x": g.start[0], "y": g.start[1]})
    assert p.starts.tolist() == [q0 * g.n_cells + g.cell(g.start)]
    assert p.start_probs.tolist() == [1.0]
    for q in range(c.n_locations):
        for cell in range(g.n_cells):
            x, y = g.pos(cell)
            assert p.delta[q, cell] == c.step(q, {"x": x, "y": y})
    # next_state composes the grid move with delta on the *next* cell (D6.1), everywhere.
    for s in range(p.n_states):
        q, cell = divmod(s, g.n_cells)
        for a in range(9):
            for k in range(3):
                cell2 = int(g.succ[cell, a, k])
                assert p.next_state[s, a, k] == p.delta[q, cell2] * g.n_cells + cell2


def brute_p_star(task: sadsl.rl.Task, horizon: int) -> float:
    """Finite-horizon DP written directly over (t, cell, q) with the brute-force model."""
    c = sadsl.compile_spec(task.spec)
    g = grid_of(task)

    @functools.cache
    def value(t: int, pos: tuple[int, int], q: int) -> float:
        if q == c.accepting:
            return 1.0
        if t == horizon:
            return 0.0
        best = 0.0
        for a in range(9):
            v = 0.0
            for nxt, pr in brute_outcomes(g.size, set(g.walls), g.slip, pos, a).items():
                v += pr * value(t + 1, nxt, c.step(q, {"x": nxt[0], "y": nxt[1]}))
            best = max(best, v)
        return best

    q0 = c.step(c.initial, {"x": g.start[0], "y": g.start[1]})
    return value(0, g.start, q0)


# SEMANTICS.md 7.4 [verified]
P_STAR = [
    ("reach", 25, 1.0),
    ("reach", 14, 1.0),
    ("reach", 5, 0.954990),
    ("reach", 4, 0.656100),
    ("recurrence", 15, 0.999571),
    ("recurrence", 16, 0.999571),
    ("recurrence", 20, 0.999571),
    ("recurrence", 14, 0.999551),
    ("recurrence", 13, 0.999199),
    ("recurrence", 12, 0.992097),
    ("recurrence", 11, 0.899705),
    ("sequential", 250, 1.0),
    ("sequential", 60, 0.999639),
    ("sequential", 50, 0.0),
    ("branching", 250, 1.0),
    ("branching", 40, 1.0),
    ("branching", 30, 0.999969),
    ("branching", 25, 0.0),
]


@pytest.mark.parametrize(("name", "horizon", "expected"), P_STAR)
def test_p_star_matches_semantics(name: str, horizon: int, expected: float) -> None:
    task = dataclasses.replace(load_task(SPECS / f"{name}.toml"), horizon=horizon)
    assert solve_product(build_product(task)).p_star == pytest.approx(expected, abs=1e-6)


def test_p_star_recurrence_f02_variant() -> None:
    text = (SPECS / "recurrence.sa").read_text().replace("F[0,5]", "F[0,2]")
    task = dataclasses.replace(load_task(SPECS / "recurrence.toml"), spec=sadsl.parse(text))
    assert solve_product(build_product(task)).p_star == pytest.approx(0.708790, abs=1e-6)


@pytest.mark.parametrize(
    ("name", "horizon"), [("reach", 5), ("reach", 25), ("recurrence", 15), ("branching", 30)]
)
def test_value_iteration_matches_brute_force(name: str, horizon: int) -> None:
    task = dataclasses.replace(load_task(SPECS / f"{name}.toml"), horizon=horizon)
    assert solve_product(build_product(task)).p_star == pytest.approx(
        brute_p_star(task, horizon), abs=1e-12
    )


def brute_policy_value(product: sadsl.rl.Product, grid: GridWorld, policy: np.ndarray) -> float:
    """P(accept) of a stationary policy by DP over (t, s) with the brute-force grid model."""
    g = grid
    horizon = product.horizon

    @functools.cache
    def value(t: int, s: int) -> float:
        q, cell = divmod(s, g.n_cells)
        if q == product.accepting:
            return 1.0
        if t == horizon:
            return 0.0
        v = 0.0
        pos = g.pos(cell)
        for nxt, pr in brute_outcomes(g.size, set(g.walls), g.slip, pos, int(policy[s])).items():
            c2 = g.cell(nxt)
            v += pr * value(t + 1, int(product.delta[q, c2]) * g.n_cells + c2)
        return v

    return value(0, int(product.starts[0]))


@pytest.mark.parametrize("name", ["reach", "recurrence", "branching"])
def test_exact_evaluation_matches_brute_force(name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    product = build_product(task)
    tables = product_tables(product)
    rng = np.random.default_rng(1)
    for _ in range(3):
        policy = rng.integers(0, 9, product.n_states)
        pool = rng.random(TIE_POOL)
        got = exact_acceptance(tables, policy_q(policy, 9), pool)
        assert got == pytest.approx(brute_policy_value(product, grid_of(task), policy), abs=1e-12)


def test_exact_evaluation_agrees_with_sampling() -> None:
    task = load_task(SPECS / "recurrence.toml")
    product = build_product(task)
    tables = product_tables(product)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = rng.integers(0, 3, (product.n_states, 9)).astype(float)  # with many ties
        pool = rng.random(TIE_POOL)
        policy = greedy_policy(q, pool)  # the policy the pool picks (rollouts break ties so)
        exact = exact_acceptance(tables, policy_q(policy, 9))
        n = 20_000
        hits = sampled_acceptance(tables, q, pool, rng.random((n, product.horizon)))
        assert exact == pytest.approx(brute_policy_value(product, grid_of(task), policy), abs=1e-12)
        lo, hi = wilson(hits, n, z=3.29)  # 99.9 %: a false alarm once in a thousand runs
        assert lo <= exact <= hi, (exact, hits / n)


def test_optimal_policy_attains_p_star() -> None:
    task = load_task(SPECS / "reach.toml")
    product = build_product(dataclasses.replace(task, horizon=5))
    sol = solve_product(product)
    assert sol.p_star == pytest.approx(0.954990, abs=1e-6)


@pytest.mark.parametrize(
    ("x", "n", "lo", "hi"),
    [
        (250, 500, 0.4563, 0.5437),
        (450, 500, 0.8706, 0.9233),
        (500, 500, 0.9924, 1.0),
        (0, 500, 0.0, 0.0076),
        (7, 10, 0.3968, 0.8922),
    ],
)
def test_wilson_vectors(x: int, n: int, lo: float, hi: float) -> None:
    got = wilson(x, n)
    assert got[0] == pytest.approx(lo, abs=5e-5) and got[1] == pytest.approx(hi, abs=5e-5)


def test_greedy_policy_breaks_ties_uniformly() -> None:
    q = np.zeros((20_000, 9))
    q[:, 3] = q[:, 5] = 1.0
    counts = np.bincount(greedy_policy(q, np.random.default_rng(0).random(TIE_POOL)), minlength=9)
    assert counts[3] + counts[5] == 20_000
    assert abs(counts[3] - counts[5]) < 600


@pytest.mark.parametrize("method", ["sparse", "symbolic", "lavaei"])
@pytest.mark.parametrize("name", ["recurrence", "sequential"])
def test_engines_are_bit_identical(name: str, method: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    a = train(task, method, 100, episodes=60, engine="python")
    b = train(task, method, 100, episodes=60, engine="numba")
    assert a.q is not None and b.q is not None
    assert np.array_equal(a.q, b.q)
    assert a.curve == b.curve
    assert a.steps == b.steps


def test_engines_are_bit_identical_with_time_in_state() -> None:
    task = load_task(SPECS / "recurrence.toml")
    task = dataclasses.replace(
        task, train=dataclasses.replace(task.train, time_in_state=True, terminate_on_reject=True)
    )
    a = train(task, "symbolic", 3, episodes=80, engine="python")
    b = train(task, "symbolic", 3, episodes=80, engine="numba")
    assert a.q is not None and b.q is not None
    assert np.array_equal(a.q, b.q)


def test_engines_are_bit_identical_with_bootstrapped_timeouts() -> None:
    task = load_task(SPECS / "sequential.toml")
    cfg = dataclasses.replace(
        task.train,
        time_in_state=False,
        timeout="bootstrap",
        discount=0.95,
        failure_potential="reject",
    )
    task = dataclasses.replace(task, train=cfg)
    a = train(task, "symbolic", 1, episodes=30, engine="python")
    b = train(task, "symbolic", 1, episodes=30, engine="numba")
    assert a.q is not None and b.q is not None
    assert np.array_equal(a.q, b.q)


def test_bootstrapped_timeout_needs_timeless_states() -> None:
    from sadsl.errors import TaskError
    from sadsl.rl.tasks.loading import parse_task

    text = (SPECS / "reach.toml").read_text().replace("[train]", '[train]\ntimeout = "bootstrap"')
    with pytest.raises(TaskError, match="needs time_in_state = false"):
        parse_task(text, "t.toml", base=SPECS)
    ok = text.replace("[train]", "[train]\ntime_in_state = false")
    assert parse_task(ok, "t.toml", base=SPECS).train.timeout == "bootstrap"


def test_same_seed_same_numbers_other_seed_other_numbers() -> None:
    task = load_task(SPECS / "reach.toml")
    a = train(task, "symbolic", 5, episodes=50)
    b = train(task, "symbolic", 5, episodes=50)
    c = train(task, "symbolic", 6, episodes=50)
    assert a.curve == b.curve
    assert a.q is not None and c.q is not None and not np.array_equal(a.q, c.q)


def test_checkpoint_schedule() -> None:
    assert checkpoints(25, 10) == [1, 11, 21, 25]
    assert checkpoints(21, 10) == [1, 11, 21]
    assert checkpoints(1, 5) == [1]


def test_reward_tables_follow_semantics_d42() -> None:
    task = load_task(SPECS / "sequential.toml")
    p = build_product(task)
    cfg = task.train
    rw = reward_tables(p, get_method("symbolic"), cfg)
    n = p.n_env_states
    g = grid_of(task)
    q = p.compiled.location_index

    def s(pos: tuple[int, int], loc: str) -> int:
        return q(loc) * n + g.cell(pos)

    assert rw.transition(s((10, 10), "q0"), s((11, 11), "q0"), False, False) == 2
    assert rw.transition(s((21, 21), "q0"), s((22, 22), "q1"), False, False) == 2
    assert rw.transition(s((21, 23), "q0"), s((22, 24), "q1"), False, False) == -1
    assert rw.transition(s((3, 22), "q2"), s((2, 23), "qF"), True, True) == 51
    sparse = reward_tables(p, get_method("sparse"), cfg)
    assert sparse.transition(s((3, 22), "q2"), s((2, 23), "qF"), True, True) == 50
    assert sparse.transition(s((10, 10), "q0"), s((11, 11), "q0"), False, False) == 0
    lav = reward_tables(p, get_method("lavaei"), cfg)
    assert lav.transition(s((21, 21), "q0"), s((22, 22), "q1"), False, False) == pytest.approx(
        1 / 6
    )
    assert lav.transition(s((3, 22), "q2"), s((2, 23), "qF"), True, True) == pytest.approx(
        50 + 2 / 3
    )


def test_reward_tables_follow_semantics_d42_bounded_reach() -> None:
    task = load_task(SPECS / "reach.toml")
    p = build_product(task)
    rw = reward_tables(p, get_method("symbolic"), task.train)
    n, g, loc = p.n_env_states, grid_of(task), p.compiled.location_index

    def s(pos: tuple[int, int], name: str) -> int:
        return loc(name) * n + g.cell(pos)

    # Counters are q0..q14 in BFS order; c_k is q_k.  The three SEMANTICS.md D4.2 rows:
    assert rw.transition(s((0, 0), "q1"), s((1, 1), "q2"), False, False) == 2
    assert rw.transition(s((3, 3), "q3"), s((4, 4), "qF"), True, True) == 14
    assert rw.transition(s((3, 3), "q14"), s((3, 2), "qR"), False, False) == -6


def test_exact_evaluation_with_time_in_the_state() -> None:
    """The default (t, s, q) path: exact = brute-force DP = sampled (within 99.9% Wilson)."""
    task = load_task(SPECS / "recurrence.toml")
    product = build_product(task)
    q = train(task, "symbolic", 0, episodes=1500).q
    assert q is not None and q.shape[0] == product.n_states * product.horizon
    tables = product_tables(product)
    rng = np.random.default_rng(3)
    pool = rng.random(TIE_POOL)
    chosen = greedy_policy(q, pool)  # the policy the pool picks (rollouts break ties so)
    exact = exact_acceptance(tables, policy_q(chosen, product.n_actions), None, True)
    policy = chosen.reshape(product.horizon, product.n_states)
    g = grid_of(task)

    @functools.cache
    def value(t: int, s: int) -> float:
        loc, cell = divmod(s, g.n_cells)
        if loc == product.accepting:
            return 1.0
        if t == product.horizon:
            return 0.0
        out = brute_outcomes(g.size, set(g.walls), g.slip, g.pos(cell), int(policy[t, s]))
        total = 0.0
        for nxt, pr in out.items():
            c2 = g.cell(nxt)
            total += pr * value(t + 1, int(product.delta[loc, c2]) * g.n_cells + c2)
        return total

    assert exact == pytest.approx(value(0, int(product.starts[0])), abs=1e-12)
    n = 20_000
    hits = sampled_acceptance(tables, q, pool, rng.random((n, product.horizon)), True)
    lo, hi = wilson(hits, n, z=3.29)
    assert lo <= exact <= hi


def test_kernel_inputs_schedules() -> None:
    task = load_task(SPECS / "reach.toml")
    p = build_product(task)
    k = kernel_inputs(p, reward_tables(p, get_method("sparse"), task.train), task.train, 500)
    assert k.eps_steps == 0.5 * 500 * 25
    assert k.lr_kind == 1 and k.lr_floor == 0.01 and k.eps_glie == 0 and not k.double
    assert make_engine("python", k, 0.0).q_table().shape == (p.n_states * p.horizon, 9)
    timeless = dataclasses.replace(task.train, time_in_state=False)
    k2 = kernel_inputs(p, reward_tables(p, get_method("sparse"), timeless), timeless, 500)
    assert make_engine("numba", k2, 1.0).q_table().shape == (p.n_states, 9)


def test_failure_potential_option() -> None:
    task = load_task(SPECS / "sequential.toml")
    p = build_product(task)
    s0 = int(p.starts[0])
    zero = reward_tables(p, get_method("symbolic"), task.train)
    rej = reward_tables(
        p, get_method("symbolic"), dataclasses.replace(task.train, failure_potential="reject")
    )
    assert zero.transition(s0, s0, False, True) == 84  # time-out: Phi(s) - 0
    assert rej.transition(s0, s0, False, True) == 84 - 104  # time-out: Phi(s) - Phi_rej
    lav = reward_tables(
        p, get_method("lavaei"), dataclasses.replace(task.train, failure_potential="reject")
    )
    assert lav.fail_potential == pytest.approx(0.5 * (4 - 3) / 3)  # -Phi_kappa(dead)


def test_symbolic_learns_the_sequential_task_for_every_seed() -> None:
    """Issue acceptance: exact acceptance >= 0.95 within the paper's budget, the first 5 seeds."""
    task = load_task(SPECS / "sequential.toml")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, eval_every=1000))
    for seed in task.train.seeds[:5]:
        r = train(task, "symbolic", seed)
        assert max(r.curve["exact_acceptance"]) >= 0.95, seed
        assert r.final_exact >= 0.95, seed
