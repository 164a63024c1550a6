"""Benchmarks of the RL backend: table building, value iteration, training steps/s."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..api import load_task
from ..compile import compile_spec
from ..rl.learners import kernel_inputs, make_engine, solve_product
from ..rl.product import build_product
from ..rl.rewards import reward_tables
from ..rl.tasks import Task

__all__ = ["AUTHORS_STEPS_PER_SECOND", "bench"]

AUTHORS_STEPS_PER_SECOND = 7_500  # the upper end of the authors' code (issue 6)


def _best(fn: Any, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _steps_per_second(task: Task, engine: str, episodes: int, repeat: int) -> tuple[float, bool]:
    product = build_product(task)
    rewards = reward_tables(product, "symbolic", task.train)
    inputs = kernel_inputs(product, rewards, task.train, episodes)
    rand = np.random.default_rng(0).random((episodes, task.horizon, 3))
    learner = make_engine(engine, inputs, task.train.q_init)
    learner.train(rand[:2], 0)  # warm-up: numba compiles (or loads its cache) here
    best = 0.0
    for _ in range(repeat):
        learner = make_engine(engine, inputs, task.train.q_init)
        t0 = time.perf_counter()
        steps, _acc = learner.train(rand, 0)
        best = max(best, steps / (time.perf_counter() - t0))
    return best, learner.name == engine


def bench(
    task_path: str | Path = "sequential",
    *,
    episodes: int | None = None,
    repeat: int = 3,
) -> dict[str, Any]:
    """Measure everything ``sadsl bench`` prints; returns plain numbers.

    Training speed is measured over a whole training run (the task's episode budget,
    with its epsilon schedule), for each engine and for both state spaces.
    """
    task = load_task(task_path)
    build = _best(lambda: build_product(task, compile_spec(task.spec)).next_state, repeat)
    product = build_product(task)
    vi = _best(lambda: solve_product(product), repeat)
    out: dict[str, Any] = {
        "task": task.name,
        "product_states": product.n_states,
        "horizon": task.horizon,
        "table_build_seconds": build,
        "value_iteration_seconds": vi,
    }
    n = episodes if episodes is not None else task.train.episodes
    out["episodes"] = n
    for tis in (False, True):
        t = dataclasses.replace(task, train=dataclasses.replace(task.train, time_in_state=tis))
        key = "tsq" if tis else "sq"
        nb, compiled = _steps_per_second(t, "numba", n, repeat)
        py, _ = _steps_per_second(t, "python", n, 1)
        out[f"numba_steps_per_second_{key}"] = nb if compiled else float("nan")
        out[f"python_steps_per_second_{key}"] = py
    return out


def format_bench(r: dict[str, Any]) -> str:
    lines = [
        f"task {r['task']}: {r['product_states']} product states, horizon {r['horizon']}, "
        f"symbolic reward, {r['episodes']} training episodes per measurement",
        f"  table build (compile + product): {r['table_build_seconds'] * 1000:8.1f} ms",
        f"  value iteration (p*):            {r['value_iteration_seconds'] * 1000:8.1f} ms",
    ]
    for key, label in (("sq", "states (s, q)"), ("tsq", "states (t, s, q)")):
        nb, py = r[f"numba_steps_per_second_{key}"], r[f"python_steps_per_second_{key}"]
        lines.append(f"  training on {label}:")
        if nb != nb:  # NaN: the numba engine fell back to Python
            lines.append("    numba engine:  not installed (pip install 'sadsl[rl]')")
            lines.append(f"    python engine: {py:14,.0f} steps/s")
            continue
        lines.append(f"    numba engine:  {nb:14,.0f} steps/s")
        lines.append(f"    python engine: {py:14,.0f} steps/s   (numba / python = {nb / py:5.1f}x)")
        authors = AUTHORS_STEPS_PER_SECOND
        lines.append(
            f"    vs the authors' code ({authors:,} steps/s): "
            f"numba {nb / authors:,.0f}x, python {py / authors:,.0f}x"
        )
    return "\n".join(lines)
