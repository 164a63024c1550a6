"""How much memory a training run needs, estimated before anything is allocated.

A run holds its Q table (with time in the state, one row per step of the horizon and
product state), the block of training uniforms (up to 512 episodes x horizon x 3) and the
evaluation uniforms (rollouts x horizon).  :func:`check_run_memory` refuses (T021) a run
whose estimate exceeds :data:`RUN_MEMORY_LIMIT`, naming the estimate and the limit, so a
huge horizon or product stops with a message instead of a ``MemoryError``.

>>> from sadsl.support.sizes import format_bytes
>>> format_bytes(run_bytes(RunSize(612, 9, 25, True, 500, 100)))
'1.65 MiB'
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import TaskError
from ..support.sizes import format_bytes

__all__ = ["RUN_MEMORY_LIMIT", "RunSize", "check_run_memory", "run_bytes"]

#: The largest estimate of :func:`run_bytes` that :func:`sadsl.train` accepts (4 GiB).
RUN_MEMORY_LIMIT = 4 * 2**30

_BLOCK = 512  # episodes per block of training uniforms (sadsl/experiments/run.py)
_ROW_EXTRA = 8 + 8 + 2 + 2  # per Q row: its maximum, tie count, first maximum, tie mask


@dataclass(frozen=True, slots=True)
class RunSize:
    """What a run's memory depends on: the product's ``states`` x ``actions``, the
    ``horizon`` (a Q row per step of it with ``time_in_state``), the ``episodes`` and
    evaluation ``rollouts``, and ``tables``: Q tables of that size (Double Q-learning
    keeps two, per-pair step sizes a table of visit counts)."""

    states: int
    actions: int
    horizon: int
    time_in_state: bool
    episodes: int
    rollouts: int
    tables: int = 1


def run_bytes(size: RunSize) -> int:
    """Bytes of a run's Q table and random blocks."""
    rows = size.states * (size.horizon if size.time_in_state else 1)
    q = rows * (size.tables * size.actions * 8 + _ROW_EXTRA)
    block = min(size.episodes, _BLOCK) * size.horizon * 3 * 8
    return q + block + size.rollouts * size.horizon * 8


def check_run_memory(task: str, size: RunSize) -> None:
    """Raise :class:`~sadsl.errors.TaskError` (T021) if the run would need too much memory."""
    need = run_bytes(size)
    if need <= RUN_MEMORY_LIMIT:
        return
    tis = " with time in the state" if size.time_in_state else ""
    raise TaskError.single(
        "T021",
        f"task {task}: training would need about {format_bytes(need)} ({size.states:,} product "
        f"states x {size.actions} actions{tis}, horizon {size.horizon:,}), more than the limit "
        f"of {format_bytes(RUN_MEMORY_LIMIT)}",
        None,
        "shorten the horizon"
        + (", or set time_in_state = false" if size.time_in_state else "")
        + ", or shrink the environment",
    )
