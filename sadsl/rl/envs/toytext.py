"""Gymnasium toy-text environments as finite MDPs, from their own transition tables.

``env.unwrapped.P[s][a]`` lists ``(probability, next state, reward, terminated)``; this
module turns it into a :class:`~sadsl.rl.envs.mdp.FiniteMDP` (the reward is dropped: the
spec is the objective).  A state is terminal when the transitions into it terminate;
Gymnasium marks termination per transition, so a table where the same next state ends
some transitions but not others (from states an episode can be in) is refused.

Labels: every model has ``state`` (the observation).  The toy-text environments add
their natural coordinates: ``FrozenLake-v1`` and ``CliffWalking-v1`` ``row`` and ``col``;
``Taxi-v4`` ``taxi_row``, ``taxi_col``, ``passenger`` (0-3 R, G, Y, B; 4 in the taxi) and
``destination`` (0-3).  Taxi's start distribution (``initial_state_distrib``) is kept;
the others start where their ``reset`` does.  In a task file::

    [env]
    type = "gymnasium"
    id = "FrozenLake-v1"
    kwargs = { map_name = "8x8", is_slippery = true }
    horizon = 100

Gymnasium is optional: without it this type is a positioned task-file error (T015).
"""

from __future__ import annotations

import difflib
import warnings
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import Diagnostic
from .base import EnvType, Problems
from .mdp import FiniteMDP, MDPError, finite_mdp

__all__ = ["ENV_TYPE", "from_gymnasium", "from_transition_table"]

Labeller = Callable[[Any, NDArray[np.int64]], dict[str, NDArray[np.int64]]]
_ACTIONS: dict[str, tuple[str, ...]] = {
    "FrozenLakeEnv": ("LEFT", "DOWN", "RIGHT", "UP"),
    "CliffWalkingEnv": ("UP", "RIGHT", "DOWN", "LEFT"),
    "TaxiEnv": ("SOUTH", "NORTH", "EAST", "WEST", "PICKUP", "DROPOFF"),
}


def _grid_labels(env: Any, states: NDArray[np.int64]) -> dict[str, NDArray[np.int64]]:
    ncol = int(env.ncol) if hasattr(env, "ncol") else int(env.shape[1])
    return {"row": states // ncol, "col": states % ncol}


def _taxi_labels(env: Any, states: NDArray[np.int64]) -> dict[str, NDArray[np.int64]]:
    decoded = np.array([list(env.decode(int(s))) for s in states], dtype=np.int64)
    names = ("taxi_row", "taxi_col", "passenger", "destination")
    return {name: decoded[:, i] for i, name in enumerate(names)}


_LABELLERS: dict[str, Labeller] = {
    "FrozenLakeEnv": _grid_labels,
    "CliffWalkingEnv": _grid_labels,
    "TaxiEnv": _taxi_labels,
}


class ModelError(MDPError):
    """A Gymnasium environment cannot be read as a finite MDP."""


def from_transition_table(
    table: Mapping[int, Mapping[int, Any]],
    n_states: int,
    n_actions: int,
    *,
    start: int | NDArray[np.float64],
    labels: Mapping[str, NDArray[Any]] | None = None,
    action_names: tuple[str, ...] | None = None,
    name: str = "gymnasium model",
) -> FiniteMDP:
    """A finite MDP from a Gymnasium-style ``P[s][a] = [(p, s', r, terminated), ...]``."""
    k = max((len(table[s][a]) for s in range(n_states) for a in range(n_actions)), default=1)
    succ = np.tile(np.arange(n_states, dtype=np.int64)[:, None, None], (1, n_actions, max(k, 1)))
    prob = np.zeros(succ.shape)
    ends = np.zeros((n_states, n_actions, max(k, 1)), dtype=bool)
    for s in range(n_states):
        for a in range(n_actions):
            for j, outcome in enumerate(table[s][a]):
                p, s2, _reward, done = outcome[:4]
                succ[s, a, j], prob[s, a, j], ends[s, a, j] = int(s2), float(p), bool(done)
    terminal = np.zeros(n_states, dtype=bool)
    terminal[succ[ends & (prob > 0)]] = True
    mdp = finite_mdp(
        successors=succ,
        probabilities=prob,
        start=start,
        terminal=terminal,
        labels={"state": np.arange(n_states), **(labels or {})},
        action_names=action_names,
        name=name,
    )
    _check_terminations(mdp, ends)
    return mdp


def _check_terminations(mdp: FiniteMDP, ends: NDArray[np.bool_]) -> None:
    """Refuse tables where a transition into a terminal state does not terminate (from a
    state some episode can be in); then termination is a property of the next state."""
    live = mdp.reachable & ~mdp.terminal
    possible = mdp.probabilities > 0
    into_terminal = mdp.terminal[mdp.successors] & possible & ~ends & live[:, None, None]
    if into_terminal.any():
        s, a, j = (int(i) for i in np.argwhere(into_terminal)[0])
        s2 = int(mdp.successors[s, a, j])
        raise ModelError(
            [
                Diagnostic(
                    "error",
                    "T018",
                    f"{mdp.name}: state {s2} ends some transitions but not the one from state "
                    f"{s} by action {a}: termination depends on the transition, not the state",
                    None,
                    "sadsl's finite MDPs end episodes in terminal states; wrap the environment "
                    "with sadsl.gym.SpecWrapper instead",
                )
            ]
        )


def from_gymnasium(env_id: str, kwargs: Mapping[str, Any] | None = None) -> FiniteMDP:
    """The finite MDP of a registered Gymnasium environment with a transition table ``P``.

    Raises :class:`ModelError` (T017 unknown id or bad keywords, T018 no finite model).
    """
    import gymnasium as gym

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            env = gym.make(env_id, **dict(kwargs or {}))
    except gym.error.Error as exc:
        msg = f"cannot make Gymnasium environment {env_id!r}: {exc}"
        raise ModelError.single("T017", msg) from None
    except Exception as exc:  # the environment's own constructor ran: any failure is its refusal
        msg = f"Gymnasium environment {env_id!r} rejected its keyword arguments: {exc!r}"
        raise ModelError.single("T017", msg) from None
    base = env.unwrapped
    table = getattr(base, "P", None)
    obs, act = base.observation_space, base.action_space
    kind = type(base).__name__
    if not isinstance(table, Mapping) or not isinstance(obs, gym.spaces.Discrete):
        raise ModelError.single(
            "T018",
            f"Gymnasium environment {env_id!r} ({kind}) has no transition table "
            "env.unwrapped.P over a Discrete observation space: it is not a finite model",
            None,
            "shape it with sadsl.gym.SpecWrapper, or build a FiniteMDP (docs/tasks.md)",
        )
    if not isinstance(act, gym.spaces.Discrete):
        raise ModelError.single("T018", f"{env_id!r}: the action space is not Discrete")
    n, n_actions = int(obs.n), int(act.n)
    distribution = getattr(base, "initial_state_distrib", None)
    if distribution is not None and np.shape(distribution) == (n,):
        start: int | NDArray[np.float64] = np.asarray(distribution, dtype=np.float64)
    else:
        first, _info = env.reset(seed=0)
        start = int(first)
    env.close()
    states = np.arange(n, dtype=np.int64)
    labeller = _LABELLERS.get(kind)
    return from_transition_table(
        table,
        n,
        n_actions,
        start=start,
        labels=labeller(base, states) if labeller else None,
        action_names=_ACTIONS.get(kind),
        name=env_id,
    )


def read_env(env: Mapping[str, Any], problems: Problems) -> FiniteMDP | None:
    """``id`` (a registered Gymnasium id) and ``kwargs`` (a table of keyword arguments)."""
    try:
        import gymnasium as gym
    except ImportError:
        problems.add(
            "T015",
            "type",
            "the 'gymnasium' environment type needs the optional package gymnasium",
            "pip install 'sadsl[gym]'",
        )
        return None
    env_id = env.get("id")
    if env_id is None:
        problems.add("T003", None, "missing key 'id'", 'id = "FrozenLake-v1"')
        return None
    if not isinstance(env_id, str):
        problems.add("T004", "id", f"must be a Gymnasium id (a string), got {env_id!r}")
        return None
    kwargs = env.get("kwargs", {})
    if not isinstance(kwargs, dict):
        problems.add("T004", "kwargs", "must be a table", 'kwargs = { map_name = "8x8" }')
        return None
    if env_id not in gym.registry:
        close = difflib.get_close_matches(env_id, list(gym.registry), n=1)
        hint = f"did you mean {close[0]!r}?" if close else "see gymnasium.pprint_registry()"
        problems.add("T017", "id", f"unknown Gymnasium environment {env_id!r}", hint)
        return None
    try:
        return from_gymnasium(env_id, kwargs)
    except MDPError as exc:
        for d in exc.diagnostics:
            key = "kwargs" if "keyword" in d.message else "id"
            problems.add(d.code, key, d.message, d.hint)
        return None


ENV_TYPE = EnvType(
    name="gymnasium",
    summary="a Gymnasium environment with a transition table P (FrozenLake, CliffWalking, Taxi)",
    keys=frozenset({"id", "kwargs"}),
    read=read_env,
)
