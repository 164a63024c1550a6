"""The exact acceptance probability of any policy on a Gymnasium env with a finite MDP.

:func:`exact_evaluation` finds the :class:`SpecWrapper` in ``env`` (``gym.make("sadsl/...")``
or ``SpecWrapper(env, spec)`` over a :class:`FiniteMDPEnv` or a toy-text env with a
transition table ``P``), builds the product tables of its MDP and automaton exactly as the
wrapper steps them (its valuation, its horizon, its termination), shows the policy every
observation the wrapper can produce in one batch, and solves the product for that policy
(:func:`sadsl.rl.learners.policy_eval.policy_values`, SEMANTICS.md 7.3): no sampling.

``policy`` (:mod:`sadsl.gym.policies`) is a Stable-Baselines3 model, a callable from a batch
of the wrapper's observations to actions or to action distributions, or a table indexed by
a ``Discrete`` observation.  Observation wrappers outside the spec wrapper are applied to
each observation; a ``TimeLimit`` outside it shortens the horizon.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from ..rl.envs import FiniteMDP
from ..rl.envs.toytext import from_transition_table
from ..rl.learners.policy_eval import Rewards, policy_values
from ..rl.learners.tables import product_tables
from ..rl.product import Product
from .envs import FiniteMDPEnv
from .options import fail
from .policies import Policy, action_table
from .task_envs import make_task_env
from .wrapper import SpecWrapper

__all__ = ["ExactEvaluation", "exact_acceptance", "exact_evaluation"]


@dataclass(frozen=True)
class ExactEvaluation:
    """The exact value of one policy (:func:`exact_evaluation`).

    * ``acceptance``: the probability that an episode is accepted (the automaton enters its
      accepting sink) within ``horizon`` steps;
    * ``shaped_return``: the expected return of the wrapper's reward, discounted by
      ``discount``; ``unshaped_return``: the same of the task reward alone (``d_max`` on
      entering acceptance, the ``sparse`` reward);
    * ``values[t, q, s]``: the acceptance probability of an episode in env state ``s`` and
      location ``q`` (``locations[q]``) at time ``t``, for plotting.
    """

    acceptance: float
    shaped_return: float
    unshaped_return: float
    values: NDArray[np.float64]
    discount: float
    horizon: int
    locations: tuple[str, ...]

    def __float__(self) -> float:
        return self.acceptance


def exact_acceptance(
    env: gym.Env[Any, Any] | str | Path,
    policy: Policy,
    *,
    deterministic: bool = True,
    horizon: int | None = None,
) -> float:
    """The exact probability that ``policy`` is accepted on ``env`` within the horizon
    (:func:`exact_evaluation`; ``env`` may also be a task name or a task ``.toml``)."""
    return exact_evaluation(env, policy, deterministic=deterministic, horizon=horizon).acceptance


def exact_evaluation(
    env: gym.Env[Any, Any] | str | Path,
    policy: Policy,
    *,
    deterministic: bool = True,
    horizon: int | None = None,
    discount: float | None = None,
) -> ExactEvaluation:
    """Acceptance probability, expected returns and the value table of ``policy`` on
    ``env`` (module docstring), exactly.

    * ``env``: a Gymnasium env with a :class:`SpecWrapper` inside, or a task name or path
      (then ``gym.make``'s env of the task with the task's discount);
    * ``deterministic``: an SB3 model's ``predict(obs, deterministic=True)``; with False,
      the action distribution of its policy (PPO, A2C);
    * ``horizon``: the episode length, when the env has none (default: the wrapper's, or a
      shorter ``TimeLimit`` outside it);
    * ``discount``: of the returns (default: the wrapper's ``gamma``; 1.0 gives the mean
      undiscounted episode return that SB3 logs).
    """
    if isinstance(env, str | Path):
        env = make_task_env(env, gamma=task_discount(env))
    wrapper, outer, limit = _find_wrapper(env)
    steps = _horizon(wrapper, limit, horizon)
    mdp, obs_of = _finite_mdp(wrapper)
    product = _product(wrapper, mdp, obs_of, steps)
    tables = product_tables(product)
    observations = _observations(wrapper, product, obs_of, steps)
    for w in outer:
        observations = _map(w, observations)
    n_times = steps if wrapper.observe_time else 1
    table = action_table(policy, observations, mdp.n_actions, deterministic)
    table = table.reshape(n_times, product.n_states, *table.shape[1:])
    ends = product.fails(wrapper.terminate_on_reject)
    shaping = wrapper.shaping.on(product)  # the record the grid backend's learners read
    rewards = Rewards.of(
        shaping,
        shaping.discount if discount is None else float(discount),
        terminal_timeout=wrapper.timeout == "terminate" and steps == wrapper.horizon,
    )
    result = policy_values(tables, table, ends=ends, rewards=rewards)
    values = result.values.reshape(steps, product.n_locations, mdp.n_states)
    return ExactEvaluation(
        result.acceptance,
        result.shaped_return,
        result.unshaped_return,
        values,
        rewards.discount,
        steps,
        wrapper.compiled.locations,
    )


def task_discount(task: str | Path) -> float:
    """The discount of a task's ``[train]`` (the ``gamma`` of its env here)."""
    from ..rl.tasks import find_task
    from .task_envs import _load

    return float(_load(str(find_task(task))).train.discount)


def _find_wrapper(
    env: gym.Env[Any, Any],
) -> tuple[SpecWrapper, list[gym.ObservationWrapper[Any, Any, Any]], int | None]:
    """The spec wrapper, the observation wrappers outside it (innermost first) and the
    shortest ``TimeLimit`` outside it."""
    outer: list[gym.ObservationWrapper[Any, Any, Any]] = []
    limit: int | None = None
    current: Any = env
    while isinstance(current, gym.Wrapper):
        if isinstance(current, SpecWrapper):
            return current, outer[::-1], limit
        if isinstance(current, gym.wrappers.TimeLimit):
            m = int(current._max_episode_steps)
            limit = m if limit is None else min(limit, m)
        elif isinstance(current, gym.ObservationWrapper):
            outer.append(current)
        current = current.env
    raise fail(
        "G030",
        f"exact acceptance needs a sadsl.gym.SpecWrapper inside the env, got {env}",
        "use gym.make('sadsl/...', gamma=...) or wrap your env: SpecWrapper(env, spec, ...)",
    )


def _horizon(wrapper: SpecWrapper, outer: int | None, given: int | None) -> int:
    found = [h for h in (wrapper.horizon, outer) if h is not None]
    steps = given if given is not None else (min(found) if found else None)
    if steps is None:
        raise fail(
            "G009",
            "exact acceptance needs the episode length, and the env has no TimeLimit",
            "pass horizon=, or put a TimeLimit inside the wrapper",
        )
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise fail("G009", f"horizon must be a positive integer, got {steps!r}")
    return steps


def _finite_mdp(wrapper: SpecWrapper) -> tuple[FiniteMDP, list[Any]]:
    """The MDP under the wrapper and the env observation of each of its states."""
    base = wrapper.env.unwrapped
    if isinstance(base, FiniteMDPEnv):
        return base.mdp, [base._obs_of(s) for s in range(base.mdp.n_states)]
    table = getattr(base, "P", None)
    obs, act = base.observation_space, base.action_space
    if isinstance(table, dict) and isinstance(obs, spaces.Discrete):
        if not isinstance(act, spaces.Discrete):
            raise fail("G031", f"{base}: exact acceptance needs a Discrete action space")
        n, start = int(obs.n), int(obs.start)
        dist = getattr(base, "initial_state_distrib", None)
        if dist is None or np.shape(dist) != (n,):
            raise fail("G031", f"{base} has a table P but no initial_state_distrib")
        mdp = from_transition_table(
            table, n, int(act.n), start=np.asarray(dist, dtype=np.float64), name=str(base)
        )
        return mdp, [np.int64(s + start) for s in range(n)]
    raise fail(
        "G031",
        f"exact acceptance needs a finite MDP under the spec wrapper; {base} is not a "
        "sadsl FiniteMDPEnv and has no transition table P over a Discrete space",
        "wrap a FiniteMDPEnv (sadsl.finite_mdp) or a toy-text env (FrozenLake, Taxi, ...)",
    )


def _product(wrapper: SpecWrapper, mdp: FiniteMDP, obs_of: list[Any], horizon: int) -> Product:
    """The product of the MDP and the automaton as the wrapper reads them: ``delta[q, s]``
    and ``Phi(s, q)`` from the wrapper's own valuation of each state's observation (the
    dense tables where the wrapper uses them, else the guards, exactly)."""
    c, reader = wrapper.compiled, wrapper._reader
    n_loc = c.n_locations
    delta = np.empty((n_loc, mdp.n_states), dtype=np.int64)
    phi = np.empty((n_loc, mdp.n_states))
    dense = c.next_table is not None and c.potential is not None and wrapper._next is not None
    for s, obs in enumerate(obs_of):
        point = reader.point(wrapper.valuation(obs), obs)
        if dense and c.next_table is not None and c.potential is not None:
            cell = reader.cell(point)
            delta[:, s] = c.next_table.reshape(n_loc, -1)[:, cell]
            phi[:, s] = c.potential.reshape(n_loc, -1)[:, cell]
            continue
        values = dict(zip(reader.names, point, strict=True))
        for q in range(n_loc):
            delta[q, s], phi[q, s] = c.step(q, values), c.potential_at(q, values)
    s0 = mdp.start_states
    starts = (delta[c.initial, s0] * mdp.n_states + s0).astype(np.int64)
    return Product(c, mdp, horizon, delta, phi, starts, mdp.start[s0].copy())


def _observations(wrapper: SpecWrapper, product: Product, obs_of: list[Any], horizon: int) -> Any:
    """Every observation the wrapper can show, as one batch: time-major, then product
    state ``q * n_env_states + s``."""
    n_env, n_loc = product.n_env_states, product.n_locations
    times = np.arange(horizon if wrapper.observe_time else 1, dtype=np.int64)
    t = np.repeat(times, n_loc * n_env)
    q = np.tile(np.repeat(np.arange(n_loc, dtype=np.int64), n_env), len(times))
    s = np.tile(np.arange(n_env, dtype=np.int64), n_loc * len(times))
    t_obs = np.minimum(t, wrapper._n_times - 1)
    if wrapper._index is not None:
        index = np.array([wrapper._index(o) for o in obs_of], dtype=np.int64)
        return (t_obs * n_loc + q) * wrapper._n_env + index[s]
    env_obs = np.stack([np.asarray(o) for o in obs_of])[s]
    out: dict[str, Any] = {"env": env_obs, "location": q}
    if wrapper.observe_time:
        out["time"] = t_obs
    return out


def _map(wrapper: gym.ObservationWrapper[Any, Any, Any], batch: Any) -> Any:
    """An outer observation wrapper applied to each observation of a batch."""
    if isinstance(batch, dict):
        n = len(next(iter(batch.values())))
        items = [{k: v[i] for k, v in batch.items()} for i in range(n)]
    else:
        items = list(batch)
    mapped = [wrapper.observation(o) for o in items]
    if isinstance(mapped[0], dict):
        return {k: np.stack([m[k] for m in mapped]) for k in mapped[0]}
    return np.stack([np.asarray(m) for m in mapped])
