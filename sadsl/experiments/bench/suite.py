"""Benchmarks of the RL backend: table building, value iteration, training steps/s,
evaluation per checkpoint (the dense sweep it replaced beside the kernel, measured in the
same run), and optionally one whole run and the whole default sweep (time split and peak
memory, each in a fresh process).

The previous commit's figures for what is no longer in the tree (its training kernel,
its whole sweep) come from ``benchmarks/bench_vs.py REV``, which runs the same probe in
both checkouts in turn."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...compile import compile_spec
from ...rl.learners import TIE_POOL, kernel_inputs, make_engine, product_tables, solve_product
from ...rl.learners.dense import dense_exact_acceptance
from ...rl.learners.evaluate import Evaluator, greedy_caches
from ...rl.methods import get_method
from ...rl.product import build_product
from ...rl.rewards import reward_tables
from ...rl.tasks import Task
from ...rl.tasks.loading import load_task
from .measure import one_run, whole_sweep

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
    rewards = reward_tables(product, get_method("symbolic"), task.train)
    inputs = kernel_inputs(product, rewards, task.train, episodes)
    rand = np.random.default_rng(0).random((episodes, task.horizon, 3))
    learner = make_engine(engine, inputs, rewards.initial_q(task.train.q_init))
    learner.train(rand[:2], 0)  # warm-up: numba compiles (or loads its cache) here
    best = 0.0
    for _ in range(repeat):
        learner = make_engine(engine, inputs, rewards.initial_q(task.train.q_init))
        t0 = time.perf_counter()
        steps, _acc = learner.train(rand, 0)
        best = max(best, steps / (time.perf_counter() - t0))
    return best, learner.name == engine


def _evaluation(task: Task, episodes: int, repeat: int) -> dict[str, float]:
    """Per checkpoint, on Q tables after 1, n/10, n/3 and n symbolic episodes (the task's
    state layout): the dense sweep (the previous evaluator), the mass-sweep kernel, the
    reuse check of an unchanged policy, and the sampled rollouts; medians over the tables
    of the best of ``repeat``."""
    cfg = task.train
    product = build_product(task)
    tables = product_tables(product)
    tis = product.time_in_state(cfg.time_in_state)
    rng = np.random.default_rng(0)
    dense, kernel, check, rollouts = [], [], [], []
    for n in sorted({1, max(episodes // 10, 1), max(episodes // 3, 1), episodes}):
        quick = dataclasses.replace(task, train=dataclasses.replace(cfg, eval_every=n))
        q = _train_q(quick, n)
        pool = rng.random(TIE_POOL)
        u = rng.random((cfg.eval_rollouts, product.horizon))
        us = rng.random(cfg.eval_rollouts) if len(tables.starts) > 1 else None
        flat, m, c, f, masks = greedy_caches(q, tables.n_states)
        caches = (flat, m, c.astype(np.int8), f.astype(np.int8), masks, pool)
        ev = Evaluator(tables, tis)
        ev.checkpoint(*caches)
        ev.exact()  # warm-up (numba loads its cache)

        def fresh(ev: Evaluator = ev) -> None:
            ev._read = -1  # forget the previous propagation: evaluate afresh
            ev.exact()

        def old(q: Any = q, pool: Any = pool) -> None:
            dense_exact_acceptance(tables, q, pool, tis)

        def sampled(ev: Evaluator = ev, u: Any = u, us: Any = us) -> None:
            ev.sampled(u, us)

        dense.append(_best(old, repeat))
        kernel.append(_best(fresh, repeat))
        check.append(_best(ev.exact, repeat))
        rollouts.append(_best(sampled, repeat))
    return {
        "eval_dense_ms": 1e3 * float(np.median(dense)),
        "eval_kernel_ms": 1e3 * float(np.median(kernel)),
        "eval_reuse_check_ms": 1e3 * float(np.median(check)),
        "eval_rollouts_ms": 1e3 * float(np.median(rollouts)),
        "eval_rollouts": cfg.eval_rollouts,
    }


def _train_q(task: Task, episodes: int) -> NDArray[np.float64]:
    from ..run import train

    q = train(task, "symbolic", 0, episodes=episodes).q
    assert q is not None
    return q


def bench(
    task_path: str | Path = "sequential",
    *,
    episodes: int | None = None,
    repeat: int = 3,
    run: bool = False,
    sweep: str | None = None,
) -> dict[str, Any]:
    """Measure everything ``sadsl bench`` prints; returns plain numbers.

    Training speed is measured over a whole training run (the task's episode budget,
    with its epsilon schedule), for each engine and for both state spaces; evaluation per
    checkpoint as :func:`_evaluation` says.  ``run=True`` adds one whole symbolic run of
    the task in a fresh process; ``sweep="full"`` or ``"quick"`` the default experiment.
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
    out["eval_layout"] = "tsq" if task.train.time_in_state else "sq"
    out.update(_evaluation(task, n, repeat))
    if run:
        out["run"] = one_run(task_path)
    if sweep is not None:
        out["sweep"] = whole_sweep(quick=sweep == "quick")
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
    layout = "(t, s, q)" if r["eval_layout"] == "tsq" else "(s, q)"
    dense, kernel = r["eval_dense_ms"], r["eval_kernel_ms"]
    lines += [
        f"  evaluation per checkpoint on {layout}, median over Q tables after 1 to "
        f"{r['episodes']} episodes:",
        f"    exact, dense sweep (before): {dense:8.2f} ms",
        f"    exact, mass sweep (now):     {kernel:8.2f} ms   "
        f"(before / now = {dense / kernel:.1f}x)",
        f"    exact, reused (unchanged):   {r['eval_reuse_check_ms']:8.2f} ms   (the check)",
        f"    {r['eval_rollouts']} sampled rollouts:       {r['eval_rollouts_ms']:8.2f} ms",
    ]
    if "run" in r:
        lines += _whole("one run", r["run"])
    if "sweep" in r:
        lines += _whole("sweep", r["sweep"])
    return "\n".join(lines)


def _whole(label: str, w: dict[str, Any]) -> list[str]:
    if label == "one run":
        head = f"  one run ({w['task']}, {w['method']}, {w['steps']:,} steps):"
    else:
        head = f"  the default sweep{' (--quick)' if w['quick'] else ''}: {w['runs']} runs:"
    lines = [
        head,
        f"    wall {w['wall_seconds']:.1f} s, cpu {w['cpu_seconds']:.1f} s; in the runs: "
        f"training {w['train_seconds']:.1f} s, exact evaluation {w['exact_seconds']:.1f} s, "
        f"sampled rollouts {w['sampled_seconds']:.1f} s",
        f"    peak memory {w['peak_mb']:.0f} MB",
    ]
    if "runtime_mb" in w:
        lines[-1] += f" (a 1-episode reach run: {w['runtime_mb']:.0f} MB: Python, numpy, numba)"
    return lines
