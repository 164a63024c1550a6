"""Counterfactual experiences of a :class:`SpecWrapper`'s steps, for off-policy learners.

Toro Icarte et al., "Reward Machines: Exploiting Reward Function Structure in RL", JAIR 73
(2022), section 4.2 (CRM): the automaton is known, so one environment step ``(s, a, s')``
is an experience of every location ``q~``: ``((s, q~), a, r~, (s', delta(q~, v(s'))))`` with
``r~`` the wrapper's own reward of that product transition (SEMANTICS.md 6: the guard is
read on the next observation) and its own end: entering acceptance (or, with
``terminate_on_reject``, rejection) terminates it, the environment's termination and the
time-out apply to every location as to the real one.  The sinks whose entering always ends
the episode (acceptance; rejection with ``terminate_on_reject``) are no sources.

:class:`CounterfactualExperiences` wraps a :class:`SpecWrapper` (e.g. ``gym.make`` of a
sadsl task id) and adds them to the step's ``info["counterfactual"]``, the real one among
them: a replay buffer stores all of them instead of the one transition (docs/counterfactual.md;
the tabular learner's ``counterfactual = true`` makes the same updates, tested).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from .wrapper import SpecWrapper, WrappedObs

__all__ = ["CounterfactualExperiences", "Experience"]


class Experience(NamedTuple):
    """One transition of location ``location`` (wrapped observations)."""

    obs: WrappedObs
    action: Any
    reward: float
    next_obs: WrappedObs
    terminated: bool
    truncated: bool
    location: int


class _LastStep(gym.Wrapper[Any, Any, Any, Any]):
    """The inner env's last observations and termination (inside the spec wrapper)."""

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self.before = self.after = obs
        self.terminated = self.truncated = False
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, r, terminated, truncated, info = self.env.step(action)
        self.before, self.after = self.after, obs
        self.terminated, self.truncated = bool(terminated), bool(truncated)
        return obs, r, terminated, truncated, info


class CounterfactualExperiences(gym.Wrapper[Any, Any, Any, Any]):
    """``env`` (a :class:`SpecWrapper`) whose steps add ``info["counterfactual"]``: a list
    of :class:`Experience`, one per source location in increasing order (module doc)."""

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        super().__init__(env)
        spec = env
        while not isinstance(spec, SpecWrapper):
            if not isinstance(spec, gym.Wrapper):
                raise TypeError(f"CounterfactualExperiences wraps a SpecWrapper, got {env}")
            spec = spec.env
        self.spec_wrapper = spec
        self._last = _LastStep(spec.env)
        spec.env = self._last  # records what the spec wrapper reads

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        w = self.spec_wrapper
        q_real, t = w.location, w.time
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["counterfactual"] = self.experiences(action, t, q_real)
        return obs, reward, terminated, truncated, info

    def experiences(self, action: Any, t: int, q_real: int) -> list[Experience]:
        """The experiences of the last step, taken at time ``t`` from location ``q_real``."""
        w, last = self.spec_wrapper, self._last
        c = w.compiled
        acc, rej = c.accepting, c.rejecting
        timed_out = last.truncated or (
            w._own_horizon and w.horizon is not None and t + 1 >= w.horizon
        )
        out = []
        for q in range(c.n_locations):
            if q != q_real and (q == acc or (w.terminate_on_reject and q == rej)):
                continue
            p = w.shaping.at(q, _phi(w, q, last.before))
            q2, phi2 = w._read(q, last.after)
            accepting = q2 == acc
            terminated = last.terminated or accepting or (w.terminate_on_reject and q2 == rej)
            truncated = timed_out
            if timed_out and w.timeout == "terminate":
                terminated, truncated = True, False
            r = w.shaping.reward(
                p,
                w.shaping.at(q2, phi2),
                entered=accepting and q != acc,
                accepting=accepting,
                failed=terminated and not accepting,
            )
            out.append(
                Experience(
                    _observe(w, last.before, q, t),
                    action,
                    r,
                    _observe(w, last.after, q2, t + 1),
                    terminated,
                    truncated,
                    q,
                )
            )
        return out


def _phi(w: SpecWrapper, q: int, obs: Any) -> float:
    """Phi(obs, q): the symbolic potential of location q at the observation."""
    point = w._reader.point(w.valuation(obs), obs)
    if w._phi is not None:
        return w._phi[q * w._reader.n_cells + w._reader.cell(point)]
    return w.compiled.potential_at(q, dict(zip(w._reader.names, point, strict=True)))


def _observe(w: SpecWrapper, obs: Any, q: int, t: int) -> WrappedObs:
    """The wrapper's observation of ``obs`` in location ``q`` at time ``t``."""
    t = min(t, w._n_times - 1)
    if w._index is not None:
        return np.int64((t * w.compiled.n_locations + q) * w._n_env + w._index(obs))
    out: dict[str, Any] = {"env": obs, "location": np.int64(q)}
    if w.observe_time:
        out["time"] = np.int64(t)
    return out
