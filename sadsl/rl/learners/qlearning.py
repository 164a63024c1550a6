"""Q-learning on a shaped product: kernel inputs, the two engines, and the learner.

Both engines run :func:`sadsl.rl.learners.kernel.train_kernel` over the same uniforms:
``numba`` compiles it over numpy arrays (about 30M steps/s on one core), ``python`` runs
it over Python lists (the readable reference, about 1M steps/s).  Their Q tables are
bit-identical (tested).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..product import Product
from ..rewards import Shaping
from ..tasks import TrainConfig
from .evaluate import Evaluator, publish_in_place, to_published
from .jit import numba_available
from .kernel import compiled_kernel, reference_kernel
from .rows import MASK_ACTIONS
from .tables import ProductTables, product_tables

__all__ = ["ENGINES", "Engine", "KernelInputs", "QLearner", "kernel_inputs", "make_engine"]

ENGINES = ("numba", "python")


@dataclass(frozen=True, eq=False)
class KernelInputs:
    """Everything the training kernel reads: the product's tables, the method's reward
    tables and the protocol's constants."""

    tables: ProductTables
    end: NDArray[np.int64]  # [x]: 1 entering x accepts, 2 it ends the episode otherwise, 0
    potential: NDArray[np.float64]
    accept_potential: float
    fail_potential: float
    d_max: float
    scale: float
    gamma: float
    bootstrap_timeout: bool
    time_in_state: bool
    eps_start: float
    eps_end: float
    eps_steps: float
    lr_kind: int  # 0 constant, 1 inverse (global step), 2 visits (per state-action pair)
    lr_value: float
    lr_floor: float
    lr_omega: float
    eps_glie: float  # > 0: epsilon = min(1, eps_glie / visits of the state)
    double: bool  # Double Q-learning
    ties_first: bool = False  # greedy ties to the lowest action (the authors' argmax)
    authors: bool = False  # the authors' update, Q += alpha (r + gamma (max Q' - Q))
    eps_first: float = -1.0  # >= 0: epsilon of the very first step
    lr_offset: int = 0  # inverse step size max(floor, 1 / (t + 1 + lr_offset))

    @property
    def n_uniforms(self) -> int:
        """Uniforms drawn per step: explore/act, tie or action, outcome (and Double Q's
        choice of table)."""
        return 4 if self.double else 3

    @property
    def n_actions(self) -> int:
        return self.tables.n_actions

    @property
    def n_q_states(self) -> int:
        t = self.tables
        return t.n_states * (t.horizon if self.time_in_state else 1)

    def arrays(self) -> tuple[NDArray[Any], ...]:
        """The kernel's table arguments, in order."""
        t = self.tables
        return (t.next_state, t.cum, self.end, self.potential, t.starts, t.start_cum)

    def scalars(self) -> tuple[Any, ...]:
        """The kernel's arguments after the arrays and the random blocks, in order."""
        t = self.tables
        return (
            self.accept_potential,
            self.fail_potential,
            self.d_max,
            self.scale,
            self.gamma,
            self.bootstrap_timeout,
            self.time_in_state,
            t.n_states,
            t.horizon,
            t.n_actions,
            t.n_outcomes,
            self.eps_start,
            self.eps_end,
            self.eps_steps,
            self.eps_glie,
            self.lr_kind,
            self.lr_value,
            self.lr_floor,
            self.lr_omega,
            self.n_uniforms,
            self.ties_first,
            self.authors,
            self.eps_first,
            self.lr_offset,
        )


def kernel_inputs(
    product: Product,
    rewards: Shaping,
    train: TrainConfig,
    episodes: int,
    tables: ProductTables | None = None,
) -> KernelInputs:
    tables = tables if tables is not None else product_tables(product)
    budget = episodes * product.horizon
    return KernelInputs(
        tables=tables,
        end=tables.end(train.terminate_on_reject, train.acceptance == "every_step"),
        potential=rewards.table(),
        accept_potential=rewards.accept_potential,
        fail_potential=rewards.fail_potential,
        d_max=rewards.d_max,
        scale=rewards.scale,
        gamma=rewards.discount,
        bootstrap_timeout=train.timeout == "bootstrap" and not train.time_in_state,
        time_in_state=bool(train.time_in_state),  # resolved by make_learner
        eps_start=train.epsilon.start,
        eps_end=train.epsilon.end,
        eps_steps=train.epsilon.fraction * budget,
        lr_kind=("constant", "inverse", "visits").index(train.learning_rate.kind),
        lr_value=train.learning_rate.value,
        lr_floor=train.learning_rate.floor,
        lr_omega=train.learning_rate.omega,
        eps_glie=train.epsilon.c if train.epsilon.kind == "glie" else 0.0,
        double=train.learner == "double",
        ties_first=train.ties == "first",
        authors=train.update == "authors",
        eps_first=-1.0 if train.epsilon.first_step is None else train.epsilon.first_step,
        lr_offset=train.learning_rate.offset,
    )


class Engine:
    """A Q table plus the kernel that trains blocks of episodes on it."""

    name = "base"

    def __init__(self, inputs: KernelInputs, q_init: float) -> None:
        self.inputs = inputs
        self.q_init = float(q_init)
        # Double Q-learning acts on the sum of its two tables: Q = QA + QB
        self.start_value = 2 * self.q_init if inputs.double else self.q_init

    def option_sizes(self) -> tuple[int, int, int]:
        """Sizes of the optional tables: QA and QB (Double Q), visits per state-action
        pair (``visits`` step sizes), visits per state (GLIE); 0 where unused."""
        k = self.inputs
        pairs = k.n_q_states * k.n_actions
        return (
            pairs if k.double else 0,
            pairs if k.lr_kind == 2 else 0,
            k.n_q_states if k.eps_glie > 0 else 0,
        )

    def _values(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The published values of the acting table ``q`` (in place): Double Q-learning
        acts on the sum of its two tables and publishes their mean."""
        if self.inputs.double:
            q /= 2
        return q

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        """Train ``len(rand)`` episodes; returns (steps taken, accepted episodes).

        ``rand[e, t]`` holds the three uniforms of step t of episode e and ``ustart[e]``
        the start uniform (several start states only); ``step0`` is the global step count
        before the block (it drives the epsilon and alpha schedules).
        """
        raise NotImplementedError

    def q_table(self) -> NDArray[np.float64]:
        """A copy of the Q table (published row order)."""
        raise NotImplementedError

    def final_q(self) -> NDArray[np.float64]:
        """The Q table (published row order) once training is over: the engine may give
        up its own table to make it, so train no more after this call."""
        return self.q_table()

    def q_view(self) -> NDArray[np.float64]:
        """The Q table for reading between blocks, in the engine's storage order."""
        raise NotImplementedError

    def caches(self) -> tuple[Any, Any, Any, Any, Any]:
        """The flat Q table and its exact row caches (M, C, F, T), as the kernels read them."""
        raise NotImplementedError


class PythonEngine(Engine):
    """The reference engine: the kernel's bytecode over Python lists."""

    name = "python"

    def __init__(self, inputs: KernelInputs, q_init: float) -> None:
        super().__init__(inputs, q_init)
        n, a = inputs.n_q_states, inputs.n_actions
        self.Q = [self.start_value] * (n * a)
        self.M = [self.start_value] * n
        self.C = [a] * n
        self.F = [0] * n
        self.T: list[int] = []  # no tie masks (see the kernel's docstring)
        pairs, visits, seen = self.option_sizes()
        self.options: tuple[list[Any], ...] = (
            [self.q_init] * pairs, [self.q_init] * pairs, [0] * visits, [0] * seen,
        )  # fmt: skip
        self._tables = tuple(arr.tolist() for arr in inputs.arrays())

    def q_table(self) -> NDArray[np.float64]:
        q = np.array(self.Q, dtype=np.float64).reshape(-1, self.inputs.n_actions)
        return to_published(self._values(q), self.inputs.tables.n_states)

    def caches(self) -> tuple[Any, Any, Any, Any, Any]:
        return self.Q, self.M, self.C, self.F, self.T

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        steps = rand.reshape(-1).tolist()
        starts = ustart.tolist() if ustart is not None else []
        return reference_kernel(
            self.Q,
            self.M,
            self.C,
            self.F,
            self.T,
            *self.options,
            *self._tables,
            steps,
            starts,
            len(rand),
            *self.inputs.scalars(),
            step0,
        )


class NumbaEngine(Engine):
    """The compiled engine."""

    name = "numba"

    def __init__(self, inputs: KernelInputs, q_init: float) -> None:
        super().__init__(inputs, q_init)
        n, a = inputs.n_q_states, inputs.n_actions
        self.Q = np.full(n * a, self.start_value)
        self.M = np.full(n, self.start_value)
        # the tie counts and first maxima are small: compact arrays keep them in cache
        small = np.int8 if a < 2**7 else (np.int16 if a < 2**15 else np.int32)
        self.C = np.full(n, a, dtype=small)
        self.F = np.zeros(n, dtype=small)
        wide = a > MASK_ACTIONS  # rows too wide for a bit mask: the kernels scan Q
        bits = np.int16 if a < 16 else (np.int32 if a < 32 else np.int64)
        self.T = np.full(0 if wide else n, (1 << min(a, MASK_ACTIONS)) - 1, dtype=bits)
        pairs, visits, seen = self.option_sizes()
        self.options = (
            np.full(pairs, self.q_init), np.full(pairs, self.q_init),
            np.zeros(visits, dtype=np.int64), np.zeros(seen, dtype=np.int64),
        )  # fmt: skip

    def q_table(self) -> NDArray[np.float64]:
        return self._values(to_published(self.q_view(), self.inputs.tables.n_states))

    def final_q(self) -> NDArray[np.float64]:
        """The engine's own table, reordered in place (no 45 MB copy); the engine is
        done with it."""
        q = self._values(publish_in_place(self.q_view(), self.inputs.tables.n_states))
        self.Q = np.zeros(0)
        return q

    def q_view(self) -> NDArray[np.float64]:
        """The Q table in storage order (state-major with time in the state)."""
        return self.Q.reshape(-1, self.inputs.n_actions)

    def caches(self) -> tuple[Any, Any, Any, Any, Any]:
        return self.Q, self.M, self.C, self.F, self.T

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        k = self.inputs
        steps, accepted = compiled_kernel(
            self.Q,
            self.M,
            self.C,
            self.F,
            self.T,
            *self.options,
            *k.arrays(),
            np.ascontiguousarray(rand).reshape(-1),
            np.ascontiguousarray(ustart if ustart is not None else np.zeros(0)),
            len(rand),
            *k.scalars(),
            step0,
        )
        return int(steps), int(accepted)


def make_engine(name: str, inputs: KernelInputs, q_init: float) -> Engine:
    """``"numba"`` (``"python"`` with a warning when numba is missing) or ``"python"``."""
    if name == "python":
        return PythonEngine(inputs, q_init)
    if name == "numba":
        if numba_available():
            return NumbaEngine(inputs, q_init)
        warnings.warn(
            "numba is not installed: using the plain-Python engine (pip install 'sadsl[rl]')",
            RuntimeWarning,
            stacklevel=2,
        )
        return PythonEngine(inputs, q_init)
    raise ValueError(f"unknown engine {name!r} (use {' or '.join(map(repr, ENGINES))})")


class QLearner:
    """The :class:`~sadsl.rl.learners.base.Learner` of every shaping method."""

    def __init__(
        self,
        product: Product,
        rewards: Shaping,
        train: TrainConfig,
        episodes: int,
        engine: str = "numba",
        make: Callable[[str, KernelInputs, float, Product], Engine] | None = None,
    ) -> None:
        tables = product_tables(product)
        self.inputs = kernel_inputs(product, rewards, train, episodes, tables)
        q0 = rewards.initial_q(train.q_init)
        if make is not None:  # e.g. counterfactual.make_cf_engine (factory.py)
            self.learner = make(engine, self.inputs, q0, product)
        else:
            self.learner = make_engine(engine, self.inputs, q0)
        self.engine = self.learner.name
        self.horizon = self.episode_steps = product.horizon
        self.step_uniforms = self.inputs.n_uniforms
        self.start_uniforms = len(product.starts) > 1
        self.time_in_state = self.inputs.time_in_state
        self.ties_first = self.inputs.ties_first
        ties = "first" if self.ties_first else "uniform"
        self.evaluator = Evaluator(tables, self.inputs.time_in_state, self.engine, ties)

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None
    ) -> tuple[int, int]:
        return self.learner.train(rand, step0, ustart)

    @property
    def exact_reused(self) -> int:
        return self.evaluator.reused

    def checkpoint(self, pool: NDArray[np.float64]) -> None:
        """Fix the greedy policy; ties in sampled rollouts broken by ``pool``, or to the
        lowest action with ``ties = "first"`` (a pool of zeros picks the first maximiser);
        the exact value averages ties (or takes the first) without a draw."""
        ev = self.evaluator
        if self.ties_first:
            pool = np.zeros_like(pool)
        ev.checkpoint(*self.learner.caches(), pool.tolist() if ev.lists else pool)

    def sampled(self, u: NDArray[np.float64], ustart: NDArray[np.float64] | None) -> int:
        return self.evaluator.sampled(u, ustart)

    def exact(self) -> float:
        return self.evaluator.exact()

    def q_table(self) -> NDArray[np.float64]:
        """The final Q table (published row order); call it once, after training."""
        return self.learner.final_q()

    def extra(self) -> dict[str, Any]:
        return {}
