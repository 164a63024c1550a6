"""The tau-MDP's greedy history policy, evaluated: sampled rollouts and exact acceptance.

Acceptance is the spec automaton's (guard on the next state, s0 read at reset); ties are
broken by the checkpoint's pool of uniforms, as for the automaton methods.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..evaluate import TIE_POOL
from .histories import TauMDP

__all__ = [
    "SUPPORT_LIMIT",
    "QTable",
    "exact_acceptance",
    "greedy",
    "greedy_actions",
    "sampled_acceptance",
]

SUPPORT_LIMIT = 2_000_000  # (history, location) pairs in exact evaluation at most
_MIX = 2654435761
QTable = dict[int, list[float]]


def greedy(q: QTable, key: int, pool: NDArray[np.float64] | list[float], n_actions: int) -> int:
    """argmax of ``q[key]``; ties (and unvisited keys) broken by ``pool[key * MIX % 4096]``."""
    row = q.get(key)
    u = float(pool[(key * _MIX) % TIE_POOL])
    if row is None:
        return min(int(u * n_actions), n_actions - 1)
    m = max(row)
    ties = [a for a, v in enumerate(row) if v == m]
    return ties[min(int(u * len(ties)), len(ties) - 1)]


def greedy_actions(
    q: QTable,
    keys: NDArray[np.int64],
    visited: NDArray[np.int64],
    pool: NDArray[np.float64],
    n_actions: int,
    pool_list: list[float] | None = None,
) -> NDArray[np.int64]:
    """:func:`greedy` of every key (``visited``: the sorted keys of ``q``): the unvisited
    ones at once (``(key * MIX) % 4096`` as ``((key % 4096) * (MIX % 4096)) % 4096``,
    the same residue without overflow), the visited ones row by row."""
    slot = ((keys % TIE_POOL) * (_MIX % TIE_POOL)) % TIE_POOL
    acts = np.minimum((pool[slot] * n_actions).astype(np.int64), n_actions - 1)
    if visited.size:
        at = np.minimum(np.searchsorted(visited, keys), visited.size - 1)
        seen = np.flatnonzero(visited[at] == keys)
        pl = pool.tolist() if pool_list is None else pool_list
        for i, key in zip(seen.tolist(), keys[seen].tolist(), strict=True):
            acts[i] = greedy(q, key, pl, n_actions)
    return acts


def _pick(cum: list[float], base: int, last_k: int, u: float) -> int:
    k = 0
    while k < last_k and u >= cum[base + k]:
        k += 1
    return k


def _lists(mdp: TauMDP) -> tuple[list[Any], ...]:
    """The tables the rollouts read, as lists, made once per tau-MDP (kept in its
    ``__dict__``, as ``functools.cached_property`` does)."""
    cached = mdp.__dict__.get("_rollout_lists")
    if cached is None:
        env, p = mdp.product.mdp, mdp.product
        cached = (
            env.successors.reshape(-1).tolist(), env.cumulative.reshape(-1).tolist(),
            p.delta.tolist(), env.terminal.tolist(), env.start_states.tolist(),
            np.cumsum(env.start[env.start_states]).tolist(),
        )  # fmt: skip
        mdp.__dict__["_rollout_lists"] = cached
    return cached


def sampled_acceptance(
    mdp: TauMDP,
    q: QTable,
    pool: NDArray[np.float64],
    u: NDArray[np.float64],
    tis: bool = True,
    ustart: NDArray[np.float64] | None = None,
) -> int:
    """Accepted rollouts (of ``len(u)``) of the greedy history policy; ``u[r, t]`` picks the
    outcome of step t, ``ustart[r]`` the start state (several start states only)."""
    p = mdp.product
    env = p.mdp
    n_a, n_k = env.n_actions, env.n_outcomes
    succ, cum, delta, terminal, starts, start_cum = _lists(mdp)
    acc, rej = p.accepting, p.rejecting
    base, keep, width, pl = mdp.base, mdp.keep, mdp.width, pool.tolist()
    accepted = 0
    for r, row in enumerate(u.tolist()):
        j = 0
        if len(starts) > 1:
            assert ustart is not None, "several start states: pass ustart"
            j = _pick(start_cum, 0, len(starts) - 1, float(ustart[r]))
        cell = starts[j]
        code, loc = mdp.start_codes[j], delta[p.compiled.initial][cell]
        for t in range(mdp.product.horizon):
            a = greedy(q, t * width + code if tis else code, pl, n_a)
            at = (cell * n_a + a) * n_k
            cell = succ[at + _pick(cum, at, n_k - 1, row[t])]
            code = (code % keep) * base + cell
            loc = delta[loc][cell]
            if loc == acc:
                accepted += 1
                break
            if loc == rej or terminal[cell]:
                break
    return accepted


def exact_acceptance(
    mdp: TauMDP,
    q: QTable,
    pool: NDArray[np.float64],
    tis: bool = True,
    max_support: int = SUPPORT_LIMIT,
) -> float:
    """The exact acceptance probability of the greedy history policy: forward propagation of
    probability mass over (history, automaton location) per t.  NaN when the support would
    exceed ``max_support`` or the keys overflow int64."""
    p = mdp.product
    env = p.mdp
    nq, n_k, n_a = p.n_locations, env.n_outcomes, env.n_actions
    if mdp.width * nq >= 2**62:
        return math.nan
    succ, probs, delta, terminal = env.successors, env.probabilities, p.delta, env.terminal
    rej = -1 if p.rejecting is None else p.rejecting
    s0 = env.start_states
    codes = np.array(mdp.start_codes, dtype=np.int64)
    locs = delta[p.compiled.initial, s0].astype(np.int64)
    mass = env.start[s0].astype(np.float64)
    visited = np.sort(np.fromiter(q.keys(), dtype=np.int64, count=len(q)))
    pl = pool.tolist()
    accepted = 0.0
    for t in range(mdp.product.horizon):
        if codes.size == 0:
            break
        if codes.size > max_support:
            return math.nan
        uniq, inv = np.unique(codes, return_inverse=True)
        off = t * mdp.width if tis else 0
        acts = greedy_actions(q, uniq + off, visited, pool, n_a, pl)[inv]
        last, shifted = codes % mdp.base, (codes % mdp.keep) * mdp.base
        c2 = np.concatenate([succ[last, acts, k] for k in range(n_k)])
        m2 = np.concatenate([mass * probs[last, acts, k] for k in range(n_k)])
        l2 = delta[np.tile(locs, n_k), c2]
        h2 = np.tile(shifted, n_k) + c2
        accepted += float(m2[l2 == p.accepting].sum())
        live = (m2 > 0) & (l2 != p.accepting) & (l2 != rej) & ~terminal[c2]
        keys, inv2 = np.unique(h2[live] * nq + l2[live], return_inverse=True)
        mass = np.bincount(inv2, weights=m2[live]).astype(np.float64, copy=False)
        codes, locs = keys // nq, keys % nq
    return accepted
