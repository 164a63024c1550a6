"""The Train button's job: one run of :func:`sadsl.train`, its exact curve sent as it grows.

The run is the CLI's ``sadsl train TASK --method M --seed S --episodes N [--configuration
C]`` on the page's spec and task file; each checkpoint's exact acceptance probability is
sent to the page as an event, and the run's summary is the result.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

__all__ = ["train_job"]

JSON = dict[str, Any]
_MIN_GAP = 0.05  # seconds between two events (a fast run's points are batched)


def train_job(payload: JSON, emit: Callable[[JSON], None]) -> JSON:
    """Train, emitting ``{"points": [[episode, exact], ...]}`` events; return the summary."""
    from ..experiments.run import train
    from ..rl.product import build_product
    from .inputs import build_task, parse_spec

    task = build_task(payload, parse_spec(payload))
    configuration = payload.get("configuration") or task.train.name
    task = task.configured(str(configuration))
    episodes = payload.get("episodes")
    if episodes is not None:
        task = dataclasses.replace(task, train=dataclasses.replace(task.train, episodes=episodes))
    product = build_product(task)
    pending: list[list[float]] = []
    last = [0.0]

    import time

    def progress(done: int, total: int, exact: float) -> None:
        pending.append([done, exact])
        now = time.monotonic()
        if now - last[0] >= _MIN_GAP or done == total:
            emit({"points": list(pending), "total": total})
            pending.clear()
            last[0] = now

    record = train(
        task,
        str(payload.get("method", "symbolic")),
        payload.get("seed", 0),
        episodes=task.train.episodes,
        engine=str(payload.get("engine", "numba")),
        product=product,
        progress=progress,
        keep_q=False,
    )
    if pending:
        emit({"points": pending, "total": task.train.episodes})
    summary = record.summary()
    return {"ok": True, "summary": summary, "p_star": record.p_star}
