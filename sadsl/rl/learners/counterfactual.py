"""The engines of counterfactual Q-learning (``counterfactual = true``, docs/counterfactual.md).

They are :mod:`.qlearning`'s engines with :mod:`.kernel_cf`'s kernel (Toro Icarte et al.,
JAIR 2022, CRM) instead of the plain one: the same tables, caches and uniforms, plus the
location-level tables the counterfactual loop reads, :func:`location_tables`.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..product import Product
from .jit import numba_available
from .kernel_cf import compiled_cf_kernel, reference_cf_kernel
from .qlearning import ENGINES, Engine, KernelInputs, NumbaEngine, PythonEngine

__all__ = ["location_tables", "make_cf_engine"]


def location_tables(
    product: Product, end: NDArray[np.int64]
) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
    """``DELTA[q * n_env + s] = delta(q, v(s))`` (SEMANTICS.md 6, the guard read on the
    state entered), ``SKIP[q]`` (1 where entering location q ends the episode in every
    state, by the end codes ``end`` of the configuration: the accepting sink when
    acceptance is terminal, the rejecting sink with ``terminate_on_reject``; their rows are
    never read, so they are no counterfactual sources) and ``n_env``."""
    n_env = product.n_env_states
    delta = np.ascontiguousarray(product.delta.reshape(-1), dtype=np.int64)
    ends = end.reshape(product.n_locations, n_env)
    skip = ((ends == 1) | (ends == 2)).all(axis=1).astype(np.int64)
    return delta, skip, n_env


class CounterfactualPythonEngine(PythonEngine):
    """The reference engine running the counterfactual kernel."""

    def __init__(self, inputs: KernelInputs, q_init: float, product: Product) -> None:
        super().__init__(inputs, q_init)
        delta, skip, n_env = location_tables(product, inputs.end)
        self._locations = (delta.tolist(), skip.tolist(), n_env)

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        steps = rand.reshape(-1).tolist()
        starts = ustart.tolist() if ustart is not None else []
        out: tuple[int, int] = reference_cf_kernel(
            *self.caches(),
            *self.options,
            *self._tables,
            steps,
            starts,
            len(rand),
            *self.inputs.scalars(),
            step0,
            *self._locations,
        )
        return out


class CounterfactualNumbaEngine(NumbaEngine):
    """The compiled engine running the counterfactual kernel."""

    def __init__(self, inputs: KernelInputs, q_init: float, product: Product) -> None:
        super().__init__(inputs, q_init)
        self._locations: tuple[Any, ...] = location_tables(product, inputs.end)

    def train(
        self, rand: NDArray[np.float64], step0: int, ustart: NDArray[np.float64] | None = None
    ) -> tuple[int, int]:
        k = self.inputs
        steps, accepted = compiled_cf_kernel(
            *self.caches(),
            *self.options,
            *k.arrays(),
            np.ascontiguousarray(rand).reshape(-1),
            np.ascontiguousarray(ustart if ustart is not None else np.zeros(0)),
            len(rand),
            *k.scalars(),
            step0,
            *self._locations,
        )
        return int(steps), int(accepted)


def make_cf_engine(name: str, inputs: KernelInputs, q_init: float, product: Product) -> Engine:
    """:func:`~sadsl.rl.learners.qlearning.make_engine` for counterfactual Q-learning."""
    if name == "python":
        return CounterfactualPythonEngine(inputs, q_init, product)
    if name == "numba":
        if numba_available():
            return CounterfactualNumbaEngine(inputs, q_init, product)
        warnings.warn(
            "numba is not installed: using the plain-Python engine (pip install 'sadsl[rl]')",
            RuntimeWarning,
            stacklevel=2,
        )
        return CounterfactualPythonEngine(inputs, q_init, product)
    raise ValueError(f"unknown engine {name!r} (use {' or '.join(map(repr, ENGINES))})")
