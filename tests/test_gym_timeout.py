"""The two time-out semantics, solved exactly on a small MDP with the wrapper's own rewards.

A corridor ``x = 0..6`` starts at ``x = 1``; ``x = 0`` is a hole (the env terminates), the
spec accepts at ``x = 6``.  RIGHT moves +1 with probability 0.9 (else stays), LEFT moves -1,
JUMP moves +4 or falls into the hole (1/2 each).  Eventually, RIGHT accepts surely; within
3 steps only JUMP can accept.  The rewards below are *observed* from ``SpecWrapper`` (by
sampling every transition), the probabilities are the MDP's; then each learner objective
is solved exactly:

* ``timeout="truncate"`` with a bootstrapping learner: the discounted infinite-horizon
  MDP on ``(s, q)`` (truncation is not part of it);
* ``timeout="terminate"`` with a finite-horizon learner: backward induction on
  ``(t, s, q)`` with gamma = 1.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import sadsl  # noqa: E402
from sadsl.gym import FiniteMDPEnv, SpecWrapper  # noqa: E402
from sadsl.rl.envs import FiniteMDP, finite_mdp  # noqa: E402

N, START, GOAL = 7, 1, 6
LEFT, RIGHT, JUMP = range(3)
SPEC = """
var x : int [0, 6]
region goal = x == 6
automaton {
  initial q0
  accepting qF
  q0 -> qF on goal
  q0 -> q0 on else
  qF -> qF on true
}
"""
D_MAX, SCALE = 1.0, 20.0  # a large shaping term makes a mismatched gamma visible


def corridor() -> FiniteMDP:
    succ = np.zeros((N, 3, 2), dtype=np.int64)
    prob = np.zeros((N, 3, 2))
    for x in range(N):
        succ[x, LEFT] = [max(x - 1, 0), x]
        prob[x, LEFT] = [1.0, 0.0]
        succ[x, RIGHT] = [min(x + 1, N - 1), x]
        prob[x, RIGHT] = [0.9, 0.1]
        succ[x, JUMP] = [min(x + 4, N - 1), 0]
        prob[x, JUMP] = [0.5, 0.5]
    terminal = np.zeros(N, dtype=bool)
    terminal[0] = True
    return finite_mdp(
        successors=succ,
        probabilities=prob,
        start=START,
        terminal=terminal,
        labels={"x": np.arange(N)},
        action_names=("LEFT", "RIGHT", "JUMP"),
    )


MDP = corridor()


def make(timeout: str, gamma: float, horizon: int) -> SpecWrapper:
    return SpecWrapper(
        gym.wrappers.TimeLimit(FiniteMDPEnv(MDP), horizon),
        sadsl.parse(SPEC),
        gamma=gamma,
        timeout=timeout,
        flatten=True,
        d_max=D_MAX,
        reward_scale=SCALE,
    )


Observed = dict[tuple[int, int, int], set[tuple[float, bool, bool]]]


def observe(env: SpecWrapper, episodes: int = 2000) -> tuple[Observed, float]:
    """``(obs, a, obs') -> {(reward, terminated, truncated)}`` over random episodes, and the
    potential P(x0) at reset."""
    rng = np.random.default_rng(0)
    seen: Observed = defaultdict(set)
    for episode in range(episodes):
        obs, info = env.reset(seed=episode)
        p0 = info["potential"]
        while True:
            a = int(rng.integers(3))
            nxt, r, term, trunc, _ = env.step(a)
            seen[(int(obs), a, int(nxt))].add((r, term, trunc))
            obs = nxt
            if term or trunc:
                break
    return seen, p0


def outcomes(s: int, a: int) -> list[tuple[int, float]]:
    return [
        (int(MDP.successors[s, a, k]), float(MDP.probabilities[s, a, k]))
        for k in range(MDP.n_outcomes)
        if MDP.probabilities[s, a, k] > 0
    ]


def max_acceptance(horizon: int | None) -> float:
    """p*: the best probability of reaching x = 6 (within ``horizon`` steps), directly on
    the MDP (independent of sadsl's product and rewards)."""
    w = np.zeros(N)
    for _ in range(horizon if horizon is not None else 5000):
        new = np.zeros(N)
        for s in range(1, GOAL):
            new[s] = max(
                sum(
                    p * (1.0 if s2 == GOAL else (0.0 if s2 == 0 else w[s2]))
                    for s2, p in outcomes(s, a)
                )
                for a in range(3)
            )
        w = new
    return float(w[START])


def acceptance(policy: Any, horizon: int | None) -> float:
    """The probability that ``policy(t, s) -> a`` reaches x = 6 (within ``horizon``)."""
    steps = horizon if horizon is not None else 5000
    w = np.zeros(N)
    for t in range(steps - 1, -1, -1):
        new = np.zeros(N)
        for s in range(1, GOAL):
            a = policy(t, s)
            new[s] = sum(
                p * (1.0 if s2 == GOAL else (0.0 if s2 == 0 else w[s2])) for s2, p in outcomes(s, a)
            )
        w = new
    return float(w[START])


def bootstrapping_solution(env: SpecWrapper, gamma: float) -> tuple[np.ndarray, float, Observed]:
    """Q* of the discounted MDP on product states whose rewards and terminations are the
    wrapper's; truncations are ignored (the learner bootstraps through them)."""
    seen, p0 = observe(env)
    n_x = env.observation_space.n
    table: dict[tuple[int, int, int], tuple[float, bool]] = {}
    for (x, a, x2), results in seen.items():
        rewards = {(r, term) for r, term, _trunc in results}
        assert len(rewards) == 1, f"the reward of {x} -{a}-> {x2} depends on the time: {results}"
        table[(x, a, x2)] = rewards.pop()
    for s in range(1, GOAL):  # every live state, action and outcome was seen
        for a in range(3):
            assert {x2 % N for (x, aa, x2) in table if (x, aa) == (s, a)} == {
                s2 for s2, _p in outcomes(s, a)
            }
    keys = list(table)
    xs, acts, x2s = (np.array(col) for col in zip(*keys, strict=True))
    probs = np.array(
        [sum(pk for sk, pk in outcomes(x % N, a) if sk == x2 % N) for x, a, x2 in keys]
    )
    rewards = np.array([table[k][0] for k in keys])
    live = np.array([not table[k][1] for k in keys])
    q = np.zeros((n_x, 3))
    for _ in range(6000):
        new = np.zeros_like(q)
        np.add.at(new, (xs, acts), probs * (rewards + live * gamma * q.max(axis=1)[x2s]))
        q = new
    return q, p0, seen


def test_truncate_rewards_do_not_depend_on_the_time_out() -> None:
    env = make("truncate", 0.99, horizon=4)
    seen, _ = observe(env)
    truncated = [k for k, res in seen.items() if any(trunc for _r, _t, trunc in res)]
    assert truncated  # the time-out happened, and bootstrapping_solution checks its rewards
    for x, _a, x2 in truncated:
        for r, term, trunc in seen[(x, _a, x2)]:
            if trunc and not term:  # R + c (P(x) - gamma P(x')): the real next state
                assert r == pytest.approx(SCALE * ((GOAL - x % N) - 0.99 * (GOAL - x2 % N)))


@pytest.mark.parametrize("gamma", [0.99, 0.9])
def test_truncate_with_the_learners_gamma_maximises_acceptance(gamma: float) -> None:
    env = make("truncate", gamma, horizon=10)
    q, p0, _ = bootstrapping_solution(env, gamma)
    x0 = START  # location q0 = 0: product index q * N + s
    policy = q[:N].argmax(axis=1)
    assert acceptance(lambda t, s: int(policy[s]), None) == pytest.approx(max_acceptance(None))
    assert max_acceptance(None) == pytest.approx(1.0)
    # shaping keeps the values: Q*(x0) = c P(x0) + the sparse problem's value (Ng et al. 1999)
    sparse_q, _, _ = bootstrapping_solution(
        SpecWrapper(
            gym.wrappers.TimeLimit(FiniteMDPEnv(MDP), 10),
            sadsl.parse(SPEC),
            gamma=gamma,
            reward="sparse",
            flatten=True,
            d_max=D_MAX,
        ),
        gamma,
    )
    assert q[x0].max() == pytest.approx(SCALE * p0 + sparse_q[x0].max(), abs=1e-9)


def test_a_mismatched_gamma_breaks_the_shaping() -> None:
    """The shaping's gamma = 1 but the learner's 0.99: the shaping term now rewards an early
    end, and the learner's optimum jumps at the hole instead of walking to the goal."""
    env = make("truncate", 1.0, horizon=10)
    q, _, _ = bootstrapping_solution(env, 0.99)
    policy = q[:N].argmax(axis=1)
    assert acceptance(lambda t, s: int(policy[s]), None) < max_acceptance(None) - 0.1


def test_terminate_with_a_finite_horizon_learner_maximises_acceptance() -> None:
    horizon = 3
    env = make("terminate", 1.0, horizon)
    seen, p0 = observe(env, 8000)  # 3-step episodes: cheap
    per_time = N * 2  # (s, q) per time step
    v = np.zeros((horizon + 1) * per_time)  # V_H = 0
    policy: dict[tuple[int, int], int] = {}
    for t in range(horizon - 1, -1, -1):
        for s in range(N):
            x = t * per_time + s  # location q0
            values = []
            for a in range(3):
                total = 0.0
                for s2, p in outcomes(s, a):
                    hits = [(x2, res) for (xx, aa, x2), res in seen.items() if (xx, aa) == (x, a)]
                    match = [(x2, res) for x2, res in hits if x2 % N == s2]
                    if not match:
                        assert not hits  # (t, s) is not reachable; otherwise all seen
                        continue
                    x2, res = match[0]
                    ((r, term, trunc),) = res
                    assert not trunc and (term or t < horizon - 1)  # the time-out terminates
                    total += p * (r + (0.0 if term else v[x2]))
                values.append(total)
            v[x] = max(values)
            policy[(t, s)] = int(np.argmax(values))
    best = max_acceptance(horizon)
    assert best == pytest.approx(0.5 * (1 - 0.1**2))  # JUMP to 5, then RIGHT twice at most
    assert acceptance(lambda t, s: policy.get((t, s), RIGHT), horizon) == pytest.approx(best)
    assert acceptance(lambda t, s: RIGHT, horizon) == 0.0  # the eventual optimum fails here
    assert JUMP in {policy[(t, s)] for t in range(horizon) for s in range(1, GOAL)}
    # gamma = 1 and P_fail = P_acc = 0: the return telescopes to c P(x0) + d_max p*
    assert v[START] == pytest.approx(SCALE * p0 + D_MAX * best, abs=1e-12)
