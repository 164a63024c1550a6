"""The optimum p*: finite-horizon value iteration on the product (time-aware, exact).

    V_N(x) = [x accepting],   V_t(x) = 1 if x accepting,   V_t(x) = 0 if x stops
    (rejecting sink, or a terminal state of the environment),
    V_t(x) = max_a sum_k P(k | x, a) V_{t+1}(next_state(x, a, k))   otherwise,

and ``p* = sum over start states x0 of P(x0) V_0(x0)`` (the first observation is read at
reset).  Every learning curve is drawn against this ceiling (SEMANTICS.md 7.4).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..product import Product

__all__ = ["Solution", "solve_product"]


@dataclass(frozen=True, eq=False)
class Solution:
    """p*, the optimal first actions (single start state), names, and V_0 over states."""

    p_star: float
    first_actions: tuple[int, ...]
    action_names: tuple[str, ...]
    values: NDArray[np.float64]

    @property
    def first_action_names(self) -> tuple[str, ...]:
        return tuple(self.action_names[a] for a in self.first_actions)

    @property
    def all_actions_tie(self) -> bool:
        """Every action is optimal at the start (e.g. p* = 1 with a long horizon)."""
        return len(self.first_actions) == len(self.action_names)


def solve_product(
    product: Product, tol: float = 1e-12, progress: Callable[[int, int], None] | None = None
) -> Solution:
    """Value iteration over (t, x) for the product's horizon; ``progress(done, total)``
    is called after every 1/1000 of the steps (``sadsl solve`` shows it on long solves)."""
    ns = product.next_state  # [x, a, k]
    probs = product.probabilities  # [x, a, k]
    acc = product.is_accepting
    dead = product.is_rejecting | product.fails(False)
    v = acc.astype(np.float64)
    q0 = np.zeros((product.n_states, product.n_actions))
    every = max(product.horizon // 1000, 1)
    for t in range(product.horizon):
        q0 = np.einsum("sak,sak->sa", v[ns], probs)
        v = np.where(acc, 1.0, np.where(dead, 0.0, q0.max(axis=1)))
        if progress is not None and (t + 1) % every == 0:
            progress(t + 1, product.horizon)
    starts, weights = product.starts, product.start_probs
    p_star = float(weights @ v[starts]) if len(starts) > 1 else float(v[starts[0]])
    first: tuple[int, ...] = ()
    if len(starts) == 1:
        row = q0[starts[0]]
        first = tuple(int(a) for a in np.flatnonzero(row >= row.max() - tol))
    return Solution(p_star, first, product.mdp.action_names, v)
