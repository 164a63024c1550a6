"""The product as flat arrays: what the training and evaluation kernels read.

Transition entries are indexed ``(x * A + a) * K + k`` for product state ``x``, action ``a``
and outcome ``k``; per-state flags are indexed ``x``.  The last cumulative probability of
every row is 1.0, so inverse-CDF sampling (``u < cum[k]``) never picks a padded outcome.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..product import Product

__all__ = ["ProductTables", "product_tables", "start_cumulative"]


@dataclass(frozen=True, eq=False)
class ProductTables:
    """The flat tables of one product (see the module docstring).

    ``fail[x]``: entering ``x`` ends the episode without acceptance (a terminal state of
    the environment); ``reject[x]``: ``x`` is in the rejecting sink.
    """

    next_state: NDArray[np.int64]
    cum: NDArray[np.float64]
    probs: NDArray[np.float64]
    accept: NDArray[np.bool_]
    fail: NDArray[np.bool_]
    reject: NDArray[np.bool_]
    starts: NDArray[np.int64]
    start_probs: NDArray[np.float64]
    start_cum: NDArray[np.float64]
    horizon: int
    n_states: int
    n_actions: int
    n_outcomes: int

    def end(self, terminate_on_reject: bool, accept_goes_on: bool = False) -> NDArray[np.int64]:
        """Per state: 1 entering it accepts (3 when acceptance does not end the episode,
        ``acceptance = "every_step"``), 2 it ends the episode otherwise, 0 it goes on."""
        failed = self.fail | self.reject if terminate_on_reject else self.fail
        accept = 3 if accept_goes_on else 1
        out: NDArray[np.int64] = np.where(self.accept, accept, np.where(failed, 2, 0)).astype(
            np.int64
        )
        return out

    def arrays(self) -> tuple[NDArray[Any], ...]:
        """The tables the evaluation kernels read, as one record: ``(NS, P, CUM, ACC, STOP,
        NEED, STARTS, PROBS0, START_CUM)`` (:attr:`next_state`, :attr:`probs`, :attr:`cum`,
        :attr:`accept`, :attr:`stop`, :attr:`entry_steps`, :attr:`starts`,
        :attr:`start_probs`, :attr:`start_cum`)."""
        return (
            self.next_state, self.probs, self.cum, self.accept, self.stop, self.entry_steps,
            self.starts, self.start_probs, self.start_cum,
        )  # fmt: skip

    def sizes(self, time_in_state: bool) -> tuple[bool, int, int, int, int]:
        """The sizes the evaluation kernels read, as one record: ``(tis, n_states,
        horizon, n_actions, n_outcomes)``."""
        return bool(time_in_state), self.n_states, self.horizon, self.n_actions, self.n_outcomes

    @property
    def stop(self) -> NDArray[np.bool_]:
        """Entering these states ends a run that can no longer be accepted (evaluation)."""
        return self.fail | self.reject

    @cached_property
    def entry_steps(self) -> NDArray[np.int32]:
        """Per state, for exact evaluation: -1 where entering it accepts, else
        :attr:`steps_to_accept` (``horizon + 1`` where the run stops or can never be
        accepted)."""
        out: NDArray[np.int32] = np.where(self.accept, -1, self.steps_to_accept).astype(np.int32)
        return out

    @cached_property
    def steps_to_accept(self) -> NDArray[np.int32]:
        """The fewest steps from each state to acceptance under any policy: 0 at accepting
        states, ``horizon + 1`` where no run from it (nor from a state where runs stop)
        is accepted within the horizon; by breadth-first search backwards."""
        n, a, k = self.n_states, self.n_actions, self.n_outcomes
        never = self.horizon + 1
        steps = np.full(n, never, dtype=np.int32)
        possible = self.probs.reshape(n, a * k) > 0
        src = np.repeat(np.arange(n), a * k)[possible.reshape(-1)]
        dst = self.next_state[possible.reshape(-1)]
        live = ~self.stop[src] & ~self.accept[src]  # runs go on only from these
        src, dst = src[live], dst[live]
        order = np.argsort(dst, kind="stable")
        src, dst = src[order], dst[order]
        starts = np.searchsorted(dst, np.arange(n + 1))
        frontier = np.flatnonzero(self.accept)
        steps[frontier] = 0
        for d in range(1, never):
            if frontier.size == 0:
                break
            preds = np.concatenate([src[starts[x] : starts[x + 1]] for x in frontier])
            preds = np.unique(preds[steps[preds] == never])
            steps[preds] = d
            frontier = preds
        return steps


def start_cumulative(probs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cumulative start probabilities, 1.0 at the last start (inverse-CDF sampling)."""
    cum = np.cumsum(probs)
    cum[-1] = 1.0
    return cum


def product_tables(product: Product) -> ProductTables:
    """Flatten a product's tables (computed once per run)."""
    return ProductTables(
        np.ascontiguousarray(product.next_state.reshape(-1)),
        np.ascontiguousarray(product.cumulative.reshape(-1)),
        np.ascontiguousarray(product.probabilities.reshape(-1)),
        product.is_accepting,
        product.fails(False),
        product.is_rejecting,
        product.starts,
        product.start_probs,
        start_cumulative(product.start_probs),
        product.horizon,
        product.n_states,
        product.n_actions,
        product.n_outcomes,
    )
