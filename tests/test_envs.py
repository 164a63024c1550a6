"""Finite MDPs: the record and its checks, users' own tables, the Gymnasium toy-text models
(p* against value iteration written here straight from Gymnasium's ``P``), environment
termination in the product, training on FrozenLake, and bad environment inputs."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.errors import TaskError
from sadsl.experiments.analysis.statistics import wilson
from sadsl.experiments.run import train
from sadsl.rl import build_product, solve_product
from sadsl.rl.envs import MDPError
from sadsl.rl.learners import (
    TIE_POOL,
    exact_acceptance,
    greedy_policy,
    policy_q,
    product_tables,
    sampled_acceptance,
)
from sadsl.rl.tasks.loading import parse_task

SPECS = ROOT / "specs"
TOY_TASKS = ["frozenlake", "taxi", "cliffwalking"]


# -- 1. the record ---------------------------------------------------------------------------


def line_mdp(**overrides: Any) -> sadsl.FiniteMDP:
    """SEMANTICS.md 5.4 (CE1) as a finite MDP: x in [-8, 3] from 0; "safe" goes to 2, "risky"
    to 3 or -8 with probability 1/2 each; every other state is absorbing."""
    xs = list(range(-8, 4))
    at = {x: i for i, x in enumerate(xs)}
    succ = [[[i, i], [i, i]] for i in range(len(xs))]
    prob = [[[1.0, 0.0], [1.0, 0.0]] for _ in xs]
    succ[at[0]] = [[at[2], at[2]], [at[3], at[-8]]]
    prob[at[0]] = [[1.0, 0.0], [0.5, 0.5]]
    args: dict[str, Any] = {
        "successors": succ,
        "probabilities": prob,
        "start": at[0],
        "labels": {"x": xs},
        "action_names": ["safe", "risky"],
        "name": "CE1",
    }
    args.update(overrides)
    return sadsl.finite_mdp(**args)


CE1_SPEC = """
spec ce1
var x : int [-8, 3]
automaton {
  initial q0
  accepting qF
  q0 -> qF on x >= 3
  q0 -> q0 on else
  qF -> qF on true
}
"""


def test_a_users_mdp_is_a_task_and_solves_exactly() -> None:
    """CE1 (SEMANTICS.md 5.4): p* = 0.5 by the risky action, within one step."""
    mdp = line_mdp()
    assert (mdp.n_states, mdp.n_actions, mdp.n_outcomes) == (12, 2, 2)
    assert mdp.label_kinds == ("int",) and mdp.valuation(0) == {"x": -8}
    task = sadsl.make_task(sadsl.parse(CE1_SPEC), mdp, horizon=1)
    sol = sadsl.solve(task)
    assert sol.p_star == 0.5 and sol.first_action_names == ("risky",)
    record = train(task, "symbolic", 0, episodes=200)
    assert 0 <= record.final_exact <= 0.5


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"successors": [[[0]]]}, "must both be non-empty S x A x K tables"),
        ({"start": 99}, "start state 99 is not a state"),
        ({"start": [0.5] * 12}, "start distribution must be finite"),
        ({"labels": {"x": [0, 1]}}, "label 'x' needs one value per state"),
        ({"labels": {"x": [float("nan")] * 12}}, "not a finite number"),
        ({"labels": {"2x": list(range(12))}}, "is not an identifier"),
        ({"action_names": ["a", "a"]}, "2 distinct names"),
        ({"terminal": [True]}, "terminal must be 12 booleans"),
    ],
)
def test_malformed_tables_are_refused(change: dict[str, Any], message: str) -> None:
    with pytest.raises(MDPError, match=message) as info:
        line_mdp(**change)
    assert all(d.code == "T016" for d in info.value.diagnostics)


def test_probabilities_and_successors_are_checked() -> None:
    mdp = line_mdp()
    bad = mdp.probabilities.copy()
    bad[3, 1, 0] = 0.7
    with pytest.raises(MDPError, match=r"state 3, action 1 sum to 0.7"):
        line_mdp(probabilities=bad)
    nan = mdp.probabilities.copy()
    nan[1, 0, 0] = np.nan
    with pytest.raises(MDPError, match=r"probabilities\[1\]\[0\]\[0\] = nan"):
        line_mdp(probabilities=nan)
    far = mdp.successors.copy()
    far[2, 1, 1] = 12
    with pytest.raises(MDPError, match=r"successors\[2\]\[1\]\[1\] = 12 is not a state"):
        line_mdp(successors=far)


def test_a_label_outside_the_domain_or_missing_is_a_task_error() -> None:
    narrow = sadsl.parse(CE1_SPEC.replace("[-8, 3]", "[-5, 3]"))
    with pytest.raises(TaskError, match=r"takes values -8..3, outside the spec's domain") as info:
        sadsl.make_task(narrow, line_mdp(), horizon=1)
    assert info.value.diagnostics[0].code == "T010"
    other = sadsl.parse(CE1_SPEC.replace("var x", "var y").replace("x >= 3", "y >= 3"))
    with pytest.raises(TaskError, match="not a label of the environment 'CE1'") as info:
        sadsl.make_task(other, line_mdp(), horizon=1)
    assert "offers x" in str(info.value)


def test_padded_outcomes_are_never_sampled() -> None:
    """Cumulative rows end in 1.0 at the last possible outcome: u close to 1 never picks a
    probability-0 pad, even when the probabilities do not sum to 1.0 exactly in floats."""
    third = 1 / 3
    mdp = sadsl.finite_mdp(
        successors=[[[1, 2, 0, 0]], [[1, 1, 1, 1]], [[2, 2, 2, 2]]],
        probabilities=[[[third, third, third, 0.0]], [[1, 0, 0, 0]], [[1, 0, 0, 0]]],
        start=0,
        labels={"x": [0, 1, 2]},
    )
    assert mdp.cumulative[0, 0].tolist()[2:] == [1.0, 1.0]
    assert mdp.reachable.tolist() == [True, True, True]


# -- 2. environment termination in the product ------------------------------------------------

TRAP_SPEC = """
spec trap
var x : int [0, 3]
automaton {
  initial q0
  accepting qF
  q0 -> qF on x == 3
  q0 -> q0 on else
  qF -> qF on true
}
"""


def trap_mdp() -> sadsl.FiniteMDP:
    """0 -(go)-> 1 -(go)-> 3 (goal, terminal); 1 -(dive)-> 2 (a terminal trap); 2 and 3
    would lead on to 3 if the episode went on (it must not: they are terminal)."""
    return sadsl.finite_mdp(
        successors=[[[1], [1]], [[3], [2]], [[3], [3]], [[3], [3]]],
        probabilities=[[[1.0], [1.0]]] * 4,
        start=0,
        terminal=[False, False, True, True],
        labels={"x": [0, 1, 2, 3]},
        action_names=["go", "dive"],
    )


def test_entering_a_terminal_state_ends_the_episode() -> None:
    task = sadsl.make_task(sadsl.parse(TRAP_SPEC), trap_mdp(), horizon=5)
    product = build_product(task)
    assert sadsl.solve(task).p_star == 1.0
    tables = product_tables(product)
    pool = np.zeros(TIE_POOL)
    dive = np.zeros(product.n_states, dtype=np.int64)
    dive[product.state(1, product.compiled.initial)] = 1
    # diving ends the episode in the trap: the goal that state 2 leads to is never reached
    assert exact_acceptance(tables, policy_q(dive, 2), pool) == 0.0
    assert sampled_acceptance(tables, policy_q(dive, 2), pool, np.full((5, 5), 0.5)) == 0
    go = np.zeros(product.n_states, dtype=np.int64)
    assert exact_acceptance(tables, policy_q(go, 2), pool) == 1.0
    for engine in ("python", "numba"):
        r = train(task, "symbolic", 0, episodes=40, engine=engine)
        assert r.final_exact in (0.0, 1.0) and r.steps <= 40 * 2


# -- 3. Gymnasium toy-text models against Gymnasium's own P -------------------------------------

gym = pytest.importorskip("gymnasium")


def gym_model(task: sadsl.rl.Task) -> Any:
    return gym.make(task.env["id"], **task.env.get("kwargs", {})).unwrapped


def decode(env: Any, s: int) -> dict[str, int]:
    """The labels of a state, written from each environment's own documentation."""
    name = type(env).__name__
    if name == "TaxiEnv":
        row, col, passenger, destination = env.decode(s)
        return {
            "taxi_row": row,
            "taxi_col": col,
            "passenger": passenger,
            "destination": destination,
        }
    ncol = env.ncol if hasattr(env, "ncol") else env.shape[1]
    return {"row": s // ncol, "col": s % ncol}


def value_iteration_from_p(task: sadsl.rl.Task) -> float:
    """p* by backward induction straight over Gymnasium's P, with its per-transition
    ``terminated`` flags and start distribution, reading the spec with CompiledSpec.step."""
    env = gym_model(task)
    c = task.compiled
    n_s, n_a, n_q = env.observation_space.n, env.action_space.n, c.n_locations
    names = c.variables
    delta = np.array(
        [[c.step(q, {k: decode(env, s)[k] for k in names}) for s in range(n_s)] for q in range(n_q)]
    )
    k = max(len(env.P[s][a]) for s in range(n_s) for a in range(n_a))
    p = np.zeros((n_s, n_a, k))
    s2 = np.zeros((n_s, n_a, k), dtype=np.int64)
    ends = np.zeros((n_s, n_a, k), dtype=bool)
    for s in range(n_s):
        for a in range(n_a):
            for j, (pr, nxt, _r, term) in enumerate(env.P[s][a]):
                p[s, a, j], s2[s, a, j], ends[s, a, j] = pr, nxt, term
    acc = np.arange(n_q) == c.accepting
    v = np.zeros((n_q, n_s))
    for _ in range(task.horizon):
        q2 = delta[:, s2]  # [q, s, a, k]
        cont = np.where(ends[None], 0.0, v[q2, s2[None]])
        step = np.where(acc[q2], 1.0, cont)
        v = np.where(acc[:, None], 1.0, (p[None] * step).sum(axis=3).max(axis=2))
    if hasattr(env, "initial_state_distrib"):
        start = np.asarray(env.initial_state_distrib, dtype=float)
    else:
        start = np.zeros(n_s)
        start[int(gym.make(task.env["id"], **task.env.get("kwargs", {})).reset(seed=0)[0])] = 1
    q0 = delta[c.initial]
    return float(sum(start[s] * v[q0[s], s] for s in range(n_s) if start[s] > 0))


@pytest.mark.parametrize("name", TOY_TASKS)
def test_p_star_equals_value_iteration_over_gymnasiums_table(name: str) -> None:
    task = sadsl.load_task(name)
    for horizon in (task.horizon, 12):
        t = dataclasses.replace(task, horizon=horizon)
        assert solve_product(build_product(t)).p_star == pytest.approx(
            value_iteration_from_p(t), abs=1e-9
        )


def test_the_models_labels_and_starts() -> None:
    lake = sadsl.load_task("frozenlake").mdp
    assert (lake.n_states, lake.n_actions, lake.n_outcomes) == (64, 4, 3)
    assert lake.label_names == ("state", "row", "col")
    assert lake.action_names == ("LEFT", "DOWN", "RIGHT", "UP")
    holes_and_goal = [s for s in range(64) if lake.terminal[s]]
    env = gym.make("FrozenLake-v1", map_name="8x8").unwrapped
    assert holes_and_goal == [s for s in range(64) if env.desc.flat[s] in (b"H", b"G")]
    taxi = sadsl.load_task("taxi").mdp
    assert taxi.start_states.size == 300 and abs(taxi.start.sum() - 1) < 1e-12
    assert taxi.label_names == ("state", "taxi_row", "taxi_col", "passenger", "destination")
    cliff = sadsl.load_task("cliffwalking").mdp
    assert cliff.start_states.tolist() == [36] and cliff.terminal[47]


@pytest.mark.parametrize("name", TOY_TASKS)
def test_exact_evaluation_agrees_with_sampled_rollouts(name: str) -> None:
    product = build_product(sadsl.load_task(name))
    tables = product_tables(product)
    rng = np.random.default_rng(11)
    q = rng.integers(0, 3, (product.n_states * product.horizon, product.n_actions)).astype(float)
    pool = rng.random(TIE_POOL)
    chosen = policy_q(greedy_policy(q, pool), product.n_actions)  # the rollouts' policy
    exact = exact_acceptance(tables, chosen, None, True)
    n = 20_000
    hits = sampled_acceptance(
        tables, q, pool, rng.random((n, product.horizon)), True, rng.random(n)
    )
    lo, hi = wilson(hits, n, z=3.29)  # 99.9 %
    assert lo <= exact <= hi, (exact, hits / n)


@pytest.mark.parametrize("name", ["frozenlake", "taxi"])
def test_engines_are_bit_identical_on_gymnasium_models(name: str) -> None:
    task = sadsl.load_task(name)
    a = train(task, "symbolic", 7, episodes=40, engine="python")
    b = train(task, "symbolic", 7, episodes=40, engine="numba")
    assert a.q is not None and b.q is not None and np.array_equal(a.q, b.q)
    assert a.curve == b.curve


def test_frozenlake_trains_through_the_cli_and_never_beats_p_star(tmp_path: Path) -> None:
    p_star = sadsl.solve("frozenlake").p_star
    for method in ("symbolic", "sparse", "lavaei"):
        out = tmp_path / "runs"
        args = ["train", "frozenlake", "--method", method, "--episodes", "3000", "--quiet"]
        assert main([*args, "--out", str(out)]) == 0
        curve = (out / f"frozenlake__{method}__0" / "curve.csv").read_text().splitlines()[1:]
        exact = [float(line.split(",")[-1]) for line in curve]
        assert max(exact) <= p_star + 1e-12
        assert max(exact) > 0.1, method  # it learns something within 3,000 episodes
    sweep = tmp_path / "sweep"
    args = ["experiment", "frozenlake", "--seeds", "0,1", "--quick", "--no-plots"]
    assert main([*args, "--out", str(sweep), "--jobs", "1"]) == 0
    pooled = (sweep / "pooled.csv").read_text().splitlines()
    assert {line.split(",")[1] for line in pooled[1:]} == {"symbolic", "sparse", "lavaei"}


# -- 4. bad environment inputs -------------------------------------------------------------------

LAKE_TASK = """
[task]
spec = "frozenlake.sa"
[env]
type = "gymnasium"
id = "FrozenLake-v1"
kwargs = { map_name = "8x8" }
horizon = 100
"""


def task_errors(text: str, base: Path = SPECS) -> list[tuple[str, int, str]]:
    with pytest.raises(TaskError) as info:
        parse_task(text, "bad.toml", base=base)
    return [
        (d.code, d.span.line if d.span else 0, d.message + " / " + (d.hint or ""))
        for d in info.value.diagnostics
    ]


@pytest.mark.parametrize(
    ("old", "new", "code", "line", "fragment"),
    [
        ('"FrozenLake-v1"', '"FrozenLake-v9"', "T017", 6, "did you mean 'FrozenLake-v1'"),
        (
            '"FrozenLake-v1"\nkwargs = { map_name = "8x8" }',
            '"CartPole-v1"',
            "T018",
            6,
            "no transition table",
        ),
        ('map_name = "8x8"', 'map_name = "9x9"', "T017", 7, "rejected its keyword arguments"),
        ('id = "FrozenLake-v1"', "id = 3", "T004", 6, "must be a Gymnasium id"),
        ('id = "FrozenLake-v1"\n', "", "T003", 4, "missing key 'id'"),
        ('type = "gymnasium"', 'type = "gymnasiun"', "T013", 5, "did you mean 'gymnasium'"),
        ("horizon = 100", "horizon = 100\nslip = 0.1", "T002", 9, "known keys"),
    ],
)
def test_bad_gymnasium_envs(old: str, new: str, code: str, line: int, fragment: str) -> None:
    assert old in LAKE_TASK
    found = task_errors(LAKE_TASK.replace(old, new))
    assert any(c == code and ln == line and fragment in m for c, ln, m in found), found


def test_labels_the_spec_needs_must_be_offered_and_fit(tmp_path: Path) -> None:
    spec = (SPECS / "frozenlake.sa").read_text()
    (tmp_path / "x.sa").write_text(spec.replace("row", "x"))
    found = task_errors(LAKE_TASK.replace("frozenlake.sa", "x.sa"), tmp_path)
    assert any(c == "T008" and "offers state, row, col" in m for c, _l, m in found), found
    (tmp_path / "narrow.sa").write_text(
        spec.replace("var row : int [0, 7]", "var row : int [0, 8]").replace(
            "var col : int [0, 7]", "var col : int [1, 7]"
        )
    )
    found = task_errors(LAKE_TASK.replace("frozenlake.sa", "narrow.sa"), tmp_path)
    assert any(c == "T010" and "label col takes values 0..7" in m for c, _l, m in found), found


def test_a_missing_gymnasium_is_a_positioned_error() -> None:
    """Without gymnasium the task file says which extra to install; no traceback."""
    code = textwrap.dedent(
        """
        import sys
        sys.modules["gymnasium"] = None  # as if it were not installed
        from sadsl.cli import main
        sys.exit(main(["solve", "frozenlake"]))
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 1, run.stderr
    assert "frozenlake.toml:8:1: error: [env] type: the 'gymnasium' environment type" in run.stderr
    assert "pip install 'sadsl[gym]'" in run.stderr and "Traceback" not in run.stderr


def test_termination_that_depends_on_the_transition_is_refused() -> None:
    from sadsl.rl.envs.toytext import from_transition_table

    table = {
        0: {0: [(1.0, 1, 0, True)], 1: [(1.0, 1, 0, False)]},
        1: {0: [(1.0, 1, 0, True)], 1: [(1.0, 1, 0, True)]},
    }
    with pytest.raises(MDPError, match="termination depends on the transition") as info:
        from_transition_table(table, 2, 2, start=0)
    assert info.value.diagnostics[0].code == "T018"
