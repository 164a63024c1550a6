"""N copies of a finite MDP times a spec, stepped in one numpy call over the dense tables.

:class:`SpecVectorEnv` is exactly ``SyncVectorEnv`` over N :class:`SpecWrapper`-wrapped
:class:`FiniteMDPEnv` copies with a ``TimeLimit`` inside (Gymnasium's ``NEXT_STEP``
autoreset): the same spaces, observations, rewards, flags and ``info`` arrays, step for
step, for the same seeds (``reset(seed=s)`` seeds copy ``i`` with ``s + i``).  Each copy
keeps its own ``numpy`` Generator, read in blocks: a Generator's ``random(n)`` is its next
``n`` single draws, so the copies consume their streams exactly as the single envs do (one
uniform per step, one per reset when the MDP has several start states).

The tables are the product's (:func:`sadsl.rl.product.spec_on_states`): ``delta[q, s]``,
``Phi(s, q)`` and the method's potential ``P(s, q)`` on every state, the MDP's successor
and cumulative-probability tables.  ``gym.make_vec("sadsl/Sequential-v0", num_envs=N,
vectorization_mode="vector_entry_point", gamma=0.99)`` builds a :class:`TaskVectorEnv`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from ..compile import CompiledSpec
from ..rl.envs import FiniteMDP
from ..rl.product import spec_on_states
from .envs import FiniteMDPEnv
from .options import (
    check_horizon,
    check_num_envs,
    check_vector_memory,
    fail,
    unknown_keywords,
)
from .task_envs import SpecValuation, TaskEnv, task_keywords
from .wrapper import SpecWrapper

__all__ = ["SpecVectorEnv", "TaskVectorEnv"]

_BLOCK = 256  # uniforms drawn per copy at a time


class SpecVectorEnv(VectorEnv[Any, Any, Any]):
    """``num_envs`` copies of ``SpecWrapper(TimeLimit(FiniteMDPEnv(mdp), horizon), compiled,
    **wrapper_kwargs)`` (the module docstring); ``wrapper_kwargs`` are the wrapper's
    (``gamma`` required, ``timeout``, ``observe_time``, ``reward``, ``flatten``, ...)."""

    metadata: dict[str, Any] = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": [],
    }

    def __init__(
        self,
        mdp: FiniteMDP,
        compiled: CompiledSpec,
        num_envs: int,
        *,
        horizon: int,
        observation: str = "state",
        **wrapper_kwargs: Any,
    ) -> None:
        self.num_envs = check_num_envs(num_envs)
        check_vector_memory(self.num_envs)
        check_horizon(horizon, None, None)
        base = FiniteMDPEnv(mdp, observation=observation)  # type: ignore[arg-type]
        valuation = SpecValuation(base, compiled.variables)
        single = SpecWrapper(
            gym.wrappers.TimeLimit(base, horizon), compiled, valuation=valuation, **wrapper_kwargs
        )
        self.mdp, self.compiled, self.horizon = mdp, compiled, int(horizon)
        self.single = single  # the one-env oracle the tests compare against
        self.single_observation_space = single.observation_space
        self.single_action_space = base.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._tables(base, single)
        n = self.num_envs
        self._s = np.zeros(n, dtype=np.int64)
        self._q = np.zeros(n, dtype=np.int64)
        self._t = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._buffer = np.zeros((n, _BLOCK))
        self._used = np.full(n, _BLOCK, dtype=np.int64)

    def _tables(self, base: FiniteMDPEnv, single: SpecWrapper) -> None:
        mdp, c, shaping = self.mdp, self.compiled, single.shaping
        self._delta, self._phi = spec_on_states(c, mdp)
        pots = shaping.potentials
        loc = np.asarray(pots.location, dtype=np.float64)[:, None]
        if pots.phi_weight:
            self._pot = loc + pots.phi_weight * self._phi
        else:
            self._pot = np.broadcast_to(loc, self._phi.shape).copy()
        self._succ, self._cum = mdp.successors, mdp.cumulative
        self._terminal = mdp.terminal
        self._starts = mdp.start_states
        self._start_cum = np.cumsum(mdp.start[self._starts])
        self._names = np.array(c.locations, dtype=object)
        self._eta = np.asarray(c.eta, dtype=np.float64)
        states = range(mdp.n_states)
        if base.observation_mode == "state":
            self._env_obs: NDArray[np.int64] = np.arange(mdp.n_states, dtype=np.int64)
        else:
            self._env_obs = np.stack([base._obs_of(s) for s in states])
        index = single._index
        self._env_index = (
            np.array([index(self._env_obs[s]) for s in states], dtype=np.int64)
            if index is not None
            else None
        )
        self._flat_n = single._n_env
        self._shaping = shaping
        self._timeout, self._observe_time = single.timeout, single.observe_time
        self._tor = single.terminate_on_reject

    # -- randomness ---------------------------------------------------------------------------
    def _uniforms(self, envs: NDArray[np.int64]) -> NDArray[np.float64]:
        """The next uniform of each copy in ``envs`` (its Generator's next draw)."""
        for i in envs[self._used[envs] >= _BLOCK].tolist():
            rng = self._rngs[i]
            if rng is None:
                rng = self._rngs[i] = seeding.np_random(None)[0]
            self._buffer[i] = rng.random(_BLOCK)
            self._used[i] = 0
        u = self._buffer[envs, self._used[envs]]
        self._used[envs] += 1
        return u

    def _start(self, envs: NDArray[np.int64]) -> None:
        if len(self._starts) == 1:
            self._s[envs] = self._starts[0]
        else:
            u = self._uniforms(envs)
            k = (u[:, None] >= self._start_cum[None, :-1]).sum(axis=1)
            self._s[envs] = self._starts[k]
        self._q[envs] = self._delta[self.compiled.initial, self._s[envs]]
        self._t[envs] = 0

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset every copy (``seed``: an int seeds copy i with seed + i, or one per copy)."""
        if self.closed:
            raise fail("G022", "reset() after close()", "make a new env")
        if options:
            raise fail("G019", f"SpecVectorEnv.reset takes no options, got {options!r}")
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else seed
            if len(seeds) != self.num_envs:
                raise fail("G019", f"{len(seeds)} seeds for {self.num_envs} environments")
            for i, s in enumerate(seeds):
                if s is not None:
                    self._rngs[i] = seeding.np_random(s)[0]
                    self._used[i] = _BLOCK
        every = np.arange(self.num_envs)
        self._start(every)
        self._autoreset[:] = False
        infos = self._infos(every, np.zeros(self.num_envs), every)
        return self._observe(), infos

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        """One step of every copy; a copy that ended last step resets instead (NEXT_STEP)."""
        if self.closed:
            raise fail("G022", "step() after close()", "make a new env")
        a = _actions(actions, self.num_envs)
        if (a < 0).any() or (a >= self.mdp.n_actions).any():
            raise fail("G019", f"actions must be in 0..{self.mdp.n_actions - 1}, got {a.tolist()}")
        resetting = np.flatnonzero(self._autoreset)
        live = np.flatnonzero(~self._autoreset)
        n = self.num_envs
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        env_reward = np.zeros(n)
        if resetting.size:
            self._start(resetting)
        if live.size:
            s, q = self._s[live], self._q[live]
            u = self._uniforms(live)
            al = a[live]
            k = (u[:, None] >= self._cum[s, al, :-1]).sum(axis=1)
            s2 = self._succ[s, al, k]
            q2 = self._delta[q, s2]
            sh = self._shaping
            acc = q2 == self.compiled.accepting
            term = self._terminal[s2] | acc
            if self._tor and self.compiled.rejecting is not None:
                term |= q2 == self.compiled.rejecting
            t2 = self._t[live] + 1
            timed_out = t2 >= self.horizon
            trunc = timed_out
            if self._timeout == "terminate":
                term, trunc = term | timed_out, np.zeros_like(timed_out)
            failed = term & ~acc
            nxt = np.where(
                acc, sh.accept_potential, np.where(failed, sh.fail_potential, self._pot[q2, s2])
            )
            entered = acc & (q != self.compiled.accepting)
            rewards[live] = np.where(entered, sh.d_max, 0.0) + sh.scale * (
                self._pot[q, s] - sh.discount * nxt
            )
            terminated[live], truncated[live] = term, trunc
            self._s[live], self._q[live], self._t[live] = s2, q2, t2
        self._autoreset = terminated | truncated
        infos = self._infos(np.arange(n), env_reward, resetting)
        return self._observe(), rewards, terminated, truncated, infos

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: the copies are arrays."""

    # -- helpers ----------------------------------------------------------------------------
    def _observe(self) -> Any:
        s, q = self._s, self._q
        t = self._t if self._observe_time else np.zeros_like(self._t)
        if self._env_index is not None:
            return (t * self.compiled.n_locations + q) * self._flat_n + self._env_index[s]
        out = {"env": self._env_obs[s], "location": q.copy()}
        if self._observe_time:
            out["time"] = t.copy()
        return out

    def _infos(
        self, envs: NDArray[np.int64], env_reward: NDArray[np.float64], reset: NDArray[np.int64]
    ) -> dict[str, Any]:
        """The ``info`` arrays ``SyncVectorEnv`` builds from the copies' dicts."""
        s, q = self._s, self._q
        every = np.ones(self.num_envs, dtype=bool)
        values: dict[str, Any] = {
            "is_success": q == self.compiled.accepting,
            "location": self._names[q],
            "location_index": q.copy(),
            "eta": self._eta[q],
            "phi": self._phi[q, s],
            "potential": self._pot[q, s],
            "env_reward": env_reward,
            "time": self._t.copy(),
        }
        infos: dict[str, Any] = {}
        for key, value in values.items():
            infos[key], infos[f"_{key}"] = value, every
        if reset.size:
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[reset] = True
            accepted = np.zeros(self.num_envs, dtype=bool)
            accepted[reset] = q[reset] == self.compiled.accepting
            infos["accepted_at_reset"], infos["_accepted_at_reset"] = accepted, mask
        return infos


def _actions(actions: Any, n: int) -> NDArray[np.int64]:
    """``actions`` as ``n`` integers (G019: None, floats, a wrong count), as the single
    env's ``Discrete`` space refuses ``2.5``."""
    a = np.asarray(actions) if actions is not None else None
    if a is None or a.dtype.kind not in "iu":
        kind = "None" if a is None else f"an array of {a.dtype}"
        raise fail(
            "G019",
            f"actions must be {n} integers, got {kind}",
            "pass one integer action per copy, e.g. env.action_space.sample()",
        )
    if a.shape != (n,):
        raise fail(
            "G019",
            f"actions must be {n} integers (shape ({n},)), got shape {a.shape}",
            "pass one integer action per copy, e.g. env.action_space.sample()",
        )
    return a.astype(np.int64, copy=False)


class TaskVectorEnv(SpecVectorEnv):
    """The ``vector_entry_point`` of the registered ids: a task's finite MDP and objective
    (the keywords of ``gym.make("sadsl/...")``; unset objective keywords come from the
    task's ``[train]``, ``horizon`` from the task)."""

    def __init__(self, num_envs: int, task: str | Path, **kwargs: Any) -> None:
        if "max_episode_steps" in kwargs:
            raise fail(
                "G013",
                "max_episode_steps is not a keyword of the sadsl task envs",
                "pass horizon= (the spec wrapper then sees the time-out)",
            )
        unknown_keywords(kwargs, task_keywords(), "a sadsl vector env")
        render_mode = kwargs.pop("render_mode", None)
        if render_mode is not None:
            raise fail(
                "G011",
                f"the vector env renders nothing: render_mode must be None, got {render_mode!r}",
                f"render one env instead: gym.make(id, render_mode={render_mode!r})",
            )
        horizon = kwargs.pop("horizon", None)
        observation = kwargs.pop("observation", "state")
        env = TaskEnv(task, observation=observation, **kwargs)
        super().__init__(
            env.mdp,
            env.compiled,
            num_envs,
            horizon=env.task.horizon if horizon is None else horizon,
            observation=observation,
            **env.objective,
        )
        self.task = env.task
