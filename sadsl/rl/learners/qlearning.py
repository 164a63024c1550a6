"""Q-learning on a shaped product: kernel inputs, the two engines, and the learner.

Both engines run :func:`sadsl.rl.learners.kernel.train_kernel` over the same uniforms:
``numba`` compiles it over numpy arrays (about 30M steps/s on one core), ``python`` runs
it over Python lists (the readable reference, about 1M steps/s).  Their Q tables are
bit-identical (tested).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..product import Product
from ..rewards import RewardTables
from ..tasks import TrainConfig
from .evaluate import eval_tables, exact_acceptance, sampled_acceptance, start_cumulative
from .jit import numba_available
from .kernel import compiled_kernel, reference_kernel

__all__ = ["ENGINES", "Engine", "KernelInputs", "QLearner", "kernel_inputs", "make_engine"]

ENGINES = ("numba", "python")


@dataclass(frozen=True, eq=False)
class KernelInputs:
    """Everything the training kernel reads, as flat arrays and scalars."""

    next_state: NDArray[np.int64]  # [(x * A + a) * K + k]
    cum: NDArray[np.float64]  # [(x * A + a) * K + k] cumulative outcome probabilities
    end: NDArray[np.int64]  # [x]: 1 entering x accepts, 2 it ends the episode otherwise, 0
    potential: NDArray[np.float64]
    starts: NDArray[np.int64]
    start_cum: NDArray[np.float64]
    accept_potential: float
    fail_potential: float
    d_max: float
    scale: float
    gamma: float
    bootstrap_timeout: bool
    horizon: int
    n_states: int
    n_actions: int
    n_outcomes: int
    time_in_state: bool
    eps_start: float
    eps_end: float
    eps_steps: float
    lr_inverse: bool
    lr_value: float
    lr_floor: float

    @property
    def n_q_states(self) -> int:
        return self.n_states * (self.horizon if self.time_in_state else 1)

    def scalars(self) -> tuple[Any, ...]:
        """The kernel's arguments after the arrays and the random blocks, in order."""
        return (
            self.accept_potential,
            self.fail_potential,
            self.d_max,
            self.scale,
            self.gamma,
            self.bootstrap_timeout,
            self.time_in_state,
            self.n_states,
            self.horizon,
            self.n_actions,
            self.n_outcomes,
            self.eps_start,
            self.eps_end,
            self.eps_steps,
            self.lr_inverse,
            self.lr_value,
            self.lr_floor,
        )


def kernel_inputs(
    product: Product, rewards: RewardTables, train: TrainConfig, episodes: int
) -> KernelInputs:
    budget = episodes * product.horizon
    return KernelInputs(
        next_state=np.ascontiguousarray(product.next_state.reshape(-1)),
        cum=np.ascontiguousarray(product.cumulative.reshape(-1)),
        end=np.where(
            product.is_accepting, 1, np.where(product.fails(train.terminate_on_reject), 2, 0)
        ).astype(np.int64),
        potential=rewards.potential,
        starts=product.starts,
        start_cum=start_cumulative(product.start_probs),
        accept_potential=rewards.accept_potential,
        fail_potential=rewards.fail_potential,
        d_max=rewards.d_max,
        scale=rewards.scale,
        gamma=rewards.discount,
        bootstrap_timeout=train.timeout == "bootstrap" and not train.time_in_state,
        horizon=product.horizon,
        n_states=product.n_states,
        n_actions=product.n_actions,
        n_outcomes=product.n_outcomes,
        time_in_state=train.time_in_state,
        eps_start=train.epsilon.start,
        eps_end=train.epsilon.end,
        eps_steps=train.epsilon.fraction * budget,
        lr_inverse=train.learning_rate.kind == "inverse",
        lr_value=train.learning_rate.value,
        lr_floor=train.learning_rate.floor,
    )


class Engine:
    """A Q table plus the kernel that trains blocks of episodes on it."""

    name = "base"

    def __init__(self, inputs: KernelInputs, q_init: float) -> None:
        self.inputs = inputs
        self.q_init = float(q_init)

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
        """A copy of the Q table."""
        raise NotImplementedError

    def q_view(self) -> NDArray[np.float64]:
        """The Q table for reading between blocks (may share memory with the learner)."""
        return self.q_table()


class PythonEngine(Engine):
    """The reference engine: the kernel's bytecode over Python lists."""

    name = "python"

    def __init__(self, inputs: KernelInputs, q_init: float) -> None:
        super().__init__(inputs, q_init)
        n, a = inputs.n_q_states, inputs.n_actions
        self.Q = [self.q_init] * (n * a)
        self.M = [self.q_init] * n
        self.C = [a] * n
        self.F = [0] * n
        k = inputs
        self._tables = tuple(
            arr.tolist() for arr in (k.next_state, k.cum, k.end, k.potential, k.starts, k.start_cum)
        )

    def q_table(self) -> NDArray[np.float64]:
        return np.array(self.Q, dtype=np.float64).reshape(-1, self.inputs.n_actions)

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
        self.Q = np.full(n * a, self.q_init)
        self.M = np.full(n, self.q_init)
        # the tie counts and first maxima are small: compact arrays keep them in cache
        small = np.int8 if a < 2**7 else (np.int16 if a < 2**15 else np.int32)
        self.C = np.full(n, a, dtype=small)
        self.F = np.zeros(n, dtype=small)

    def q_table(self) -> NDArray[np.float64]:
        return self.q_view().copy()

    def q_view(self) -> NDArray[np.float64]:
        return self.Q.reshape(-1, self.inputs.n_actions)

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        k = self.inputs
        steps, accepted = compiled_kernel(
            self.Q,
            self.M,
            self.C,
            self.F,
            k.next_state,
            k.cum,
            k.end,
            k.potential,
            k.starts,
            k.start_cum,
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
        rewards: RewardTables,
        train: TrainConfig,
        episodes: int,
        engine: str = "numba",
    ) -> None:
        self.inputs = kernel_inputs(product, rewards, train, episodes)
        self.learner = make_engine(engine, self.inputs, train.q_init)
        self.engine = self.learner.name
        self.horizon = self.episode_steps = product.horizon
        self.start_uniforms = len(product.starts) > 1
        self.tables = eval_tables(product)
        self.time_in_state = train.time_in_state

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None
    ) -> tuple[int, int]:
        return self.learner.train(rand, step0, ustart)

    def evaluate(
        self,
        pool: NDArray[np.float64],
        u: NDArray[np.float64],
        ustart: NDArray[np.float64] | None,
    ) -> tuple[int, float]:
        q = self.learner.q_view()
        tis = self.time_in_state
        successes = sampled_acceptance(self.tables, q, pool, u, tis, ustart)
        return successes, exact_acceptance(self.tables, q, pool, tis)

    def q_table(self) -> NDArray[np.float64]:
        return self.learner.q_table()

    def extra(self) -> dict[str, Any]:
        return {}
