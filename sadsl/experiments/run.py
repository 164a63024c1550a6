"""One training run: the one checkpoint loop every learner uses, and its run record.

Randomness: ``SeedSequence(seed)`` spawns a training stream and an evaluation stream.
Training draws three uniforms per (episode, step) in blocks (four with Double
Q-learning; plus one per episode that
picks the start state, when the MDP has several), so the numbers depend neither on the
engine, nor on block sizes, nor on how often the run is evaluated.  At a checkpoint the
evaluation stream gives the tie-breaking pool, then the rollouts' outcome uniforms (then
their start uniforms).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import TaskError
from ..rl.learners import TIE_POOL, solve_product
from ..rl.learners.factory import make_learner
from ..rl.learners.qlearning import ENGINES
from ..rl.methods import get_method, method_names, methods
from ..rl.product import Product, build_product
from ..rl.tasks import Task, TrainConfig
from ..support.arguments import arg, check_choice, check_instance
from ..support.outputs import atomic_write_bytes, atomic_write_text, make_directory
from ..support.values import EPISODES, SEED
from .limits import RunSize, check_run_memory

__all__ = [
    "CURVE_COLUMNS",
    "ProgressFn",
    "RunRecord",
    "checkpoints",
    "curve_csv",
    "npy_parts",
    "run_dir_name",
    "train",
    "train_fields",
    "write_run",
]

CURVE_COLUMNS = (
    "episode",
    "steps",
    "successes",
    "rollouts",
    "sampled_acceptance",
    "exact_acceptance",
)
_BLOCK = 512  # episodes per kernel call (memory bound for the random block)

ProgressFn = Callable[[int, int, float], None]  # (episodes done, total, last exact acceptance)


@dataclass
class RunRecord:
    """The outcome of one run: learning curve, final Q, timing and the configuration."""

    task: str
    method: str
    seed: int
    engine: str
    episodes: int
    horizon: int
    p_star: float
    curve: dict[str, list[float]] = field(default_factory=dict, repr=False)
    q: NDArray[np.float64] | None = field(default=None, repr=False)
    train_seconds: float = 0.0
    sampled_seconds: float = 0.0
    exact_seconds: float = 0.0
    exact_reused: int = 0
    steps: int = 0
    accepted_training_episodes: int = 0
    extra: dict[str, Any] = field(default_factory=dict)
    configuration: str = "default"

    @property
    def eval_seconds(self) -> float:
        """Time spent evaluating: sampled rollouts and exact values (each computes the
        greedy actions of the rows it visits)."""
        return self.sampled_seconds + self.exact_seconds

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.train_seconds if self.train_seconds > 0 else float("nan")

    @property
    def final_exact(self) -> float:
        return (
            float(self.curve["exact_acceptance"][-1])
            if self.curve.get("exact_acceptance")
            else float("nan")
        )

    def summary(self) -> dict[str, Any]:
        return {
            "task": self.task,
            "method": self.method,
            "configuration": self.configuration,
            "seed": self.seed,
            "engine": self.engine,
            "episodes": self.episodes,
            "horizon": self.horizon,
            "p_star": self.p_star,
            "steps": self.steps,
            "accepted_training_episodes": self.accepted_training_episodes,
            "train_seconds": round(self.train_seconds, 6),
            "eval_seconds": round(self.eval_seconds, 6),
            "sampled_seconds": round(self.sampled_seconds, 6),
            "exact_seconds": round(self.exact_seconds, 6),
            "exact_reused": self.exact_reused,
            "steps_per_second": round(self.steps_per_second, 1),
            "final_exact_acceptance": self.final_exact,
            "checkpoints": len(self.curve.get("episode", [])),
            **self.extra,
        }


def checkpoints(episodes: int, every: int) -> list[int]:
    """Evaluate after episodes 1, 1+f, 1+2f, ... and after the last episode."""
    points = list(range(1, episodes + 1, every))
    if points[-1] != episodes:
        points.append(episodes)
    return points


def run_dir_name(task: str, method: str, seed: int, configuration: str = "") -> str:
    """``TASK__METHOD__SEED``, with ``__CONFIGURATION`` for a task's other configurations."""
    name = f"{task}__{method}__{seed}"
    return f"{name}__{configuration}" if configuration else name


def train(
    task: Task,
    method: str = "symbolic",
    seed: int = 0,
    *,
    episodes: int | None = None,
    engine: str = "numba",
    product: Product | None = None,
    progress: ProgressFn | None = None,
    keep_q: bool = True,
) -> RunRecord:
    """Train one learner on ``task`` with a registered ``method`` (``sadsl.rl.method_names()``);
    ``keep_q=False`` leaves the final Q table out of the record (a sweep saves memory)."""
    n_episodes, seed = _checked(task, method, seed, episodes, engine)
    m = get_method(method)
    product = product if product is not None else build_product(task)
    cfg = task.train
    tis = product.time_in_state(cfg.time_in_state)  # "auto" resolved for this product
    resolved = dataclasses.replace(cfg, time_in_state=tis)  # the protocol of the run
    tables = 1 + (cfg.learner == "double") + (cfg.learning_rate.kind == "visits")
    check_run_memory(
        task.name,
        RunSize(
            product.n_states,
            product.n_actions,
            product.horizon,
            tis,
            n_episodes,
            cfg.eval_rollouts,
            tables,
        ),
    )
    learner = make_learner(m, task, product, cfg, n_episodes, engine)
    train_ss, eval_ss = np.random.SeedSequence(seed).spawn(2)
    train_rng, eval_rng = np.random.default_rng(train_ss), np.random.default_rng(eval_ss)
    record = RunRecord(
        task.name,
        method,
        seed,
        learner.engine,
        n_episodes,
        learner.horizon,
        solve_product(product).p_star,
        configuration=task.train.name,
    )
    curve: dict[str, list[float]] = {c: [] for c in CURVE_COLUMNS}
    done = steps = accepted = 0
    seconds = [0.0, 0.0, 0.0]  # training, sampled (with fixing the policy), exact
    clock = time.perf_counter
    starts = learner.start_uniforms
    for point in checkpoints(n_episodes, cfg.eval_every):
        while done < point:
            block = min(point - done, _BLOCK)
            rand = train_rng.random((block, learner.episode_steps, learner.step_uniforms))
            ustart = train_rng.random(block) if starts else None
            t0 = clock()
            n_steps, n_acc = learner.train(rand, steps, ustart)
            seconds[0] += clock() - t0
            steps += n_steps
            accepted += n_acc
            done += block
        pool = eval_rng.random(TIE_POOL)
        u = eval_rng.random((cfg.eval_rollouts, learner.horizon))
        us = eval_rng.random(cfg.eval_rollouts) if starts else None
        t0 = clock()
        learner.checkpoint(pool)
        successes = learner.sampled(u, us)
        t1 = clock()
        exact = learner.exact()
        seconds[1] += t1 - t0
        seconds[2] += clock() - t1
        for key, value in zip(
            CURVE_COLUMNS,
            (done, steps, successes, cfg.eval_rollouts, successes / cfg.eval_rollouts, exact),
            strict=True,
        ):
            curve[key].append(value)
        if progress is not None:
            progress(done, n_episodes, exact)
    # Once, at the end (a scan per checkpoint would cost more than the evaluation): a
    # non-finite value, once in Q, stays there, so no number of the run is reported.
    _check_finite(learner, task.name, done)
    record.curve = curve
    record.q = learner.q_table() if keep_q else None
    record.train_seconds, record.sampled_seconds, record.exact_seconds = seconds
    record.exact_reused = learner.exact_reused
    record.steps, record.accepted_training_episodes = steps, accepted
    record.extra = learner.extra()
    if task.overrides:  # the keys set from outside the task file (--set, load_task(...))
        record.extra["overrides"] = {f"{o.section}.{o.key}": o.value for o in task.overrides}
    record.extra["protocol"] = protocol(resolved, n_episodes)
    return record


def protocol(cfg: TrainConfig, episodes: int) -> dict[str, Any]:
    """The protocol a run used, every key with its effective value (JSON): the task
    file's ``[train]`` table, its configuration and any override applied (``"auto"``
    resolved for the run's product)."""
    out: dict[str, Any] = json.loads(json.dumps(train_fields(cfg)))
    out["episodes"] = episodes
    out["configuration"] = out.pop("name")
    out["method_episodes"] = dict(cfg.method_episodes)
    return out


def train_fields(cfg: TrainConfig) -> dict[str, Any]:
    """Every field of ``cfg``, each registered method's constant as a key of its own
    (``kappa``, ``beta``; its default where ``cfg`` does not set it, as for a
    :func:`sadsl.make_task` task): what a run's protocol shows and a sweep's fingerprint
    digests."""
    out = dataclasses.asdict(cfg)
    given = dict(out.pop("constants"))
    for method in methods().values():
        for constant in method.constants:
            out[constant.name] = given.get(constant.name, constant.default)
    return out


def _checked(
    task: object, method: object, seed: object, episodes: object, engine: object
) -> tuple[int, int]:
    """The public boundary of :func:`train`: (episodes, seed), or an argument error."""
    check_instance(arg("sadsl.train", "task"), task, Task, "a Task", "load one: sadsl.load_task")
    assert isinstance(task, Task)
    check_choice(arg("sadsl.train", "method"), method, method_names())
    check_choice(arg("sadsl.train", "engine"), engine, ENGINES)
    n = task.train.episodes_of(str(method)) if episodes is None else episodes
    return EPISODES.check(arg("sadsl.train", "episodes"), n), SEED.check(
        arg("sadsl.train", "seed"), seed
    )


def _check_finite(learner: object, task: str, done: int) -> None:
    """T022 when the Q table holds NaN or +-inf: no number of the run is reported (a
    reward constant set past what float64 holds, through TrainConfig directly)."""
    caches = getattr(getattr(learner, "learner", None), "caches", None)
    if caches is None:  # the tau-MDP clips its rewards: its values stay finite
        return
    q = np.asarray(caches()[0], dtype=np.float64)
    bad = int(q.size - np.count_nonzero(np.isfinite(q)))
    if bad:
        raise TaskError.single(
            "T022",
            f"{task}: after {done:,} episodes the Q table holds {bad:,} value(s) that are not "
            "finite (NaN or +-inf): the rewards overflow float64, so no acceptance is reported",
            None,
            "lower reward_scale, d_max, kappa or q_init (each is at most 1e12 in a task file)",
        )


def curve_csv(record: RunRecord) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CURVE_COLUMNS)
    n = len(record.curve.get("episode", []))
    for i in range(n):
        row = [record.curve[c][i] for c in CURVE_COLUMNS]
        writer.writerow(
            [
                int(row[0]),
                int(row[1]),
                int(row[2]),
                int(row[3]),
                f"{row[4]:.6f}",
                repr(float(row[5])),
            ]
        )
    return buf.getvalue()


def npy_parts(array: NDArray[Any]) -> tuple[bytes, memoryview]:
    """The bytes of ``np.save(array)`` as (header, the array's own memory): written without
    copying a table that may be tens of megabytes."""
    a = np.ascontiguousarray(array)
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, np.lib.format.header_data_from_array_1_0(a))
    return head.getvalue(), a.reshape(-1).view(np.uint8).data


def write_run(record: RunRecord, out_dir: str | Path, *, save_q: bool = True) -> Path:
    """Write ``curve.csv``, ``q.npy`` (unless ``save_q`` is false) and, last, ``run.json``
    under ``out_dir``, each atomically: a run with a ``run.json`` is complete."""
    d = Path(out_dir)
    make_directory(d)
    atomic_write_text(d / "curve.csv", curve_csv(record))
    if save_q and record.q is not None:
        atomic_write_bytes(d / "q.npy", npy_parts(record.q))
    atomic_write_text(d / "run.json", json.dumps(record.summary(), indent=2) + "\n")
    return d
