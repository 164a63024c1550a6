"""The configurations of issue 23: ``paper`` (undiscounted, time-less, a truncated
time-out), ``authors`` (what the authors' public code runs, item by item) and overrides
that apply on top of a configuration."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from paths import SPECS

import sadsl
from sadsl import load_task
from sadsl.errors import TaskError
from sadsl.experiments.run import train
from sadsl.rl import build_product
from sadsl.rl.learners.qlearning import kernel_inputs, make_engine
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables
from sadsl.rl.tasks import EpsilonSchedule, LearningRate, TrainConfig
from sadsl.rl.tasks.loading import parse_task

TASKS = ("reach", "recurrence", "sequential", "branching")


@pytest.mark.parametrize("name", TASKS)
def test_bundled_tasks_have_the_three_configurations(name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    names = ["exact", "paper", "authors", "exact-counterfactual"]
    assert [c.name for c in task.configurations] == names
    assert task.configured("exact") is task
    cf = task.configured("exact-counterfactual").train  # exact + counterfactual (issue 26)
    assert dataclasses.replace(cf, counterfactual=False, name="exact") == task.train
    paper = task.configured("paper").train
    assert (paper.time_in_state, paper.timeout, paper.discount) == (False, "bootstrap", 1.0)
    assert (paper.acceptance, paper.ties, paper.update, paper.potential) == (
        "terminal", "random", "standard", "exact",
    )  # fmt: skip
    authors = task.configured("authors").train
    assert (authors.time_in_state, authors.timeout, authors.discount) == (False, "bootstrap", 1.0)
    assert (authors.q_init, authors.ties, authors.update) == (1.0, "first", "authors")
    assert (authors.acceptance, authors.potential, authors.reward_scale) == (
        "every_step", "authors", 1.0,
    )  # fmt: skip
    assert authors.epsilon == EpsilonSchedule(1.0, 0.05, 0.5, first_step=0.0)
    assert authors.eval_rollouts == 10 and dict(authors.constants)["kappa"] == 0.5
    # the authors' learning rates per map (SEMANTICS.md 7.3, P13)
    if name in ("reach", "recurrence"):
        assert authors.learning_rate == LearningRate("inverse", 1.0, 0.01, 0.8, offset=1)
    else:
        assert authors.learning_rate == LearningRate("constant", 0.25)
    for cfg in task.configurations:
        assert cfg.seeds == task.train.seeds and cfg.d_max == task.train.d_max


def test_the_paper_budget_of_sequential_sparse_and_lavaei() -> None:
    paper = load_task(SPECS / "sequential.toml").configured("paper").train
    assert [paper.episodes_of(m) for m in ("sparse", "symbolic", "lavaei")] == [
        50_000, 10_000, 50_000,
    ]  # fmt: skip
    # an explicit budget is every method's
    task = sadsl.load_task(SPECS / "sequential.toml", {"train.episodes": 30})
    assert task.configured("paper").train.episodes_of("sparse") == 30


# ---- the authors' learner, by hand ---------------------------------------------------------

CORRIDOR_SPEC = """spec corridor
var x : int [0, 3]
region G = x >= 2
automaton {
  initial q0
  accepting qF
  q0 -> qF on G
  q0 -> q0 on else
  qF -> qF on true
}
"""


def _corridor(train: TrainConfig) -> Any:
    """x in 0..3 from 0; action 0 moves right (clamped at 3), action 1 stays."""
    mdp = sadsl.finite_mdp(
        successors=[[[min(x + 1, 3)], [x]] for x in range(4)],
        probabilities=[[[1.0], [1.0]] for _ in range(4)],
        start=0,
        labels={"x": [0, 1, 2, 3]},
    )
    return sadsl.make_task(sadsl.parse(CORRIDOR_SPEC), mdp, 4, train=train)


AUTHORS = TrainConfig(
    episodes=1,
    d_max=5.0,
    q_init=1.0,
    time_in_state=False,
    timeout="bootstrap",
    ties="first",
    update="authors",
    acceptance="every_step",
    potential="authors",
    learning_rate=LearningRate("inverse", 1.0, 0.01, offset=1),
    epsilon=EpsilonSchedule(1.0, 0.05, 0.5, first_step=0.0),
)


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_one_authors_episode_by_hand(engine: str) -> None:
    """Every update of one greedy episode against the authors' rule, written out:
    ``Q[s][a] += alpha * (r + gamma * (max Q[s'] - Q[s][a]))`` (``sym_rl/qlearning.py``
    ``update``), alpha = max(0.01, 1 / (n + 1)) with n their step counter after the step
    (``bin/run_qlearning.py`` ``_LRSchedule``), r = base + (Phi(s, q) - Phi(s', q'))
    (``symbolic_potential.py``), base = d_max on every step into acceptance
    (``simple_product.py``), Phi the code's (d_max at q_F)."""
    task = _corridor(AUTHORS)
    product = build_product(task)
    cfg = task.train
    k = kernel_inputs(product, reward_tables(product, get_method("symbolic"), cfg), cfg, 1)
    learner = make_engine(engine, k, 1.0)
    rand = np.zeros((1, 4, 3))
    rand[0, :, 0] = 0.99  # never explore after the first step (epsilon < 0.99 there) ...
    rand[0, 0, 1] = 0.9  # ... and the first step would explore to action 1 (stay) if epsilon = 1
    steps, accepted = learner.train(rand, 0)
    assert (steps, accepted) == (4, 1)
    q = learner.q_table()
    n = product.n_env_states
    q0, qf = product.compiled.location_index("q0"), product.accepting
    d_max = 5.0
    phi = {(0, q0): 2.0, (1, q0): 1.0, (2, qf): d_max, (3, qf): d_max}  # the code's Phi
    expected = np.ones_like(q)
    trace = [((0, q0), (1, q0)), ((1, q0), (2, qf)), ((2, qf), (3, qf)), ((3, qf), (3, qf))]
    for step, (x, x2) in enumerate(trace):
        alpha = max(0.01, 1 / ((step + 1) + 1))
        base = d_max if x2[1] == qf else 0.0
        r = base + (phi[x] - phi[x2])
        row, row2 = x[1] * n + x[0], x2[1] * n + x2[0]
        expected[row, 0] += alpha * (r + 1.0 * (expected[row2].max() - expected[row, 0]))
    np.testing.assert_array_equal(q, expected)
    assert q[q0 * n + 0, 0] == 1.5 and q[qf * n + 2, 0] == 2.25  # the numbers by hand


def test_the_authors_first_step_is_greedy_and_ties_go_to_the_lowest_action() -> None:
    task = _corridor(dataclasses.replace(AUTHORS, epsilon=EpsilonSchedule(1.0, 0.05, 0.5)))
    product = build_product(task)
    k = kernel_inputs(
        product, reward_tables(product, get_method("symbolic"), task.train), task.train, 1
    )
    learner = make_engine("python", k, 1.0)
    rand = np.zeros((1, 4, 3))
    rand[0, :, 0] = 0.99
    rand[0, 0, 1] = 0.9
    learner.train(rand, 0)
    q = learner.q_table()
    # epsilon 1 at the first step: it explored "stay" (a zero update: r = 0, max Q' = Q),
    # then the tie at x = 0 went to action 0 one step later, with alpha = 1/3 (not 1/2)
    assert q[0, 1] == 1.0 and q[0, 0] == 1 + 1 / 3


def _one_episode(
    cfg: TrainConfig, rand: np.ndarray, engine: str = "python", budget: int | None = None
) -> Any:
    task = _corridor(cfg)
    product = build_product(task)
    k = kernel_inputs(
        product, reward_tables(product, get_method("symbolic"), cfg), cfg, budget or len(rand)
    )
    learner = make_engine(engine, k, float(cfg.q_init))  # type: ignore[arg-type]
    learner.train(rand, 0)
    return learner.q_table(), product


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_the_authors_update_form_by_hand_with_a_discount(engine: str) -> None:
    """With gamma != 1 their form r + gamma (max Q' - Q) is not standard Q-learning, and
    their shaping has no gamma: the same greedy episode as above, gamma = 0.5."""
    rand = np.zeros((1, 4, 3))
    rand[0, :, 0] = 0.99
    cfg = dataclasses.replace(AUTHORS, discount=0.5)
    q, product = _one_episode(cfg, rand, engine)
    n = product.n_env_states
    q0, qf = product.compiled.location_index("q0"), product.accepting
    phi = {(0, q0): 2.0, (1, q0): 1.0, (2, qf): 5.0, (3, qf): 5.0}
    expected = np.ones_like(q)
    trace = [((0, q0), (1, q0)), ((1, q0), (2, qf)), ((2, qf), (3, qf)), ((3, qf), (3, qf))]
    for step, (x, x2) in enumerate(trace):
        alpha = max(0.01, 1 / (step + 2))
        r = (5.0 if x2[1] == qf else 0.0) + (phi[x] - phi[x2])
        row, row2 = x[1] * n + x[0], x2[1] * n + x2[0]
        expected[row, 0] += alpha * (r + 0.5 * (expected[row2].max() - expected[row, 0]))
    np.testing.assert_array_equal(q, expected)
    standard = dataclasses.replace(cfg, update="standard")
    assert not np.array_equal(_one_episode(standard, rand, engine)[0], q)


def test_epsilon_at_step_k_comes_from_k_steps() -> None:
    """A budget of two episodes of 4 steps: epsilon(k) = 1 - 0.95 k / 4 after the greedy
    first step; the first episode.
    At step 1 (epsilon 0.7625) a draw of 0.7 explores ("stay"), so the move right from
    x = 1 is learnt one step later, with alpha = 1/4 instead of 1/3."""
    rand = np.zeros((1, 4, 3))
    rand[:, :, 0] = 0.99
    rand[0, 1, 0], rand[0, 1, 1] = 0.7, 0.9  # epsilon(2) = 0.525 would not explore
    q, product = _one_episode(AUTHORS, rand, budget=2)
    q0 = product.compiled.location_index("q0")
    assert q[q0 * product.n_env_states + 1, 0] == 1.25


def test_partial_ties_go_to_the_lowest_action_in_training_and_evaluation() -> None:
    """Three actions (0 left, 1 stay, 2 right): after the first step the start row is
    [0.5, 1, 1]; the tie between stay and right goes to stay (the lowest index), in
    training and in the evaluation of the greedy policy; broken at random, right is taken."""
    spec = sadsl.parse(CORRIDOR_SPEC)
    mdp = sadsl.finite_mdp(
        successors=[[[max(x - 1, 0)], [x], [min(x + 1, 3)]] for x in range(4)],
        probabilities=[[[1.0], [1.0], [1.0]] for _ in range(4)],
        start=1,
        labels={"x": [0, 1, 2, 3]},
    )
    from sadsl.rl.learners.qlearning import QLearner

    def run(ties: str) -> tuple[np.ndarray, float]:
        cfg = dataclasses.replace(AUTHORS, ties=ties)
        task = sadsl.make_task(spec, mdp, 4, train=cfg)
        product = build_product(task)
        learner = QLearner(
            product, reward_tables(product, get_method("symbolic"), cfg), cfg, 1, "python"
        )
        rand = np.zeros((1, 4, 3))
        rand[0, :, 0] = 0.99
        rand[0, :, 1] = 0.9  # the last of the tied actions, when ties are random
        learner.train(rand, 0, None)
        learner.checkpoint(np.full(4096, 0.9))
        return learner.learner.q_table(), learner.exact()

    q, exact = run("first")
    assert q[1].tolist() == [0.5, 1.0, 1.0]  # x = 1: left was tried first (all tied)
    assert (q[2:4] == 1.0).all() and exact == 0.0  # then "stay" for ever: never accepts
    q_random, exact_random = run("random")
    assert q_random[1, 2] != 1.0 and exact_random > 0  # a random tie went right at once


def test_authors_on_reach_accepting_values_grow_past_d_max() -> None:
    """Acceptance pays d_max on every step and bootstraps: the accepting rows' values grow
    without bound (SEMANTICS.md 5.6); untouched rows keep Q0 = 1."""
    task = load_task(SPECS / "reach.toml").configured("authors")
    record = train(task, "symbolic", 0)
    assert record.q is not None
    product = build_product(task)
    n, acc = product.n_env_states, product.accepting
    accepting = record.q[acc * n : (acc + 1) * n]
    assert accepting.max() > task.train.d_max
    untouched = (record.q == 1.0).all(axis=1)
    assert 0 < untouched.sum() < len(record.q)  # unvisited rows keep Q0 = 1, the others moved
    assert record.final_exact > 0.9


@pytest.mark.parametrize("engine", ["numba", "python"])
def test_authors_engines_agree(engine: str) -> None:
    task = load_task(SPECS / "recurrence.toml").configured("authors")
    a = train(task, "symbolic", 100, episodes=40, engine="numba")
    b = train(task, "symbolic", 100, episodes=40, engine=engine)
    assert a.q is not None and b.q is not None
    np.testing.assert_array_equal(a.q, b.q)
    assert a.curve == b.curve


def test_the_authors_potential_is_d_max_in_the_sinks() -> None:
    """SEMANTICS.md D3.6 / D4.2: Phi_code(.,qF) = Phi_code(.,qR) = d_max = 12 on map01,
    Phi(s, c_k) = vpd(s, A) as in the paper; the D4.2 'authors' rewards follow."""
    task = load_task(SPECS / "reach.toml").configured("authors")
    product = build_product(task)
    tables = reward_tables(product, get_method("symbolic"), task.train)
    n = product.n_env_states
    pot = tables.potential.reshape(-1, n)
    assert (pot[product.accepting] == 12).all() and (pot[product.rejecting] == 12).all()
    live = [
        q for q in range(product.n_locations) if q not in (product.accepting, product.rejecting)
    ]
    np.testing.assert_array_equal(pot[live], product.phi[live])
    c = product.compiled
    cell = 3 * 6 + 3  # (3, 3)
    enter = 12 + (pot[c.location_index("q3"), cell] - pot[product.accepting, 4 * 6 + 4])
    assert enter == 2  # D4.2: map01 ((3,3),c3) -> ((4,4),qF), "R^ authors" = 2


# ---- overrides on top of a configuration ---------------------------------------------------


def test_set_applies_on_top_of_a_configuration(tmp_path: Path) -> None:
    plain = load_task(SPECS / "reach.toml").configured("paper")
    task = sadsl.load_task(SPECS / "reach.toml", {"train.discount": 0.5}).configured("paper")
    assert task.train.discount == 0.5 and plain.train.discount == 1.0
    a = train(plain, "symbolic", 0, episodes=30)
    b = train(task, "symbolic", 0, episodes=30)
    assert a.q is not None and b.q is not None and not np.array_equal(a.q, b.q)
    assert b.summary()["protocol"]["discount"] == 0.5
    assert b.summary()["overrides"] == {"train.discount": 0.5}


def test_cli_set_over_configuration_records_the_effective_values(tmp_path: Path) -> None:
    from sadsl.cli import main

    out = tmp_path / "runs"
    args = ["train", str(SPECS / "reach.toml"), "--configuration", "authors", "--quiet"]
    assert main([*args, "--episodes", "20", "--set", "train.q_init=0.0", "--out", str(out)]) == 0
    record = json.loads((out / "reach__symbolic__0__authors" / "run.json").read_text())
    protocol = record["protocol"]
    assert protocol["q_init"] == 0.0 and protocol["episodes"] == 20
    assert protocol["configuration"] == "authors" and protocol["update"] == "authors"
    assert record["episodes"] == 20
    q = np.load(out / "reach__symbolic__0__authors" / "q.npy")
    assert not (q == 1.0).all(axis=1).any()  # no row kept the configuration's Q0 = 1


def test_an_override_a_configuration_cannot_take_refuses_only_that_configuration() -> None:
    """--set train.learner="double" is for [train]: the authors' Q-learning is refused
    (left out, and raised when chosen), the other configurations take it."""
    task = sadsl.load_task(SPECS / "reach.toml", {"train.learner": "double"})
    assert task.train.learner == "double"
    names = [c.name for c in task.configurations]
    assert "authors" not in names and {"exact", "paper"} <= set(names)
    assert task.configured("paper").train.learner == "double"
    with pytest.raises(TaskError, match='cannot go with learner = "double"'):
        task.configured("authors")


def test_a_bad_override_of_a_configuration_key_is_reported_once() -> None:
    with pytest.raises(TaskError) as info:
        sadsl.load_task(SPECS / "reach.toml", {"train.ties": "lowest"})
    assert len(info.value.diagnostics) == 1
    assert 'must be "random" or "first"' in str(info.value)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('update = "authors"', "needs time_in_state = false"),
        ('acceptance = "every_step"', 'needs timeout = "bootstrap"'),
        ('potential = "mine"', 'must be "exact" or "authors"'),
        ("method_episodes = { greedy = 3 }", "not one of the task's methods"),
        ("method_episodes = { sparse = 0 }", "method_episodes"),
        ('learning_rate = { schedule = "inverse", offset = -1 }', "offset"),
        ("epsilon = { start = 1.0, first_step = 2.0 }", "epsilon"),
    ],
)
def test_task_file_rejects_bad_configuration_keys(extra: str, message: str) -> None:
    text = (SPECS / "reach.toml").read_text()
    text = text.replace("[configurations.paper]", extra + "\n[configurations.paper]", 1)
    with pytest.raises(TaskError, match=message.replace("(", r"\(")):
        parse_task(text, "t.toml", base=SPECS)


def test_taumdp_refuses_the_authors_options() -> None:
    from sadsl.errors import NotApplicableError

    task = load_task(SPECS / "reach.toml").configured("authors")
    with pytest.raises(NotApplicableError, match='update = "authors"'):
        train(task, "taumdp", 0, episodes=3)
