"""Policies as action tables: what :mod:`sadsl.gym.exact` asks of a policy.

A policy is shown a batch of observations (the wrapper's format: a ``Dict`` of arrays with a
leading batch axis, or an array of ``Discrete`` indices) and answers for each:

* a Stable-Baselines3 model or policy (anything with ``predict(obs, deterministic=...)``):
  its actions, or with ``deterministic=False`` its action distributions (``PPO``, ``A2C``:
  ``policy.get_distribution``); torch is imported only then;
* a callable ``policy(obs_batch)``: an array of ``N`` actions or ``N x n_actions``
  probabilities (a random MLP in numpy, a greedy Q lookup, ...);
* a numpy table indexed by a ``Discrete`` observation: ``table[obs]`` is an action, or a
  row of probabilities (a tabular policy).

>>> import numpy as np
>>> action_table(lambda obs: obs % 2, np.arange(4), 2, True).tolist()
[0, 1, 0, 1]
>>> action_table(np.array([[0.5, 0.5], [1.0, 0.0]]), np.array([1, 0]), 2, True).tolist()
[[1.0, 0.0], [0.5, 0.5]]
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeAlias

import numpy as np
from numpy.typing import NDArray

from .options import fail

__all__ = ["CHUNK", "Policy", "action_table"]

#: A policy (module docstring): an SB3 model, a callable or a numpy table.
Policy: TypeAlias = Callable[[Any], Any] | NDArray[Any] | Any
#: observations shown to a policy per call, at most (bounds a network's memory)
CHUNK = 1 << 17
_TOLERANCE = 1e-6  # |sum of a distribution - 1| allowed (float32 networks)


def action_table(
    policy: Policy, observations: Any, n_actions: int, deterministic: bool
) -> NDArray[Any]:
    """The policy's answer for every observation: ``[N]`` actions or ``[N, n_actions]``
    distributions (checked)."""
    n = _length(observations)
    answers = [
        np.asarray(_ask(policy, _slice(observations, i, i + CHUNK), deterministic))
        for i in range(0, n, CHUNK)
    ]
    out = np.concatenate(answers) if len(answers) > 1 else answers[0]
    return _checked(out, n, n_actions)


def _ask(policy: Policy, obs: Any, deterministic: bool) -> Any:
    if isinstance(policy, np.ndarray):
        if isinstance(obs, dict):
            raise fail(
                "G032",
                "a policy table needs Discrete observations, the env observes a Dict",
                "make the env with flatten=True, or pass a function of the observation",
            )
        return policy[np.asarray(obs, dtype=np.int64)]
    predict = getattr(policy, "predict", None)
    if callable(predict):
        if deterministic:
            actions, _state = predict(obs, deterministic=True)
            return actions
        return _distributions(policy, obs)
    if callable(policy):
        return policy(obs)
    raise fail(
        "G032",
        f"policy must be an SB3 model, a function of the observation or a numpy table, "
        f"got {type(policy).__name__}",
    )


def _distributions(model: Any, obs: Any) -> NDArray[np.float64]:
    """An SB3 policy's action probabilities (torch imported here)."""
    import torch

    policy = getattr(model, "policy", model)
    if not callable(getattr(policy, "get_distribution", None)):
        raise fail(
            "G032",
            f"deterministic=False needs a policy with action distributions, and "
            f"{type(policy).__name__} has none",
            "DQN acts greedily: evaluate it with deterministic=True",
        )
    with torch.no_grad():
        tensor, _vectorized = policy.obs_to_tensor(obs)
        probs = policy.get_distribution(tensor).distribution.probs
    return np.asarray(probs.cpu().numpy(), dtype=np.float64)


def _checked(out: NDArray[Any], n: int, n_actions: int) -> NDArray[Any]:
    if out.ndim == 2 and out.shape == (n, n_actions) and out.dtype.kind == "f":
        dist = out.astype(np.float64)
        if not np.isfinite(dist).all() or (dist < 0).any():
            raise fail("G032", "the policy returned probabilities that are negative or NaN")
        sums = dist.sum(axis=1)
        if (np.abs(sums - 1.0) > _TOLERANCE).any():
            worst = float(sums[np.argmax(np.abs(sums - 1.0))])
            raise fail("G032", f"the policy's probabilities sum to {worst!r}, not 1")
        normalised: NDArray[np.float64] = dist / sums[:, None]
        return normalised
    flat = out.reshape(-1) if out.ndim == 2 and out.shape[1] == 1 else out
    if flat.shape == (n,) and flat.dtype.kind in "iuf":
        actions = flat.astype(np.int64)
        if (actions != flat).any() or (actions < 0).any() or (actions >= n_actions).any():
            raise fail("G032", f"the policy returned actions outside 0..{n_actions - 1}")
        return actions
    raise fail(
        "G032",
        f"the policy answered {n} observations with an array of shape {list(out.shape)}",
        f"return {n} actions or a {n} x {n_actions} table of probabilities",
    )


def _length(obs: Any) -> int:
    if isinstance(obs, dict):
        return len(next(iter(obs.values())))
    return len(obs)


def _slice(obs: Any, lo: int, hi: int) -> Any:
    if isinstance(obs, dict):
        return {k: v[lo:hi] for k, v in obs.items()}
    return obs[lo:hi]
