"""The tau-MDP of a task: history codes, their reachable sets and the window rewards.

For ``phi = F[0,T] Phi`` or ``G[0,T] Phi`` with ``tau = hrz(Phi) + 1`` (SEMANTICS.md D4.4,
docs/taumdp.md), the learner's state at time t is the last tau environment states (padded
with a "none" symbol before t = tau-1) and t.  The move into time t+1 pays, for the window
ending at t+1 once it is complete, ``exp(beta (rho - rho_hi))`` (F) or
``-exp(-beta (rho - rho_lo))`` (G), with ``rho = rho(Phi, window)``: the paper's
``exp(beta rho)`` / ``-exp(-beta rho)`` times a positive constant (the argmax is
unchanged), exponent clipped at +-700, so always finite.  An episode has
``min(N, T + tau - 1)`` moves: later moves earn nothing.

Histories are integer codes in base ``n_env_states + 1`` (oldest digit first, "none" =
``n_env_states``); keys are ``t * base**tau + code``.  Acceptance is decided by the spec's
automaton on the trajectory, never by the sign of rho (SEMANTICS.md P18).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ....ir import Expr
from ....logic.robustness import robustness_bounds, robustness_signal, spec_regions
from ....logic.tau import TauShape, tau_shape
from ...methods.taumdp import BETA
from ...product import Product, build_product
from ...tasks import Task

__all__ = ["CLIP", "STATE_LIMIT", "TauMDP", "build_taumdp", "reachable_histories", "unique"]

CLIP = 700.0  # |exponent| bound: e^700 ~ 1e304 < float64 max
STATE_LIMIT = 5_000_000  # reachable (history, t) states enumerated at most


@dataclass(frozen=True, eq=False)
class TauMDP:
    """The tau-MDP of a task: history coding, window rewards, and the automaton for acceptance."""

    shape: TauShape
    beta: float
    steps: int  # moves per training episode: min(N, T + tau - 1)
    product: Product = field(repr=False)
    values: NDArray[np.float64] = field(repr=False)  # [env state, var] valuations; last: none
    names: tuple[str, ...]
    regions: Mapping[str, Expr] = field(repr=False)
    rho_range: tuple[float, float]

    @property
    def tau(self) -> int:
        return self.shape.tau

    @property
    def base(self) -> int:
        return self.product.n_env_states + 1

    @property
    def keep(self) -> int:
        """``base**(tau-1)``: ``(code % keep) * base + s`` appends a state."""
        return int(self.base ** (self.tau - 1))

    @property
    def width(self) -> int:
        """``base**tau``: the number of codes; keys are ``t * width + code``."""
        return int(self.base**self.tau)

    def start_code(self, s0: int) -> int:
        """The history code of the first observation ``s0`` ("none" before it)."""
        code = 0
        for _ in range(self.tau - 1):
            code = code * self.base + self.product.n_env_states
        return code * self.base + int(s0)

    @cached_property
    def start_codes(self) -> list[int]:
        return [self.start_code(int(s)) for s in self.product.mdp.start_states]

    @property
    def reward_ref(self) -> float:
        """rho_hi (F) or rho_lo (G), 0 when infinite: the reward is e^(+-beta (rho - ref))."""
        ref = self.rho_range[1] if self.shape.op == "F" else self.rho_range[0]
        return ref if math.isfinite(ref) else 0.0

    def cells(self, code: int) -> list[int]:
        """The history of a code, oldest first ("none" = n_env_states)."""
        out = []
        for _ in range(self.tau):
            code, c = divmod(code, self.base)
            out.append(c)
        return out[::-1]

    def decode(self, codes: NDArray[np.int64]) -> NDArray[np.int64]:
        """``[m, tau]`` states of history codes, oldest first (vectorised :meth:`cells`)."""
        cols, rest = [], codes.copy()
        for _ in range(self.tau):
            cols.append(rest % self.base)
            rest //= self.base
        return np.stack(cols[::-1], axis=1)

    def rewards(self, windows: NDArray[np.int64]) -> NDArray[np.float64]:
        """The reward of complete windows ``[m, tau]`` of states (oldest first)."""
        rho = robustness_signal(self.shape.phi, self.values[windows], self.names, self.regions)
        sign = 1.0 if self.shape.op == "F" else -1.0
        with np.errstate(invalid="ignore", over="ignore"):  # +-inf is clipped below
            e = sign * self.beta * (rho[:, 0] - self.reward_ref)
        e = np.clip(np.nan_to_num(e, nan=0.0), -CLIP, CLIP)
        out: NDArray[np.float64] = sign * np.exp(e)
        return out


def build_taumdp(task: Task, product: Product | None = None) -> TauMDP:
    """The task's tau-MDP (raises NotApplicableError, T014, for other objective shapes)."""
    shape = tau_shape(task.spec, task.name)
    product = product if product is not None else build_product(task)
    names = tuple(v.name for v in task.spec.variables)
    mdp = task.mdp
    values = np.full((mdp.n_states + 1, len(names)), np.nan)  # last row: "none"
    for i, name in enumerate(names):
        values[:-1, i] = mdp.label(name)
    regions = spec_regions(task.spec)
    rho = robustness_bounds(shape.phi, values[:-1], names, regions)
    steps = min(task.horizon, shape.T + shape.tau - 1)
    return TauMDP(shape, BETA.of(task.train), steps, product, values, names, regions, rho)


def reachable_histories(mdp: TauMDP, limit: int = STATE_LIMIT) -> list[NDArray[np.int64]] | None:
    """``H_t`` for t = 0..steps: the sorted history codes reachable at time t under some
    actions and outcomes.  None when more than ``limit`` (history, t) states would be
    enumerated or the codes overflow int64."""
    if mdp.width * (mdp.steps + 1) >= 2**62:
        return None
    env = mdp.product.mdp
    possible = env.probabilities > 0
    succ = [
        [] if env.terminal[s] else sorted({int(c) for c in env.successors[s][possible[s]]})
        for s in range(env.n_states)
    ]
    nb = np.full((env.n_states, max(max(map(len, succ)), 1)), -1, dtype=np.int64)
    for s, row in enumerate(succ):
        nb[s, : len(row)] = row
    out = [unique(np.array(mdp.start_codes, dtype=np.int64))]
    total = out[0].size
    for _ in range(mdp.steps):
        h = out[-1]
        nxt = nb[h % mdp.base]
        cand = ((h % mdp.keep) * mdp.base)[:, None] + nxt
        out.append(unique(cand[nxt >= 0]))
        total += out[-1].size
        if total > limit:
            return None
    return out


def unique(a: NDArray[np.int64]) -> NDArray[np.int64]:
    """Sorted distinct values (np.unique's hash path is ~15x slower on these arrays)."""
    s = np.sort(a, kind="stable")
    out: NDArray[np.int64] = s[np.concatenate(([True], s[1:] != s[:-1]))] if s.size else s
    return out
