"""Policy invariance, checked exactly (issue 14): for every task, automaton method and
configuration, solve the *shaped* problem the learner faces by dynamic programming over
the learner's own state space and tables, and evaluate the acceptance probability of its
greedy policies on the model.

* The exact configuration ((t, s, q), gamma = 1, a time-out with potential 0; also with
  the failure potential Phi_rej and with termination on rejection) is invariant
  (SEMANTICS.md 5.3): **every** greedy policy of the shaped optimum attains p*; both
  the first and the last maximiser of every row are checked.
* The paper's configuration ((s, q), gamma = 1, the time-out a truncation) is the
  undiscounted (s, q) problem without a time limit: the solution of its shaped Bellman
  equation is the sparse one shifted by c * P(x) (Ng et al.), so the greedy actions are the
  sparse problem's, whose values are d_max * Pr(accepted eventually).  Where acceptance is
  sure from a state, every action is optimal there: the objective says nothing about
  acceptance *within N*.  The test checks the shift exactly and records what the first and
  the last maximisers accept within N (docs/experiments.md, "Invariance").
* The authors' configuration is not invariant, by design of their reward: acceptance pays
  d_max on every step (SEMANTICS.md 5.5, CE2), so its optimum maximises the expected time
  spent accepted, not Pr(accept); the test shows a task where the two optima differ.
* A discounted (s, q) ablation (gamma = 0.99, never under the name "paper") optimises
  E[gamma^T_accept]: its shaped optimum is the sparse one.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from paths import SPECS

from sadsl import load_task
from sadsl.rl import build_product, solve_product
from sadsl.rl.learners.qlearning import KernelInputs, kernel_inputs
from sadsl.rl.methods import get_method
from sadsl.rl.rewards import reward_tables

TASKS = ["reach", "recurrence", "sequential", "branching"]
METHODS = ["sparse", "symbolic", "lavaei"]
EXACT = {
    "exact": {},
    "exact-reject-potential": {"failure_potential": "reject"},
    "exact-terminate-on-reject": {"terminate_on_reject": True, "failure_potential": "reject"},
}
PAPER = {"time_in_state": False, "timeout": "bootstrap", "discount": 1.0}
DISCOUNTED = {"time_in_state": False, "timeout": "bootstrap", "discount": 0.99}


def _setup(name: str, method: str, changes: dict[str, Any]) -> tuple[Any, KernelInputs, float]:
    task = load_task(SPECS / f"{name}.toml")
    cfg = dataclasses.replace(task.train, **changes)
    product = build_product(task)
    k = kernel_inputs(product, reward_tables(product, get_method(method), cfg), cfg, cfg.episodes)
    return product, k, solve_product(product).p_star


def _outcomes(k: KernelInputs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Successors, probabilities and end codes per (x, a, k)."""
    t = k.tables
    shape = (t.n_states, t.n_actions, t.n_outcomes)
    ns = t.next_state.reshape(shape)
    cum = t.cum.reshape(shape)
    probs = np.diff(cum, axis=2, prepend=0.0)
    return ns, probs, k.end[ns]


def _rewards(k: KernelInputs, ns: np.ndarray, end: np.ndarray, timeout: bool) -> np.ndarray:
    """The learner's reward of every (x, a, k) (the kernel's targets without the
    bootstrap term): acceptance, another termination, the time-out, or a live step."""
    pot = k.potential[:, None, None]
    live = k.scale * (pot - k.gamma * k.potential[ns])
    acc = k.d_max + k.scale * (pot - k.gamma * k.accept_potential)
    fail = np.broadcast_to(k.scale * (pot - k.gamma * k.fail_potential), live.shape)
    r = np.where(end == 1, acc, np.where(end == 2, fail, live))
    if timeout:
        r = np.where(end == 0, fail, r)
    return r


def _acceptance(k: KernelInputs, policy: Any) -> float:
    """Pr(accept within the horizon) of ``policy(t)`` -> actions per state."""
    ns, probs, end = _outcomes(k)
    t = k.tables
    rows = np.arange(t.n_states)
    v = np.zeros(t.n_states)
    for h in reversed(range(t.horizon)):
        a = policy(h)
        nxt = np.where(end[rows, a] == 1, 1.0, np.where(end[rows, a] == 2, 0.0, v[ns[rows, a]]))
        v = (probs[rows, a] * nxt).sum(axis=1)
    return float(t.start_probs @ v[t.starts])


def _maximisers(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first and the last action of each row within 1e-9 of its maximum."""
    near = q >= q.max(axis=1, keepdims=True) - 1e-9
    first = near.argmax(axis=1)
    last = q.shape[1] - 1 - near[:, ::-1].argmax(axis=1)
    return first, last


def shaped_exact_policies(k: KernelInputs) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Backward induction on (t, x) with the shaped rewards, gamma and terminal rules of
    the learner; the first and the last greedy action per (t, x)."""
    ns, probs, end = _outcomes(k)
    t = k.tables
    v = np.zeros(t.n_states)
    firsts: list[np.ndarray] = []
    lasts: list[np.ndarray] = []
    for h in reversed(range(t.horizon)):
        r = _rewards(k, ns, end, timeout=h == t.horizon - 1)
        cont = (end == 0) & (h < t.horizon - 1)
        q = (probs * (r + np.where(cont, k.gamma * v[ns], 0.0))).sum(axis=2)
        f, la = _maximisers(q)
        firsts.append(f)
        lasts.append(la)
        v = q.max(axis=1)
    return firsts[::-1], lasts[::-1]


def shaped_discounted_policy(k: KernelInputs) -> tuple[np.ndarray, np.ndarray]:
    """Value iteration for the (s, q) MDP without a time limit (the time-out is a
    truncation), to 1e-12; the greedy policy and the optimal values."""
    ns, probs, end = _outcomes(k)
    r = _rewards(k, ns, end, timeout=False)
    cont = end == 0
    v = np.zeros(k.tables.n_states)
    for _ in range(100_000):
        q = (probs * (r + np.where(cont, k.gamma * v[ns], 0.0))).sum(axis=2)
        v2 = q.max(axis=1)
        if np.max(np.abs(v2 - v)) < 1e-12:
            break
        v = v2
    return q.argmax(axis=1), q.max(axis=1)


@pytest.mark.parametrize("config", sorted(EXACT))
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", TASKS)
def test_exact_configuration_is_invariant(name: str, method: str, config: str) -> None:
    _product, k, p_star = _setup(name, method, EXACT[config])
    assert k.time_in_state and k.gamma == 1.0 and not k.bootstrap_timeout
    firsts, lasts = shaped_exact_policies(k)
    for chosen in (firsts, lasts):
        assert _acceptance(k, lambda h, c=chosen: c[h]) == pytest.approx(p_star, abs=1e-9)


def test_a_shaping_that_breaks_the_condition_is_caught() -> None:
    """The check can fail: a failure potential with ``d_max + c_acc - c_fail < 0``
    (SEMANTICS.md 5.3: -100 makes a time-out worth more than acceptance) gives a shaped
    optimum that avoids acceptance."""
    _product, k, p_star = _setup("sequential", "symbolic", {})
    broken = dataclasses.replace(k, fail_potential=-100.0)
    firsts, _lasts = shaped_exact_policies(broken)
    assert p_star == pytest.approx(1.0)
    assert _acceptance(broken, lambda h: firsts[h]) < 0.5


def sparse_eventually(k: KernelInputs, d_max: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The undiscounted (s, q) problem without a time limit, sparse reward ``d_max``
    (default the task's): value iteration from 0 (a positive model: it rises to the least
    fixed point, d_max times the largest probability of being accepted eventually), to
    1e-12; (V, Q)."""
    ns, probs, end = _outcomes(k)
    r = np.where(end == 1, k.d_max if d_max is None else d_max, 0.0)
    cont = end == 0
    v = np.zeros(k.tables.n_states)
    for _ in range(200_000):
        q = (probs * (r + np.where(cont, v[ns], 0.0))).sum(axis=2)
        v2 = q.max(axis=1)
        if np.max(np.abs(v2 - v)) < 1e-12:
            break
        v = v2
    return v2, q


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", TASKS)
def test_paper_configuration_is_the_sparse_problem_shifted(name: str, method: str) -> None:
    """With gamma = 1 the shaped Bellman operator maps V = W + c P (W the values of the
    sparse problem with the reward d_max - c P_acc, SEMANTICS.md 5.3) to Q_sparse + c P(x):
    W + c P is its fixed point and the maximisers are the sparse problem's."""
    _product, k, p_star = _setup(name, method, PAPER)
    assert not k.time_in_state and k.bootstrap_timeout and k.gamma == 1.0
    _p, sparse, _ = _setup(name, "sparse", PAPER)
    w, q_sparse = sparse_eventually(sparse, k.d_max - k.scale * k.accept_potential)
    ns, probs, end = _outcomes(k)
    r = _rewards(k, ns, end, timeout=False)
    v = w + k.scale * k.potential
    q = (probs * (r + np.where(end == 0, v[ns], 0.0))).sum(axis=2)
    np.testing.assert_allclose(q, q_sparse + k.scale * k.potential[:, None], rtol=0, atol=1e-9)
    np.testing.assert_allclose(q.max(axis=1), v, rtol=0, atol=1e-9)  # the fixed point
    first, last = _maximisers(q)
    sfirst, slast = _maximisers(q_sparse)
    assert (first == sfirst).all() and (last == slast).all()
    got = [_acceptance(k, lambda h, c=c: c) for c in (first, last)]
    assert max(got) <= p_star + 1e-12
    print(f"{name} {method}: paper optimum, first/last maximisers accept {got}, p* {p_star}")


def test_paper_configuration_leaves_acceptance_within_n_open() -> None:
    """On sequential acceptance is sure from every state, so every action is optimal in
    the paper's objective (Q* = d_max + c P(x) for all of them): the lowest-index optimal
    policy (always N) never accepts within N, the mechanism of the greedy collapses."""
    _product, k, p_star = _setup("sequential", "symbolic", PAPER)
    _p, sparse, _ = _setup("sequential", "sparse", PAPER)
    _w, q_sparse = sparse_eventually(sparse)
    assert np.allclose(q_sparse[~k.tables.accept], k.d_max, atol=1e-9)  # all actions tie
    first, _last = _maximisers(q_sparse)
    assert p_star == pytest.approx(1.0) and _acceptance(k, lambda h: first) < 0.01


def test_authors_reward_is_not_acceptance_maximising() -> None:
    """CE2 (SEMANTICS.md 5.5) as a task (N = 10): d_max on every step in acceptance
    values arriving early over arriving surely, so with a risky shortcut (the goal or a
    trap, each w.p. 1/2) beside a sure slow path, their optimum (finite horizon, by
    backward induction) accepts 0.5 against p* = 1."""
    import sadsl

    spec = sadsl.parse(
        "spec ce2\nvar x : int [0, 10]\nregion G = x >= 10\nregion T = x <= 0\n"
        "automaton {\n initial q0\n accepting qF\n q0 -> qF on G\n q0 -> qR on T\n"
        " q0 -> q0 on else\n qF -> qF on true\n qR -> qR on true\n}\n"
    )
    # from x = 1: "fast" jumps to the goal or the trap w.p. 1/2; "slow" walks right
    succ = [[[0, 0], [0, 0]]] + [[[10, 0], [min(x + 1, 10), 0]] for x in range(1, 11)]
    prob = [[[1.0, 0.0], [1.0, 0.0]]] + [[[0.5, 0.5], [1.0, 0.0]] for _ in range(1, 11)]
    mdp = sadsl.finite_mdp(successors=succ, probabilities=prob, start=1, labels={"x": range(11)})
    cfg = dataclasses.replace(load_task(SPECS / "reach.toml").train, d_max=8.0)
    task = sadsl.make_task(spec, mdp, 10, train=cfg)
    product = build_product(task)
    p_star = solve_product(product).p_star
    authors = dataclasses.replace(cfg, acceptance="every_step")
    k = kernel_inputs(product, reward_tables(product, get_method("sparse"), authors), authors, 1)
    ns, probs, end = _outcomes(k)
    r = np.where((end == 3) | (end == 1), k.d_max, 0.0)  # d_max on every step into acceptance
    v = np.zeros(k.tables.n_states)
    policies = []
    for _h in range(k.tables.horizon):  # backward induction, acceptance goes on
        q = (probs * (r + v[ns])).sum(axis=2)
        policies.append(q.argmax(axis=1))
        v = q.max(axis=1)
    policies.reverse()
    paper_like = dataclasses.replace(k, end=k.tables.end(False))
    got = _acceptance(paper_like, lambda h: policies[h])
    assert p_star == pytest.approx(1.0) and got == pytest.approx(0.5)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", TASKS)
def test_discounted_ablation_keeps_the_sparse_optimum(name: str, method: str) -> None:
    _product, k, p_star = _setup(name, method, DISCOUNTED)
    assert not k.time_in_state and k.bootstrap_timeout and k.gamma == 0.99
    policy, _v = shaped_discounted_policy(k)
    got = _acceptance(k, lambda h: policy)
    _p, sparse, _ = _setup(name, "sparse", DISCOUNTED)
    sparse_policy, _ = shaped_discounted_policy(sparse)
    want = _acceptance(sparse, lambda h: sparse_policy)
    assert got == pytest.approx(want, abs=1e-9)
    assert got <= p_star + 1e-12
    print(f"{name} {method}: discounted optimum {got:.9f}, p* {p_star:.9f}")
