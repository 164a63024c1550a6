"""Exact acceptance of any policy: against the greedy evaluator (1e-12) and Monte Carlo.

Monte Carlo runs 10,000 episodes at once in the numpy vector env (one episode per copy),
so each comparison takes well under a second; the exact value must lie in the Wilson
interval of the successes (z = 4: a deterministic seed, so no flakiness either way).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gridtasks import FROZEN_LAKE, lake_valuation  # noqa: E402

import sadsl  # noqa: E402
import sadsl.gym  # noqa: E402
from sadsl import load_task  # noqa: E402
from sadsl.experiments.analysis.statistics import wilson  # noqa: E402
from sadsl.experiments.run import train  # noqa: E402
from sadsl.gym import FiniteMDPEnv, GymArgumentError, SpecWrapper  # noqa: E402
from sadsl.gym.exact import exact_acceptance, exact_evaluation  # noqa: E402
from sadsl.gym.tracking import AcceptanceLog  # noqa: E402
from sadsl.rl.learners import evaluate  # noqa: E402
from sadsl.rl.learners.policy_eval import policy_values  # noqa: E402
from sadsl.rl.learners.tables import product_tables  # noqa: E402
from sadsl.rl.product import build_product  # noqa: E402

ROLLOUTS = 10_000
Z = 4.0
Act = Callable[[Any], Any]


def sb3_or_skip() -> Any:
    """stable_baselines3, or a skip (a failure when SADSL_CI=1: .ci/run installs it)."""
    try:
        import stable_baselines3
    except ImportError:
        if os.environ.get("SADSL_CI") == "1":
            pytest.fail("SADSL_CI=1 but stable-baselines3 is not installed")
        pytest.skip("stable-baselines3 is not installed")
    import torch

    torch.set_num_threads(1)  # small networks: threads only contend (10x slower on 2 cores)
    return stable_baselines3


def monte_carlo(
    env_id: str, act: Act, *, gamma: float = 1.0, seed: int = 0, **kwargs: Any
) -> tuple[int, float, float]:
    """Accepted episodes out of ROLLOUTS, the mean and deviation of the discounted return
    (one episode per copy of the vector env; ``act(obs_batch) -> actions``)."""
    envs = gym.make_vec(
        env_id, num_envs=ROLLOUTS, vectorization_mode="vector_entry_point", gamma=gamma, **kwargs
    )
    obs, _ = envs.reset(seed=seed)
    done = np.zeros(ROLLOUTS, dtype=bool)
    accepted = np.zeros(ROLLOUTS, dtype=bool)
    total, weight = np.zeros(ROLLOUTS), np.ones(ROLLOUTS)
    while not done.all():
        live = ~done
        actions = np.zeros(ROLLOUTS, dtype=np.int64)  # the finished copies' are not used
        shown = {k: v[live] for k, v in obs.items()} if isinstance(obs, dict) else obs[live]
        actions[live] = act(shown)
        obs, r, terminated, truncated, info = envs.step(actions)
        total[live] += weight[live] * r[live]
        weight *= gamma
        accepted |= live & terminated & info["is_success"]
        done |= terminated | truncated
    return int(accepted.sum()), float(total.mean()), float(total.std())


def assert_within(exact: float, accepted: int) -> None:
    lo, hi = wilson(accepted, ROLLOUTS, Z)
    assert lo <= exact <= hi, (exact, accepted / ROLLOUTS, (lo, hi))


def sampler(probabilities: Callable[[Any], np.ndarray], seed: int = 1) -> Act:
    """Draw actions from a policy's distributions (for Monte Carlo)."""
    rng = np.random.default_rng(seed)

    def act(obs: Any) -> np.ndarray:
        p = probabilities(obs)
        u = rng.random(len(p))[:, None]
        return np.minimum((u > np.cumsum(p, axis=1)).sum(axis=1), p.shape[1] - 1)

    return act


class RandomMLP:
    """A random two-layer network in numpy: one-hot (cell, location) -> softmax."""

    def __init__(self, n_cells: int, n_locations: int, n_actions: int, seed: int = 0) -> None:
        rng = np.random.default_rng(seed)
        self.n_cells = n_cells
        self.w1 = rng.normal(size=(n_cells + n_locations, 32))
        self.w2 = rng.normal(size=(32, n_actions)) * 2.0

    def __call__(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        x = np.zeros((len(obs["env"]), self.w1.shape[0]))
        x[np.arange(len(x)), obs["env"]] = 1.0
        x[np.arange(len(x)), self.n_cells + obs["location"]] = 1.0
        logits = np.tanh(x @ self.w1) @ self.w2
        e = np.exp(logits - logits.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)


TASKS = [("reach", "sadsl/Reach-v0"), ("recurrence", "sadsl/Recurrence-v0")]


# -- against the learners' own evaluator -----------------------------------------------------


@pytest.mark.parametrize("name", ["reach", "recurrence", "sequential"])
def test_equals_the_greedy_evaluator_on_learned_policies(name: str) -> None:
    task = load_task(name)
    product = build_product(task)
    tables = product_tables(product)
    tis = product.time_in_state(task.train.time_in_state)
    record = train(task, "symbolic", 0, episodes=60 if name == "sequential" else 200)
    assert record.q is not None
    pool = np.random.default_rng(7).random(evaluate.TIE_POOL)
    internal = evaluate.exact_acceptance(tables, record.q, pool, tis)
    # the internal estimator averages ties uniformly (issue 24): the greedy policy that
    # breaks ties at random, as a distribution over each row's maximisers
    ties = record.q == record.q.max(axis=1, keepdims=True)
    greedy = ties / ties.sum(axis=1, keepdims=True)
    ours = policy_values(tables, greedy.reshape(-1, tables.n_states, tables.n_actions)).acceptance
    assert abs(ours - internal) <= 1e-12
    # the public API on the Gymnasium env: the flattened observation is the row index
    env = gym.make(
        f"sadsl/{name.capitalize()}-v0",
        gamma=task.train.discount,
        flatten=True,
        timeout="terminate" if tis else "truncate",
    )
    assert abs(exact_acceptance(env, greedy) - internal) <= 1e-12
    assert internal > 0.0 or name == "sequential"


# -- against Monte Carlo ---------------------------------------------------------------------


@pytest.mark.parametrize(("name", "env_id"), TASKS)
def test_a_random_mlp_agrees_with_monte_carlo(name: str, env_id: str) -> None:
    env = gym.make(env_id, gamma=0.99)
    mdp, compiled = env.unwrapped.mdp, env.unwrapped.compiled
    mlp = RandomMLP(mdp.n_states, compiled.n_locations, mdp.n_actions)
    result = exact_evaluation(env, mlp)  # distributions: the stochastic policy
    accepted, mean, std = monte_carlo(env_id, sampler(mlp), gamma=0.99)
    assert_within(result.acceptance, accepted)
    assert abs(result.shaped_return - mean) <= Z * std / np.sqrt(ROLLOUTS) + 1e-9
    greedy = lambda obs: mlp(obs).argmax(axis=1)  # noqa: E731
    accepted, _, _ = monte_carlo(env_id, greedy)
    assert_within(exact_acceptance(env, greedy), accepted)


@pytest.mark.parametrize(("name", "env_id"), TASKS)
@pytest.mark.parametrize("timeout", ["truncate", "terminate"])
def test_a_tabular_policy_agrees_with_monte_carlo(name: str, env_id: str, timeout: str) -> None:
    env = gym.make(env_id, gamma=0.95, flatten=True, timeout=timeout)
    rng = np.random.default_rng(3)
    table = rng.dirichlet(np.full(env.action_space.n, 0.3), size=env.observation_space.n)
    result = exact_evaluation(env, table)
    accepted, mean, std = monte_carlo(
        env_id, sampler(lambda obs: table[obs]), gamma=0.95, flatten=True, timeout=timeout
    )
    assert_within(result.acceptance, accepted)
    assert abs(result.shaped_return - mean) <= Z * std / np.sqrt(ROLLOUTS) + 1e-9
    actions = table.argmax(axis=1)
    accepted, _, _ = monte_carlo(env_id, lambda obs: actions[obs], flatten=True, timeout=timeout)
    assert_within(exact_acceptance(env, actions), accepted)


@pytest.mark.parametrize(("name", "env_id"), TASKS)
def test_an_sb3_ppo_model_agrees_with_monte_carlo(name: str, env_id: str) -> None:
    sb3 = sb3_or_skip()
    env = gym.make(env_id, gamma=0.99)
    model = sb3.PPO("MultiInputPolicy", env, n_steps=64, batch_size=64, n_epochs=1, seed=0)
    model.learn(total_timesteps=128)
    deterministic = exact_acceptance(env, model)
    accepted, _, _ = monte_carlo(env_id, lambda obs: model.predict(obs, deterministic=True)[0])
    assert_within(deterministic, accepted)
    stochastic = exact_acceptance(env, model, deterministic=False)
    probabilities = lambda obs: _sb3_probabilities(model, obs)  # noqa: E731
    accepted, _, _ = monte_carlo(env_id, sampler(probabilities))
    assert_within(stochastic, accepted)


def _sb3_probabilities(model: Any, obs: Any) -> np.ndarray:
    import torch

    with torch.no_grad():
        tensor, _ = model.policy.obs_to_tensor(obs)
        return model.policy.get_distribution(tensor).distribution.probs.numpy()


# -- any spec-wrapped finite env -------------------------------------------------------------


def test_a_toy_text_env_in_a_spec_wrapper_agrees_with_value_iteration_and_rollouts() -> None:
    spec = sadsl.parse(FROZEN_LAKE)
    env = SpecWrapper(gym.make("FrozenLake-v1"), spec, valuation=lake_valuation, gamma=1.0)
    # the optimal FrozenLake policy (LEFT=0, DOWN=1, RIGHT=2, UP=3) per cell
    best = np.array([0, 3, 3, 3, 0, 0, 0, 0, 3, 1, 0, 0, 0, 2, 1, 0])
    policy = lambda obs: best[obs["env"]]  # noqa: E731
    value = exact_acceptance(env, policy)
    wins, n = 0, 2000
    for episode in range(n):
        obs, _ = env.reset(seed=episode)
        while True:
            obs, _, terminated, truncated, info = env.step(int(best[obs["env"]]))
            if terminated or truncated:
                break
        wins += info["is_success"]
    lo, hi = wilson(wins, n, Z)
    assert lo <= value <= hi and 0.7 < value < 0.76  # the map's optimum is about 0.74


def test_a_user_valuation_is_the_wrappers_and_observation_wrappers_outside_apply() -> None:
    task = load_task("reach")
    base = FiniteMDPEnv(task.mdp)
    inner = SpecWrapper(gym.wrappers.TimeLimit(base, 25), task.compiled, gamma=1.0, flatten=True)
    direct = exact_acceptance(inner, np.zeros(inner.observation_space.n, dtype=np.int64) + 2)
    outer = gym.wrappers.TransformObservation(inner, lambda o: o + 1000, None)
    shifted = np.zeros(inner.observation_space.n + 1000, dtype=np.int64) + 2
    assert exact_acceptance(outer, shifted) == direct
    # a TimeLimit outside the wrapper shortens the horizon
    assert exact_evaluation(gym.wrappers.TimeLimit(inner, 3), shifted[1000:]).horizon == 3


def test_task_names_values_table_and_errors() -> None:
    env = gym.make("sadsl/Reach-v0", gamma=1.0)
    result = exact_evaluation("reach", lambda obs: np.full(len(obs["env"]), 8))
    assert result.acceptance == 0.0 and result.values.shape == (25, 17, 36)
    assert result.shaped_return == pytest.approx(0.0)  # standing still earns 0 with gamma = 1
    with pytest.raises(GymArgumentError, match="G030"):
        exact_acceptance(gym.make("CartPole-v1"), lambda obs: 0)
    car = SpecWrapper(
        gym.make("MountainCar-v0"),
        sadsl.parse(
            "var pos : real [-1.25, 0.65]\nautomaton {\n initial a\n accepting b\n"
            " a -> b on pos >= 0.5\n a -> a on else\n b -> b on true\n}\n"
        ),
        valuation=lambda obs: {"pos": float(obs[0])},
        gamma=1.0,
    )
    with pytest.raises(GymArgumentError, match="G031"):
        exact_acceptance(car, lambda obs: 0)
    for bad in (lambda obs: np.full(len(obs["env"]), 99), lambda obs: np.ones((3, 3))):
        with pytest.raises(GymArgumentError, match="G032"):
            exact_acceptance(env, bad)


def test_acceptance_log_records_a_curve() -> None:
    log = AcceptanceLog("reach", every=10, target=0.5)
    assert log.record(0, lambda obs: np.full(len(obs["env"]), 8)) == 0.0
    assert not log.due(9) and log.due(10) and not log.reached
    with pytest.raises(GymArgumentError, match="G033"):
        AcceptanceLog("reach", every=0)


def test_the_sb3_callback_logs_keeps_the_best_and_stops_at_a_target(tmp_path: Any) -> None:
    sb3 = sb3_or_skip()
    from stable_baselines3.common.logger import configure

    from sadsl.gym.sb3 import ExactAcceptanceCallback

    env = gym.make("sadsl/Reach-v0", gamma=0.99)
    model = sb3.PPO("MultiInputPolicy", env, n_steps=64, batch_size=64, n_epochs=1, seed=0)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    callback = ExactAcceptanceCallback(env, every=64, best_model_path=tmp_path / "best.zip")
    model.learn(total_timesteps=256, callback=callback)
    assert callback.log.steps[0] == 0 and len(callback.log.steps) >= 4
    assert "eval/exact_acceptance" in (tmp_path / "progress.csv").read_text()
    assert (tmp_path / "best.zip").exists()
    callback.restore_best()
    assert exact_acceptance(env, model) == callback.log.best
    stop = ExactAcceptanceCallback(env, every=64, target=0.0)
    model.learn(total_timesteps=256, callback=stop)
    assert stop.log.steps == [model.num_timesteps - 1] or len(stop.log.steps) == 1


def test_exact_acceptance_and_the_callback_module_import_no_torch_or_sb3() -> None:
    import subprocess
    import sys

    code = (
        "import sys\n"
        "sys.modules['stable_baselines3'] = None  # as if not installed\n"
        "import numpy as np, sadsl, sadsl.gym\n"
        "v = sadsl.exact_acceptance('reach', lambda obs: np.full(len(obs['env']), 8))\n"
        "import sadsl.gym.sb3 as m\n"
        "assert not {'torch', 'stable_baselines3'} & {k for k, v in sys.modules.items() if v}\n"
        "try:\n"
        "    m.ExactAcceptanceCallback('reach')\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "pip install stable-baselines3" in done.stdout
