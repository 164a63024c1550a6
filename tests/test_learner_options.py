"""The learner options of issue 14 (Double Q-learning, per-pair step sizes, GLIE
exploration, ``time_in_state = "auto"``) against a plain NumPy oracle written from their
definitions, and both engines against each other."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from paths import SPECS

from sadsl import load_task
from sadsl.errors import NotApplicableError, TaskError
from sadsl.experiments.run import train
from sadsl.rl import build_product
from sadsl.rl.learners.factory import make_learner
from sadsl.rl.learners.qlearning import KernelInputs, kernel_inputs, make_engine
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables
from sadsl.rl.tasks import EpsilonSchedule, LearningRate, TrainConfig
from sadsl.rl.tasks.loading import parse_task

OPTIONS: dict[str, dict[str, Any]] = {
    "double": {"learner": "double"},
    "visits": {"learning_rate": LearningRate("visits", 1.0, 0.0, 0.7)},
    "visits-floor": {"learning_rate": LearningRate("visits", 1.0, 0.3, 1.0)},
    "glie": {"epsilon": EpsilonSchedule(1.0, 0.0, 0.0, "glie", 3.0)},
    "all": {
        "learner": "double",
        "learning_rate": LearningRate("visits", 1.0, 0.0, 0.8),
        "epsilon": EpsilonSchedule(1.0, 0.0, 0.0, "glie", 2.0),
    },
}


def oracle(k: KernelInputs, q_init: float, rand: np.ndarray, step0: int) -> dict[str, Any]:
    """Tabular (Double) Q-learning written from its definition with NumPy rows: actions
    by epsilon-greedy with ties broken by the step's second uniform among the sorted
    maximisers, the outcome by inverse CDF, the targets of SEMANTICS.md 5.3.  Single
    start state only."""
    t = k.tables
    assert len(t.starts) == 1
    n_rows = k.n_q_states
    A, K, H = t.n_actions, t.n_outcomes, t.horizon
    qa = np.full((n_rows, A), q_init)
    qb = np.full((n_rows, A), q_init)
    visits = np.zeros((n_rows, A), dtype=np.int64)
    seen = np.zeros(n_rows, dtype=np.int64)
    step = step0

    def acting(row: int) -> np.ndarray:
        return qa[row] + qb[row] if k.double else qa[row]

    for e in range(rand.shape[0]):
        s = int(t.starts[0])
        for h in range(H):
            u = rand[e, h]
            row = s * H + h if k.time_in_state else s
            if k.eps_glie > 0:
                seen[row] += 1
                eps = k.eps_glie / seen[row]
            elif step >= k.eps_steps:
                eps = k.eps_end
            else:
                eps = k.eps_start + (k.eps_end - k.eps_start) * step / k.eps_steps
            q = acting(row)
            best = np.flatnonzero(q == q.max())
            if u[0] < eps or len(best) == A:
                a = min(int(u[1] * A), A - 1)
            else:
                a = int(best[min(int(u[1] * len(best)), len(best) - 1)])
            cum = t.cum[(s * A + a) * K : (s * A + a + 1) * K]
            s2 = int(t.next_state[(s * A + a) * K + int(np.searchsorted(cum, u[2], "right"))])
            end = int(k.end[s2])
            pot, timeout = k.potential[s], h == H - 1 and not k.bootstrap_timeout
            if end == 1:
                target = k.d_max + k.scale * (pot - k.gamma * k.accept_potential)
            elif end == 2 or timeout:
                target = k.scale * (pot - k.gamma * k.fail_potential)
                end = 2
            else:
                row2 = s2 * H + h + 1 if k.time_in_state else s2
                if k.double:
                    own, other = (qa, qb) if u[3] < 0.5 else (qb, qa)
                    nxt = other[row2, int(np.argmax(own[row2]))]
                else:
                    nxt = qa[row2].max()
                target = k.scale * (pot - k.gamma * k.potential[s2]) + k.gamma * nxt
            if k.lr_kind == 0:
                lr = k.lr_value
            elif k.lr_kind == 1:
                lr = max(k.lr_floor, 1.0 / (step + 1))
            else:
                visits[row, a] += 1
                lr = max(k.lr_floor, float(visits[row, a]) ** -k.lr_omega)
            table = qa if not k.double or u[3] < 0.5 else qb
            table[row, a] += lr * (target - table[row, a])
            step += 1
            if end:
                break
            s = s2
    return {"q": qa + qb if k.double else qa, "qa": qa, "qb": qb, "visits": visits, "seen": seen}


def _inputs(name: str, method: str, **changes: Any) -> tuple[KernelInputs, TrainConfig]:
    task = load_task(SPECS / f"{name}.toml")
    cfg = dataclasses.replace(task.train, **changes)
    product = build_product(task)
    return kernel_inputs(product, reward_tables(product, get_method(method), cfg), cfg, 40), cfg


@pytest.mark.parametrize("option", sorted(OPTIONS))
@pytest.mark.parametrize(
    ("name", "method", "tis"),
    [("reach", "symbolic", True), ("sequential", "lavaei", False), ("branching", "sparse", True)],
)
def test_kernel_matches_the_oracle(option: str, name: str, method: str, tis: bool) -> None:
    k, cfg = _inputs(name, method, time_in_state=tis, **OPTIONS[option])
    rand = np.random.default_rng(7).random((40, k.tables.horizon, k.n_uniforms))
    want = oracle(k, cfg.q_init, rand, 0)
    for engine in ("python", "numba"):
        eng = make_engine(engine, k, cfg.q_init)
        steps, _ = eng.train(rand[:25], 0)
        eng.train(rand[25:], steps)  # a second block: the options' tables persist
        got = np.asarray(eng.caches()[0], dtype=np.float64).reshape(-1, k.n_actions)
        np.testing.assert_array_equal(got, want["q"])
        qa, qb, visits, seen = (np.asarray(x) for x in eng.options)  # type: ignore[attr-defined]
        if k.double:
            np.testing.assert_array_equal(qa.reshape(want["qa"].shape), want["qa"])
            np.testing.assert_array_equal(qb.reshape(want["qb"].shape), want["qb"])
        if k.lr_kind == 2:
            np.testing.assert_array_equal(visits.reshape(want["visits"].shape), want["visits"])
        if k.eps_glie > 0:
            np.testing.assert_array_equal(seen, want["seen"])


def test_published_double_table_is_the_mean_of_the_two() -> None:
    task = load_task(SPECS / "reach.toml")
    cfg = dataclasses.replace(task.train, learner="double")
    r = train(dataclasses.replace(task, train=cfg), "symbolic", 0, episodes=30)
    k, _ = _inputs("reach", "symbolic", learner="double")
    assert r.q is not None
    assert np.isfinite(r.q).all()
    # a fresh double learner publishes q_init (the mean of two tables at q_init), not 2 q_init
    eng = make_engine("numba", k, 0.25)
    assert np.all(eng.q_table() == 0.25)


@pytest.mark.parametrize("option", sorted(OPTIONS))
@pytest.mark.parametrize("name", ["recurrence", "sequential"])
def test_engines_are_bit_identical_with_options(option: str, name: str) -> None:
    task = load_task(SPECS / f"{name}.toml")
    task = dataclasses.replace(task, train=dataclasses.replace(task.train, **OPTIONS[option]))
    a = train(task, "symbolic", 5, episodes=40, engine="python")
    b = train(task, "symbolic", 5, episodes=40, engine="numba")
    assert a.q is not None and b.q is not None
    assert np.array_equal(a.q, b.q)
    assert a.curve == b.curve and a.steps == b.steps


def test_options_change_the_run() -> None:
    """Each option is read: the same seed gives a different table with it."""
    task = load_task(SPECS / "sequential.toml")
    base = train(task, "symbolic", 1, episodes=30)
    assert base.q is not None
    for option in OPTIONS:
        t = dataclasses.replace(task, train=dataclasses.replace(task.train, **OPTIONS[option]))
        r = train(t, "symbolic", 1, episodes=30)
        assert r.q is not None and not np.array_equal(r.q, base.q), option


def test_visits_with_floor_one_is_the_constant_rate_one() -> None:
    task = load_task(SPECS / "sequential.toml")
    runs = [
        train(
            dataclasses.replace(task, train=dataclasses.replace(task.train, learning_rate=lr)),
            "lavaei",
            2,
            episodes=25,
        )
        for lr in (LearningRate("visits", 1.0, 1.0, 0.6), LearningRate("constant", 1.0))
    ]
    assert runs[0].q is not None and runs[1].q is not None
    assert np.array_equal(runs[0].q, runs[1].q)


# ---- time_in_state = "auto" -------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "longest", "timed"),
    [("reach", 14, False), ("recurrence", 15, False), ("sequential", None, True),
     ("branching", None, True)],
)  # fmt: skip
def test_auto_time_in_state(name: str, longest: int | None, timed: bool) -> None:
    task = load_task(SPECS / f"{name}.toml")
    product = build_product(task)
    assert product.longest_undecided == longest
    assert product.time_in_state("auto") is timed
    assert product.time_in_state(True) is True and product.time_in_state(False) is False
    cfg = dataclasses.replace(task.train, time_in_state="auto")
    learner = make_learner(get_method("symbolic"), task, product, cfg, 10, "python")
    assert learner.time_in_state is timed  # type: ignore[attr-defined]


def brute_longest_undecided(product: Any) -> int | None:
    """Every location sequence the automaton can read, grown one MDP state at a time
    (any state may follow any other: a bound on every path of the MDP)."""
    live = {
        q for q in range(product.n_locations) if q not in (product.accepting, product.rejecting)
    }
    frontier = {
        (int(product.delta[product.compiled.initial, s]),) for s in product.mdp.start_states
    }
    frontier = {p for p in frontier if p[0] in live}
    longest = max((len(p) for p in frontier), default=0)
    for _ in range(product.n_locations + 1):
        frontier = {
            (*p, int(x)) for p in frontier for x in set(product.delta[p[-1]]) if int(x) in live
        }
        if not frontier:
            return longest
        longest += 1
    return None


@pytest.mark.parametrize("name", ["reach", "recurrence", "sequential", "branching"])
def test_longest_undecided_matches_brute_force(name: str) -> None:
    product = build_product(load_task(SPECS / f"{name}.toml"))
    assert product.longest_undecided == brute_longest_undecided(product)


def test_auto_on_reach_gives_the_same_acceptance_as_time_in_state() -> None:
    """Where the automaton decides every run within the horizon, (s, q) loses nothing:
    the optimal acceptance p* is the same with and without time in the state."""
    task = load_task(SPECS / "reach.toml")
    r_auto = train(
        dataclasses.replace(task, train=dataclasses.replace(task.train, time_in_state="auto")),
        "symbolic",
        0,
        episodes=20,
    )
    r_time = train(task, "symbolic", 0, episodes=20)
    assert r_auto.q is not None and r_time.q is not None
    assert r_auto.q.shape[0] * build_product(task).horizon == r_time.q.shape[0]
    assert r_auto.p_star == pytest.approx(r_time.p_star, abs=1e-12)


# ---- task files ------------------------------------------------------------------------


def _parse(extra: str) -> Any:
    text = (SPECS / "reach.toml").read_text()
    text = "\n".join(
        line for line in text.splitlines() if not line.startswith(("learning_rate", "epsilon"))
    )
    return parse_task(text.replace("[train]", "[train]\n" + extra), "t.toml", base=SPECS)


def test_task_file_reads_the_options() -> None:
    t = _parse(
        'learner = "double"\ntime_in_state = "auto"\n'
        'learning_rate = { schedule = "visits", omega = 0.6, floor = 0.001 }\n'
        'epsilon = { schedule = "glie", c = 5 }\n'
    ).train
    assert t.learner == "double" and t.time_in_state == "auto"
    assert t.learning_rate == LearningRate("visits", 1.0, 0.001, 0.6)
    assert t.epsilon.kind == "glie" and t.epsilon.c == 5.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('learner = "sarsa"', 'must be "q" or "double"'),
        ('time_in_state = "yes"', 'must be true, false or "auto"'),
        ('learning_rate = { schedule = "visits", omega = 0.5 }', r"omega must be in \(0.5, 1\]"),
        ('learning_rate = { schedule = "visits", omega = nan }', "omega must be"),
        ('learning_rate = { schedule = "visits", floor = -1.0 }', "floor must be between 0 and 1"),
        ('learning_rate = { schedule = "visits", alpha = 1 }', "must be a number in"),
        ('epsilon = { schedule = "glie", c = 0 }', "with c > 0"),
        ('epsilon = { schedule = "glie", c = inf }', "with c > 0"),
        ('epsilon = { schedule = "glie", start = 1.0 }', "with c > 0"),
        ('epsilon = { schedule = "cosine" }', "must be a probability"),
        ('time_in_state = "auto"\ntimeout = "bootstrap"', "needs time_in_state = false"),
    ],
)
def test_task_file_rejects_bad_options(extra: str, message: str) -> None:
    with pytest.raises(TaskError, match=message):
        _parse(extra)


def test_taumdp_refuses_the_automaton_learner_options() -> None:
    task = load_task(SPECS / "recurrence.toml")
    cfg = dataclasses.replace(task.train, learner="double", epsilon=OPTIONS["glie"]["epsilon"])
    with pytest.raises(NotApplicableError, match="T100") as info:
        train(dataclasses.replace(task, train=cfg), "taumdp", 0, episodes=5)
    assert 'learner = "double"' in str(info.value) and "glie" in str(info.value)


# ---- configurations -----------------------------------------------------------------------


def test_configuration_errors_point_at_their_table() -> None:
    text = (SPECS / "reach.toml").read_text() + (
        '\n[configurations.fast]\nepisodes = -3\nseeds = [1]\nlearner = "sarsa"\nbogus = 1\n'
        "\n[configurations.exact]\ndiscount = 0.5\n"
    )
    with pytest.raises(TaskError) as info:
        parse_task(text, "t.toml", base=SPECS)
    shown = str(info.value)
    lines = text.splitlines()
    for key, code in (("episodes", "T005"), ("seeds", "T002"), ("learner", "T005"),
                      ("bogus", "T002")):  # fmt: skip
        first = len((SPECS / "reach.toml").read_text().splitlines())  # the appended tables
        line = next(i for i, x in enumerate(lines, 1) if x.startswith(f"{key} =") and i > first)
        assert f"t.toml:{line}:1: error: [configurations.fast] {key}" in shown, key
        assert f"[{code}]" in shown
    assert "repeats the name of the [train] configuration 'exact'" in shown
    assert not [d for d in info.value.diagnostics if d.message.startswith("[train]")]


def test_inherited_keys_are_reported_once() -> None:
    text = (SPECS / "reach.toml").read_text().replace("episodes = 500", "episodes = 0")
    with pytest.raises(TaskError) as info:
        parse_task(text, "t.toml", base=SPECS)
    assert len(info.value.diagnostics) == 1
    assert "[train] episodes" in str(info.value)


def test_unknown_configuration_is_a_task_error() -> None:
    task = load_task(SPECS / "reach.toml")
    with pytest.raises(TaskError, match="its configurations are exact, paper, authors"):
        task.configured("fast")


def test_sweep_plans_every_configuration(tmp_path: Path) -> None:
    from sadsl.experiments.sweep.plan import plan_jobs

    jobs, _ = plan_jobs(["reach"], methods=["symbolic"], seeds=[0], out_dir=tmp_path)
    assert [(j.configuration, j.name) for j in jobs] == [
        ("", "reach__symbolic__0"),
        ("paper", "reach__symbolic__0__paper"),
        ("authors", "reach__symbolic__0__authors"),
        ("exact-counterfactual", "reach__symbolic__0__exact-counterfactual"),
    ]
    only, _ = plan_jobs(["reach"], configurations=["paper"], seeds=[0], out_dir=tmp_path)
    assert {j.configuration for j in only} == {"paper"}
    assert {j.method for j in only} == {"sparse", "symbolic", "lavaei"}  # no tau-MDP here


def test_run_record_names_its_configuration() -> None:
    task = load_task(SPECS / "reach.toml")
    exact = train(task, "symbolic", 0, episodes=3)
    paper = train(task.configured("paper"), "symbolic", 0, episodes=3)
    assert exact.summary()["configuration"] == "exact"
    assert paper.summary()["configuration"] == "paper"
    assert paper.q is not None and exact.q is not None
    assert paper.q.shape[0] * task.horizon == exact.q.shape[0]  # (s, q) against (t, s, q)
    with pytest.raises(NotApplicableError, match='timeout = "bootstrap"'):
        train(task.configured("paper"), "taumdp", 0, episodes=3)


def test_optimistic_initial_values() -> None:
    task = load_task(SPECS / "sequential.toml")
    product = build_product(task)
    cfg = dataclasses.replace(task.train, q_init="optimistic")
    sym = reward_tables(product, get_method("symbolic"), cfg)
    assert sym.initial_q("optimistic") == pytest.approx(sym.scale * sym.potential.max())
    assert sym.initial_q("optimistic") > 0
    assert reward_tables(product, get_method("sparse"), cfg).initial_q("optimistic") == 0.0
    learner = make_learner(get_method("symbolic"), task, product, cfg, 5, "numba")
    assert np.all(learner.learner.q_table() == sym.initial_q("optimistic"))  # type: ignore[attr-defined]
    assert _parse('q_init = "optimistic"').train.q_init == "optimistic"
    with pytest.raises(TaskError, match='must be a number or "optimistic"'):
        _parse('q_init = "high"')
