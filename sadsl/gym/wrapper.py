"""SpecWrapper: a Gymnasium env times a spec's automaton, with shaped rewards (SEMANTICS.md 6).

The wrapper is the product MDP of SEMANTICS.md D6.1-D6.3 built on the fly:

* reset reads the first observation, ``q0 = delta(q_init, v(s0))`` (D6.2);
* a step reads the *next* observation, ``q' = delta(q, v(s'))`` (D6.1);
* entering the accepting sink terminates the episode (D6.3), and so does the rejecting sink
  with ``terminate_on_reject=True``;
* the reward is the chosen method's shaping (:mod:`sadsl.gym.shaping`, the same formula as
  the grid backend) with the learner's ``gamma``, and the time-out follows ``timeout``:

  - ``"truncate"``: ``truncated=True`` and the ordinary reward ``R + c (P(x) - gamma P(x'))``
    with the real next state, for learners that bootstrap on truncation (SB3, CleanRL,
    RLlib): the shaping stays potential-based for their discounted objective;
  - ``"terminate"``: ``terminated=True`` with ``P' = P_fail`` (SEMANTICS.md 5.3) and the step
    count in the observation: the exact finite-horizon product in ``(t, s, q)``.

  The time-out is a ``TimeLimit`` inside the wrapper (``gym.make`` adds one) or ``horizon=``;
  any truncation of the inner env counts as the time-out.

When every variable is an int and the spec has dense tables, a step is two table lookups;
otherwise (real variables) ``delta`` and ``Phi`` are evaluated exactly from the guards.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, SupportsFloat, TypeAlias

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import RecordConstructorArgs

from ..checks.stages import load
from ..compile import CompiledSpec, compile_spec
from ..ir import Spec
from .options import (
    Timeout,
    check_flag,
    check_gamma,
    check_horizon,
    check_observe_time,
    check_timeout,
    fail,
)
from .shaping import DEFAULTS, gym_shaping
from .valuation import Reader, ValuationFn

__all__ = ["FlatIndex", "SpecLike", "SpecWrapper", "inner_time_limit"]

SpecLike: TypeAlias = str | Path | Spec | CompiledSpec
WrappedObs: TypeAlias = dict[str, Any] | np.int64


def _compiled(spec: SpecLike) -> CompiledSpec:
    if isinstance(spec, CompiledSpec):
        return spec
    if isinstance(spec, Spec):
        return compile_spec(spec)
    if isinstance(spec, str | Path):
        return compile_spec(load(spec))
    raise TypeError(
        f"spec must be a path to a .sa file, a sadsl.Spec or a CompiledSpec, got {type(spec)!r}"
    )


class FlatIndex:
    """``obs -> 0..n-1`` for a Discrete or 1-D MultiDiscrete space (C order); picklable."""

    def __init__(self, space: gym.Space[Any]) -> None:
        if isinstance(space, spaces.Discrete):
            self.n, self.start, self.nvec = int(space.n), int(space.start), None
        elif isinstance(space, spaces.MultiDiscrete) and space.nvec.ndim == 1:
            self.nvec = tuple(int(n) for n in space.nvec)
            self.n, self.start = math.prod(self.nvec), 0
            self.lo = np.asarray(getattr(space, "start", 0), dtype=np.int64)
        else:
            raise fail(
                "G016",
                "flatten=True needs a Discrete or 1-D MultiDiscrete observation space, "
                f"got {space}",
                "use the Dict observation (flatten=False)",
            )

    def __call__(self, obs: Any) -> int:
        if self.nvec is None:
            return int(obs) - self.start
        index = tuple(np.asarray(obs, dtype=np.int64) - self.lo)
        return int(np.ravel_multi_index(index, self.nvec))


def inner_time_limit(env: gym.Env[Any, Any]) -> int | None:
    """``max_episode_steps`` of the outermost ``TimeLimit`` inside ``env``, if any."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, gym.wrappers.TimeLimit):
            return int(env._max_episode_steps)
        env = env.env
    return None


class SpecWrapper(
    gym.Wrapper[WrappedObs, Any, Any, Any],
    RecordConstructorArgs,
):
    """Run ``spec``'s automaton on ``env``'s observations; pay the shaped reward.

    * ``spec``: a ``.sa`` path, a parsed :class:`sadsl.Spec` or a :class:`CompiledSpec`.
    * ``gamma`` (required): the learner's discount factor, the shaping's gamma (1.0 allowed).
    * ``timeout``: ``"truncate"`` (default) or ``"terminate"`` (module docstring).
    * ``observe_time``: add the step count ``t`` to the observation (default: with
      ``timeout="terminate"``, which requires it).
    * ``horizon``: end episodes after this many steps (default: the ``TimeLimit`` inside).
    * ``valuation``: ``obs -> {variable: number}`` for exactly the spec's variables, each in
      its domain (a :class:`~sadsl.gym.ValuationError` names the offending variable).
      Default: ``env.unwrapped.valuation`` if the env defines one (:class:`FiniteMDPEnv`).
      A module-level function or a picklable object keeps the wrapper picklable.
    * ``reward``: ``"symbolic"`` (paper eq. 5), ``"sparse"`` (d_max on entering acceptance)
      or ``"lavaei"`` (Lavaei et al. 2020); ``d_max``, ``reward_scale`` (c),
      ``failure_potential`` (``"zero"`` or ``"reject"``): as in :class:`sadsl.rl.TrainConfig`;
      every method's own constant (Lavaei's ``kappa``, :mod:`sadsl.rl.methods`) by name.
    * ``terminate_on_reject``: also end the episode on entering the rejecting sink.
    * ``flatten``: with a ``Discrete(n)`` env observation space, observe the product state
      ``(t * n_locations + q) * n + obs`` (``t`` only with the time) in one ``Discrete``
      (for tabular agents; a ``MultiDiscrete`` observation is first raveled in C order);
      otherwise the observation is ``{"env": obs, "location": q[, "time": t]}``.

    ``info`` (docs/gymnasium.md): the inner env's info plus ``is_success``, ``location``,
    ``location_index``, ``eta``, ``phi``, ``potential``, ``env_reward``, ``time``; after
    reset also ``accepted_at_reset``.  The inner env's reward is not used.
    """

    def __init__(
        self,
        env: gym.Env[Any, Any],
        spec: SpecLike,
        *,
        gamma: float | None = None,
        timeout: str = "truncate",
        observe_time: bool | None = None,
        horizon: int | None = None,
        valuation: ValuationFn | None = None,
        reward: str = "symbolic",
        flatten: bool = False,
        d_max: float = DEFAULTS.d_max,
        reward_scale: float = DEFAULTS.reward_scale,
        failure_potential: str = DEFAULTS.failure_potential,
        terminate_on_reject: bool = DEFAULTS.terminate_on_reject,
        **constants: float,
    ) -> None:
        RecordConstructorArgs.__init__(
            self,
            spec=spec,
            gamma=gamma,
            timeout=timeout,
            observe_time=observe_time,
            horizon=horizon,
            valuation=valuation,
            reward=reward,
            flatten=flatten,
            d_max=d_max,
            reward_scale=reward_scale,
            failure_potential=failure_potential,
            terminate_on_reject=terminate_on_reject,
            **constants,
            _disable_deepcopy=True,
        )
        gym.Wrapper.__init__(self, env)
        self.gamma = check_gamma(gamma)
        self.timeout: Timeout = check_timeout(timeout)
        self.observe_time = check_observe_time(observe_time, self.timeout)
        needs = "timeout='terminate'" if self.timeout == "terminate" else None
        needs = needs or ("observe_time=True" if self.observe_time else None)
        self._own_horizon = horizon is not None
        self.horizon = check_horizon(horizon, inner_time_limit(env), needs)
        self.compiled = _compiled(spec)
        self.shaping = gym_shaping(
            self.compiled,
            reward,
            gamma=self.gamma,
            d_max=d_max,
            reward_scale=reward_scale,
            failure_potential=failure_potential,
            constants=constants,
        )
        self.terminate_on_reject = check_flag("terminate_on_reject", terminate_on_reject)
        self.valuation = self._valuation_fn(env, valuation)
        self._reader = Reader(self.compiled)
        c = self.compiled
        if c.next_table is not None and c.potential is not None:
            self._next: list[int] | None = c.next_table.reshape(-1).tolist()
            self._phi: list[float] | None = c.potential.reshape(-1).tolist()
        else:
            self._next = self._phi = None
        self.flatten = check_flag("flatten", flatten)
        inner = env.observation_space
        n_times = self.horizon + 1 if self.observe_time and self.horizon is not None else 1
        self._n_times = n_times
        if self.flatten:
            self._index: FlatIndex | None = FlatIndex(inner)
            self._n_env = self._index.n
            self.observation_space = spaces.Discrete(self._n_env * c.n_locations * n_times)
        else:
            self._index, self._n_env = None, 0
            parts: dict[str, gym.Space[Any]] = {
                "env": inner,
                "location": spaces.Discrete(c.n_locations),
            }
            if self.observe_time:
                parts["time"] = spaces.Discrete(n_times)
            self.observation_space = spaces.Dict(parts)
        self.location: int = c.initial
        self.phi: float = 0.0
        self.time = 0
        self._p = 0.0

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[WrappedObs, dict[str, Any]]:
        """Reset the env and read its first observation: ``q0 = delta(q_init, v(s0))``."""
        obs, inner_info = self.env.reset(seed=seed, options=options)
        q, phi = self._read(self.compiled.initial, obs)
        self.location, self.phi, self.time = q, phi, 0
        self._p = self.shaping.at(q, phi)
        info = self._info(inner_info, 0.0)
        info["accepted_at_reset"] = q == self.compiled.accepting
        return self._observe(obs, q), info

    def step(self, action: Any) -> tuple[WrappedObs, float, bool, bool, dict[str, Any]]:
        """One product transition; the guard is read on the next observation (D6.1)."""
        obs, env_reward, env_terminated, env_truncated, inner_info = self.env.step(action)
        self.time += 1
        q_prev = self.location
        q, phi = self._read(q_prev, obs)
        acc = self.compiled.accepting
        accepting = q == acc
        rejected = q == self.compiled.rejecting
        terminated = bool(env_terminated) or accepting or (self.terminate_on_reject and rejected)
        timed_out = bool(env_truncated) or (
            self._own_horizon and self.horizon is not None and self.time >= self.horizon
        )
        truncated = timed_out
        if timed_out and self.timeout == "terminate":
            terminated, truncated = True, False
        p_next = self.shaping.at(q, phi)
        r = self.shaping.reward(
            self._p,
            p_next,
            entered=accepting and q_prev != acc,
            accepting=accepting,
            failed=terminated and not accepting,
        )
        self.location, self.phi, self._p = q, phi, p_next
        return self._observe(obs, q), r, terminated, truncated, self._info(inner_info, env_reward)

    def render(self) -> Any:
        """The inner env's picture with the automaton location and potential (a
        :class:`FiniteMDPEnv`), else whatever the inner env renders."""
        base = self.env.unwrapped
        picture = getattr(base, "picture", None)
        if callable(picture) and base.render_mode in ("rgb_array", "ansi"):
            return picture(self.compiled, self.location, self._caption())
        return self.env.render()

    # -- helpers ----------------------------------------------------------------------------
    @property
    def location_name(self) -> str:
        """The name of the current automaton location."""
        return self.compiled.locations[self.location]

    def _caption(self) -> str:
        return (
            f"t = {self.time}  location {self.location_name}  "
            f"phi = {self.phi:g}  potential = {self._p:g}"
        )

    @staticmethod
    def _valuation_fn(env: gym.Env[Any, Any], valuation: ValuationFn | None) -> ValuationFn:
        if valuation is not None:
            if not callable(valuation):
                raise fail("G017", f"valuation must be a function obs -> dict, got {valuation!r}")
            return valuation
        own = getattr(env.unwrapped, "valuation", None)
        if callable(own):
            fn: ValuationFn = own
            return fn
        raise fail(
            "G017",
            f"SpecWrapper needs valuation=fn mapping an observation of {env.unwrapped} to "
            "{variable: number} for the spec's variables (the env defines no valuation())",
            "define a module-level function (it keeps the wrapper picklable)",
        )

    def _read(self, q: int, obs: Any) -> tuple[int, float]:
        """``(delta(q, v(obs)), Phi(obs, delta(q, v(obs))))``."""
        point = self._reader.point(self.valuation(obs), obs)
        if self._next is not None and self._phi is not None:
            n = self._reader.n_cells
            cell = self._reader.cell(point)
            q2 = self._next[q * n + cell]
            return q2, self._phi[q2 * n + cell]
        values = dict(zip(self._reader.names, point, strict=True))
        q2 = self.compiled.step(q, values)
        return q2, self.compiled.potential_at(q2, values)

    def _observe(self, obs: Any, q: int) -> WrappedObs:
        t = min(self.time, self._n_times - 1)
        if self._index is not None:
            return np.int64((t * self.compiled.n_locations + q) * self._n_env + self._index(obs))
        out = {"env": obs, "location": np.int64(q)}
        if self.observe_time:
            out["time"] = np.int64(t)
        return out

    def _info(self, inner: dict[str, Any], env_reward: SupportsFloat) -> dict[str, Any]:
        q = self.location
        return {
            **inner,
            "is_success": q == self.compiled.accepting,
            "location": self.compiled.locations[q],
            "location_index": q,
            "eta": float(self.compiled.eta[q]),
            "phi": self.phi,
            "potential": self._p,
            "env_reward": float(env_reward),
            "time": self.time,
        }
