"""SpecWrapper: a Gymnasium env times a spec's automaton, with shaped rewards (SEMANTICS.md 6).

The wrapper is the product MDP of SEMANTICS.md D6.1-D6.3 built on the fly:

* reset reads the first observation, ``q0 = delta(q_init, v(s0))`` (D6.2);
* a step reads the *next* observation, ``q' = delta(q, v(s'))`` (D6.1);
* entering the accepting sink terminates the episode (D6.3), and so does the rejecting sink
  with ``terminate_on_reject=True``;
* the reward is the chosen method's shaping (:mod:`sadsl.gym.shaping`, the same formula as
  the grid backend), with ``P' = P_fail`` on every termination that is not acceptance:
  the inner env's own termination and its truncation (a ``TimeLimit`` *inside* the wrapper,
  as ``gym.make`` builds it), SEMANTICS.md 5.3.

When every variable is an int and the spec has dense tables, a step is two table lookups;
otherwise (real variables) ``delta`` and ``Phi`` are evaluated exactly from the guards.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, SupportsFloat, TypeAlias

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import RecordConstructorArgs

from ..api import load
from ..compile import CompiledSpec, compile_spec
from ..ir import Spec
from .shaping import DEFAULTS, Shaping
from .valuation import Reader, ValuationFn

__all__ = ["SpecLike", "SpecWrapper"]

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


def _flat_index(space: gym.Space[Any]) -> tuple[int, Callable[[Any], int]]:
    """``(n, index)``: the size of a Discrete or MultiDiscrete space and obs -> 0..n-1."""
    if isinstance(space, spaces.Discrete):
        start = int(space.start)
        return int(space.n), lambda obs: int(obs) - start
    if isinstance(space, spaces.MultiDiscrete) and space.nvec.ndim == 1:
        nvec = tuple(int(n) for n in space.nvec)
        lo = np.asarray(getattr(space, "start", 0), dtype=np.int64)
        return math.prod(nvec), lambda obs: int(
            np.ravel_multi_index(tuple(np.asarray(obs, dtype=np.int64) - lo), nvec)
        )
    raise ValueError(
        f"flatten=True needs a Discrete or 1-D MultiDiscrete observation space, got {space}; "
        "use the Dict observation (flatten=False)"
    )


class SpecWrapper(
    gym.Wrapper[WrappedObs, Any, Any, Any],
    RecordConstructorArgs,
):
    """Run ``spec``'s automaton on ``env``'s observations; pay the shaped reward.

    * ``spec``: a ``.sa`` path, a parsed :class:`sadsl.Spec` or a :class:`CompiledSpec`.
    * ``valuation``: ``obs -> {variable: number}`` for exactly the spec's variables, each in
      its domain (a :class:`~sadsl.gym.ValuationError` names the offending variable).
      Default: ``env.unwrapped.valuation`` if the env defines one (:class:`GridWorldEnv`).
    * ``reward``: ``"symbolic"`` (paper eq. 5), ``"sparse"`` (d_max on entering acceptance)
      or ``"lavaei"`` (Lavaei et al. 2020); ``d_max``, ``reward_scale`` (c), ``discount``
      (gamma of the shaping term), ``kappa``, ``failure_potential`` (``"zero"`` or
      ``"reject"``): as in :class:`sadsl.rl.TrainConfig`, with its defaults.
    * ``terminate_on_reject``: also end the episode on entering the rejecting sink.
    * ``flatten``: with a ``Discrete(n)`` env observation space, observe the product state
      ``q * n + obs`` in ``Discrete(n * n_locations)`` (for tabular agents; a
      ``MultiDiscrete`` observation is first raveled in C order); otherwise the
      observation is ``{"env": obs, "location": q}`` in a ``Dict`` space.

    ``info`` holds the inner env's info plus ``is_success`` (the location is accepting),
    ``location`` (its name), ``location_index``, ``phi`` (the symbolic potential Phi(s, q),
    SEMANTICS.md D3), ``shaping_potential`` (the method's P(s, q)) and ``env_reward`` (the
    inner env's reward, which the wrapper replaces); after reset also ``accepted_at_reset``.
    The inner env's reward is not used: the spec is the objective.
    """

    def __init__(
        self,
        env: gym.Env[Any, Any],
        spec: SpecLike,
        *,
        valuation: ValuationFn | None = None,
        reward: str = "symbolic",
        flatten: bool = False,
        d_max: float = DEFAULTS.d_max,
        reward_scale: float = DEFAULTS.reward_scale,
        discount: float = DEFAULTS.discount,
        kappa: float = DEFAULTS.kappa,
        failure_potential: str = DEFAULTS.failure_potential,
        terminate_on_reject: bool = DEFAULTS.terminate_on_reject,
    ) -> None:
        RecordConstructorArgs.__init__(
            self,
            spec=spec,
            valuation=valuation,
            reward=reward,
            flatten=flatten,
            d_max=d_max,
            reward_scale=reward_scale,
            discount=discount,
            kappa=kappa,
            failure_potential=failure_potential,
            terminate_on_reject=terminate_on_reject,
            _disable_deepcopy=True,
        )
        gym.Wrapper.__init__(self, env)
        self.compiled = _compiled(spec)
        objective = dataclasses.replace(
            DEFAULTS,
            d_max=d_max,
            reward_scale=reward_scale,
            discount=discount,
            kappa=kappa,
            failure_potential=failure_potential,  # type: ignore[arg-type]
        )
        self.shaping = Shaping.of(self.compiled, reward, objective)
        self.terminate_on_reject = bool(terminate_on_reject)
        self.valuation = self._valuation_fn(env, valuation)
        self._reader = Reader(self.compiled)
        c = self.compiled
        if c.next_table is not None and c.potential is not None:
            self._next: list[int] | None = c.next_table.reshape(-1).tolist()
            self._phi: list[float] | None = c.potential.reshape(-1).tolist()
        else:
            self._next = self._phi = None
        self.flatten = bool(flatten)
        inner = env.observation_space
        if self.flatten:
            self._n_env, self._index = _flat_index(inner)
            self.observation_space = spaces.Discrete(self._n_env * c.n_locations)
        else:
            self.observation_space = spaces.Dict(
                {"env": inner, "location": spaces.Discrete(c.n_locations)}
            )
        self.location: int = c.initial
        self.phi: float = 0.0
        self._p = 0.0

    # -- Gymnasium API ----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[WrappedObs, dict[str, Any]]:
        """Reset the env and read its first observation: ``q0 = delta(q_init, v(s0))``."""
        obs, inner_info = self.env.reset(seed=seed, options=options)
        q, phi = self._read(self.compiled.initial, obs)
        self.location, self.phi = q, phi
        self._p = self.shaping.potential(q, phi)
        info = self._info(inner_info, 0.0)
        info["accepted_at_reset"] = q == self.compiled.accepting
        return self._observe(obs, q), info

    def step(self, action: Any) -> tuple[WrappedObs, float, bool, bool, dict[str, Any]]:
        """One product transition; the guard is read on the next observation (D6.1)."""
        obs, env_reward, env_terminated, env_truncated, inner_info = self.env.step(action)
        q_prev = self.location
        q, phi = self._read(q_prev, obs)
        acc = self.compiled.accepting
        accepting = q == acc
        rejected = q == self.compiled.rejecting
        terminated = bool(env_terminated) or accepting or (self.terminate_on_reject and rejected)
        truncated = bool(env_truncated)
        p_next = self.shaping.potential(q, phi)
        r = self.shaping.reward(
            self._p,
            p_next,
            entered=accepting and q_prev != acc,
            accepting=accepting,
            done=terminated or truncated,
        )
        self.location, self.phi, self._p = q, phi, p_next
        return self._observe(obs, q), r, terminated, truncated, self._info(inner_info, env_reward)

    # -- helpers ----------------------------------------------------------------------------
    @property
    def location_name(self) -> str:
        """The name of the current automaton location."""
        return self.compiled.locations[self.location]

    @staticmethod
    def _valuation_fn(env: gym.Env[Any, Any], valuation: ValuationFn | None) -> ValuationFn:
        if valuation is not None:
            if not callable(valuation):
                raise TypeError(f"valuation must be a function obs -> dict, got {valuation!r}")
            return valuation
        own = getattr(env.unwrapped, "valuation", None)
        if callable(own):
            fn: ValuationFn = own
            return fn
        raise TypeError(
            f"SpecWrapper needs valuation=fn mapping an observation of {env.unwrapped} to "
            "{variable: number} for the spec's variables (the env defines no valuation())"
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
        if self.flatten:
            return np.int64(q * self._n_env + self._index(obs))
        return {"env": obs, "location": np.int64(q)}

    def _info(self, inner: dict[str, Any], env_reward: SupportsFloat) -> dict[str, Any]:
        q = self.location
        return {
            **inner,
            "is_success": q == self.compiled.accepting,
            "location": self.compiled.locations[q],
            "location_index": q,
            "phi": self.phi,
            "shaping_potential": self._p,
            "env_reward": float(env_reward),
        }
