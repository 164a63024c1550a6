"""Counterfactual updates over automaton locations (issue 26; CRM, Toro Icarte et al. 2022):
hand-computed targets on a tiny deterministic task, both engines bit-identical in every
configuration, the fixed point the product's Bellman optimum, the option's plumbing."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from paths import SPECS

from sadsl import load_task
from sadsl.errors import NotApplicableError
from sadsl.experiments.run import train
from sadsl.rl import build_product
from sadsl.rl.learners.counterfactual import make_cf_engine
from sadsl.rl.learners.qlearning import kernel_inputs
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables

TINY_SA = """spec tiny
var x : int [0, 3]
var y : int [0, 0]
region A = x == 1
region B = x == 2
region C = x == 3
automaton {
  initial q0
  accepting qF
  q0 -> q1 on A
  q0 -> q2 on C
  q0 -> q0 on else
  q1 -> qF on B
  q1 -> q1 on else
  q2 -> qF on A
  q2 -> qR on B
  q2 -> q2 on else
  qR -> qR on true
  qF -> qF on true
}
"""

TINY_TOML = """[task]
name = "tiny"
spec = "tiny.sa"
[env]
type = "gridworld"
size = [4, 1]
start = [0, 0]
slip = 0.0
horizon = 2
[train]
episodes = 1
learning_rate = 0.5
q_init = 0.5
d_max = 10
counterfactual = true
"""

Q0, ALPHA, N_ACTIONS = 0.5, 0.5, 9
# locations as compiled: q0 = 0, q1 = 1, q2 = 2, qF = 3 (accepting), qR = 4 (rejecting)
PHI = [[2, 1, 2, 2], [2, 1, 0, 1], [1, 0, 1, 2], [0, 0, 0, 0], [2, 2, 2, 2]]  # Phi(x, q)


def tiny(tmp_path: Path, **train: Any) -> Any:
    (tmp_path / "tiny.sa").write_text(TINY_SA)
    (tmp_path / "tiny.toml").write_text(TINY_TOML)
    section = {"horizon": "env"}
    changes = {f"{section.get(k, 'train')}.{k}": v for k, v in train.items()}
    return load_task(tmp_path / "tiny.toml", changes)


def moved(target: float) -> float:
    return Q0 + ALPHA * (target - Q0)


def one_episode(task: Any, engine: str) -> tuple[np.ndarray, int, int]:
    """One episode of action N (x + 1) twice: x = 0 (q0) -> 1 (A: q1) -> 2 (B: accepted)."""
    product = build_product(task)
    cfg = dataclasses.replace(task.train, time_in_state=task.train.time_in_state is True)
    k = kernel_inputs(product, reward_tables(product, get_method("symbolic"), cfg), cfg, 1)
    assert np.array_equal(product.phi, PHI)  # the potentials the targets below use
    eng = make_cf_engine(engine, k, Q0, product)
    rand = np.zeros((1, 2, 3))
    rand[..., 0] = 0.99  # greedy; every row is a full tie, so a = floor(u1 * 9) = 0 (N)
    steps, accepted = eng.train(rand, 0)
    q = np.asarray(eng.caches()[0], dtype=np.float64).reshape(-1, N_ACTIONS)
    return q, steps, accepted


@pytest.mark.parametrize("engine", ["python", "numba"])
@pytest.mark.parametrize("terminate_on_reject", [False, True])
def test_every_entry_after_one_episode_is_the_hand_computed_target(
    tmp_path: Path, engine: str, terminate_on_reject: bool
) -> None:
    """(t, s, q), gamma = 1, a terminal time-out at t = 1 with potential 0 (SEMANTICS.md 5.3).

    Step t = 0 (x 0 -> 1, reading A): q0 -> q1 (the real step) and q1 -> q1 bootstrap on Q0;
    q2 -> qF accepts: d_max + Phi(0, q2) - P_acc; qR -> qR is live (pays Phi - Phi = 0)
    unless rejection terminates, then it is skipped; qF is skipped (entering it ends).
    Step t = 1 (x 1 -> 2, reading B) is the time-out: q1 -> qF accepts (the real step, the
    episode ends), every other live location times out: Phi(1, q) - 0; q2 -> qR ends with
    potential 0 when rejection terminates, which here is the same target."""
    task = tiny(tmp_path, terminate_on_reject=terminate_on_reject)
    q, steps, accepted = one_episode(task, engine)
    assert (steps, accepted) == (2, 1)
    H, n_env = 2, 4
    want = np.full((5 * n_env * H, N_ACTIONS), Q0)

    def row(loc: int, x: int, t: int) -> int:
        return (loc * n_env + x) * H + t  # state-major rows (kernel.py)

    want[row(0, 0, 0), 0] = moved(PHI[0][0] - PHI[1][1] + Q0)  # 1.0
    want[row(1, 0, 0), 0] = moved(PHI[1][0] - PHI[1][1] + Q0)  # 1.0
    want[row(2, 0, 0), 0] = moved(10 + PHI[2][0] - 0.0)  # 5.75: accepts
    want[row(1, 1, 1), 0] = moved(10 + PHI[1][1] - 0.0)  # 5.75: the real acceptance
    want[row(0, 1, 1), 0] = moved(PHI[0][1])  # 0.75: times out
    want[row(2, 1, 1), 0] = moved(PHI[2][1])  # 0.25: times out / is rejected
    if not terminate_on_reject:
        want[row(4, 0, 0), 0] = moved(PHI[4][0] - PHI[4][1] + Q0)  # 0.5
        want[row(4, 1, 1), 0] = moved(PHI[4][1])  # 1.25: times out in the sink
    np.testing.assert_array_equal(q, want)


@pytest.mark.parametrize("engine", ["python", "numba"])
def test_the_bootstrapped_layout_after_one_episode(tmp_path: Path, engine: str) -> None:
    """(s, q) with a bootstrapped time-out (the paper's configuration): nothing times out;
    q0 -> q0 and q2 -> qR at t = 1 bootstrap on the untouched rows of x = 2."""
    task = tiny(tmp_path, time_in_state=False, timeout="bootstrap")
    q, _, _ = one_episode(task, engine)
    want = np.full((5 * 4, N_ACTIONS), Q0)
    want[0 * 4 + 0, 0] = moved(PHI[0][0] - PHI[1][1] + Q0)
    want[1 * 4 + 0, 0] = moved(PHI[1][0] - PHI[1][1] + Q0)
    want[2 * 4 + 0, 0] = moved(10 + PHI[2][0])
    want[4 * 4 + 0, 0] = moved(PHI[4][0] - PHI[4][1] + Q0)
    want[1 * 4 + 1, 0] = moved(10 + PHI[1][1])
    want[0 * 4 + 1, 0] = moved(PHI[0][1] - PHI[0][2] + Q0)  # 0.0
    want[2 * 4 + 1, 0] = moved(PHI[2][1] - PHI[4][2] + Q0)  # -0.5: into the sink
    want[4 * 4 + 1, 0] = moved(PHI[4][1] - PHI[4][2] + Q0)
    np.testing.assert_array_equal(q, want)


def _optimum(k: Any) -> np.ndarray:
    """The shaped optimum Q*[t, x, a] by backward induction (SEMANTICS.md 5.3)."""
    t = k.tables
    shape = (t.n_states, t.n_actions, t.n_outcomes)
    ns, cum = t.next_state.reshape(shape), t.cum.reshape(shape)
    probs, end = np.diff(cum, axis=2, prepend=0.0), k.end[ns]
    pot = k.potential[:, None, None]
    v, out = np.zeros(t.n_states), np.zeros((t.horizon, t.n_states, t.n_actions))
    for h in reversed(range(t.horizon)):
        live = (end == 0) & (h < t.horizon - 1)
        r = np.where(end == 1, k.d_max + k.scale * (pot - k.accept_potential), k.scale * pot)
        r = np.where(live, k.scale * (pot - k.potential[ns]) + v[ns], r)
        out[h] = (probs * r).sum(axis=2)
        v = out[h].max(axis=1)
    return out


@pytest.mark.parametrize("engine", ["python", "numba"])
def test_the_fixed_point_is_the_bellman_optimum(tmp_path: Path, engine: str) -> None:
    """Deterministic, alpha = 1, uniform exploration: the entries of every location (those
    the agent is never in included) at the environment states it visits at t converge to
    the product's shaped optimum, where the successor is terminal or visited at t + 1
    (the counterfactual experiences are product transitions: CF changes how fast Q
    converges, not what to)."""
    task = tiny(tmp_path, learning_rate=1.0, epsilon=1.0, horizon=3)
    product = build_product(task)
    cfg = dataclasses.replace(task.train, time_in_state=True)
    k = kernel_inputs(product, reward_tables(product, get_method("symbolic"), cfg), cfg, 400)
    eng = make_cf_engine(engine, k, 0.0, product)
    eng.train(np.random.default_rng(3).random((400, 3, 3)), 0)
    q = np.asarray(eng.caches()[0], dtype=np.float64).reshape(-1, 3, N_ACTIONS)
    best = _optimum(k)
    t = k.tables
    shape = (t.n_states, N_ACTIONS, t.n_outcomes)
    sure = np.diff(t.cum.reshape(shape), axis=2, prepend=0.0).argmax(axis=2)  # no slip
    ns = np.take_along_axis(t.next_state.reshape(shape), sure[..., None], axis=2)[..., 0]
    visited = [{0}, {0, 1}, {0, 1}]  # x at t: x = 1 reads A (q1), x = 2 then accepts
    checked = 0
    for h, xs in enumerate(visited):
        for loc in (0, 1, 2, 4):  # all but the accepting sink (never read)
            for x in xs:
                for a in range(N_ACTIONS):
                    x2 = int(ns[loc * 4 + x, a])
                    if h < 2 and k.end[x2] == 0 and x2 % 4 not in visited[h + 1]:
                        continue  # bootstraps on a row no run reaches
                    assert q[loc * 4 + x, h, a] == pytest.approx(
                        best[h, loc * 4 + x, a], abs=1e-12
                    ), (h, loc, x, a, x2)
                    checked += 1
    assert checked > 150


CONFIGS = ["exact", "paper", "authors"]


@pytest.mark.parametrize("configuration", CONFIGS)
@pytest.mark.parametrize(
    ("name", "method"),
    [("sequential", "symbolic"), ("branching", "lavaei"), ("recurrence", "sparse"),
     ("reach", "symbolic")],
)  # fmt: skip
def test_both_engines_are_bit_identical(name: str, method: str, configuration: str) -> None:
    task = load_task(SPECS / f"{name}.toml", {"train.counterfactual": True})
    task = task.configured(configuration)
    runs = [train(task, method, 7, episodes=12, engine=e) for e in ("python", "numba")]
    assert runs[0].curve == runs[1].curve
    assert runs[0].q is not None and runs[1].q is not None
    np.testing.assert_array_equal(runs[0].q, runs[1].q)
    assert runs[0].steps == runs[1].steps


def test_greedy_policy_attains_p_star_on_reach() -> None:
    """Reach's automaton counts time (its location at t is a function of t), so the other
    locations' rows at t are never read: CF learns the same greedy policy, which attains
    p* as the plain learner does (within the sampling of its last exploration)."""
    plain = train(load_task(SPECS / "reach.toml"), "symbolic", 100)
    task = load_task(SPECS / "reach.toml", {"train.counterfactual": True})
    cf = train(task, "symbolic", 100)
    assert cf.curve["exact_acceptance"] == plain.curve["exact_acceptance"]
    assert cf.curve["exact_acceptance"][-1] == pytest.approx(cf.p_star, abs=1e-4)


def test_without_counterfactuals_the_plain_kernel_runs() -> None:
    task = load_task(SPECS / "sequential.toml")
    plain = train(task, "symbolic", 0, episodes=6)
    cf = train(load_task(SPECS / "sequential.toml", {"train.counterfactual": True}), "symbolic",
               0, episodes=6)  # fmt: skip
    assert plain.steps == cf.steps  # the same real steps (the same uniforms and actions at first)
    assert plain.q is not None and cf.q is not None and not np.array_equal(plain.q, cf.q)


def test_task_file_and_refusal() -> None:
    task = load_task(SPECS / "reach.toml", {"train.counterfactual": True})
    assert task.train.counterfactual and all(c.counterfactual for c in task.configurations)
    with pytest.raises(NotApplicableError, match="no counterfactual updates") as info:
        train(task, "taumdp", 0, episodes=2)
    assert info.value.diagnostics[0].code == "T100"


# ---- Gymnasium ---------------------------------------------------------------------------


@pytest.mark.parametrize("terminate_on_reject", [False, True])
def test_gym_experiences_make_the_tabular_learners_updates(
    tmp_path: Path, terminate_on_reject: bool
) -> None:
    """Q-learning on the wrapper's counterfactual experiences (flat (t, s, q) observations,
    a terminal time-out) gives the counterfactual kernel's Q table, entry for entry."""
    pytest.importorskip("gymnasium")
    from sadsl.gym import CounterfactualExperiences
    from sadsl.gym.task_envs import make_task_env

    task = tiny(tmp_path, terminate_on_reject=terminate_on_reject)
    want, _, _ = one_episode(task, "python")
    env = CounterfactualExperiences(
        make_task_env(
            tmp_path / "tiny.toml",
            gamma=1.0,
            timeout="terminate",
            flatten=True,
            terminate_on_reject=terminate_on_reject,
        )
    )
    n_loc, n_env, H = 5, 4, 2
    q = np.full(((H + 1) * n_loc * n_env, N_ACTIONS), Q0)
    obs, _ = env.reset(seed=0)
    done = False
    while not done:
        obs2, r, term, trunc, info = env.step(0)
        real = [e for e in info["counterfactual"] if e.obs == obs]
        assert len(real) == 1 and (real[0].reward, real[0].next_obs) == (r, obs2)
        assert (real[0].terminated, real[0].truncated) == (term, trunc)
        for e in info["counterfactual"]:
            target = e.reward + (0.0 if e.terminated else q[e.next_obs].max())
            q[e.obs, e.action] += ALPHA * (target - q[e.obs, e.action])
        obs, done = obs2, term or trunc
    for loc in range(n_loc):
        for x in range(n_env):
            for t in range(H):
                np.testing.assert_array_equal(
                    q[(t * n_loc + loc) * n_env + x], want[(loc * n_env + x) * H + t]
                )


def test_the_cli_option(tmp_path: Path) -> None:
    import json

    from sadsl.cli import main

    args = ["train", "reach", "--counterfactual", "--episodes", "3", "--quiet"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    (run,) = tmp_path.glob("*/run.json")
    record = json.loads(run.read_text())
    assert record["protocol"]["counterfactual"] is True
    assert record["overrides"]["train.counterfactual"] is True
