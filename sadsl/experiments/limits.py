"""How much memory a training run needs, estimated before anything is allocated.

A run holds its Q table (with time in the state, one row per step of the horizon and
product state), the block of training uniforms (up to 512 episodes x horizon x 3) and the
evaluation uniforms (rollouts x horizon).  :func:`check_run_memory` refuses (T021) a run
whose estimate exceeds :data:`RUN_MEMORY_LIMIT`, naming the estimate and the limit, so a
huge horizon or product stops with a message instead of a ``MemoryError``.

>>> from sadsl.support.sizes import format_bytes
>>> format_bytes(run_bytes(612, 9, 25, True, 500, 100))
'1.65 MiB'
"""

from __future__ import annotations

from ..errors import TaskError
from ..support.sizes import format_bytes

__all__ = ["RUN_MEMORY_LIMIT", "check_run_memory", "run_bytes"]

#: The largest estimate of :func:`run_bytes` that :func:`sadsl.train` accepts (4 GiB).
RUN_MEMORY_LIMIT = 4 * 2**30

_BLOCK = 512  # episodes per block of training uniforms (sadsl/experiments/run.py)
_ROW_EXTRA = 8 + 8 + 2 + 2  # per Q row: its maximum, tie count, first maximum, tie mask


def run_bytes(
    states: int,
    actions: int,
    horizon: int,
    time_in_state: bool,
    episodes: int,
    rollouts: int,
    tables: int = 1,
) -> int:
    """Bytes of a run's Q table and random blocks (product ``states`` x ``actions``);
    ``tables``: tables of that size (Double Q-learning keeps two, per-pair step sizes a
    table of visit counts)."""
    rows = states * (horizon if time_in_state else 1)
    q = rows * (tables * actions * 8 + _ROW_EXTRA)
    return q + min(episodes, _BLOCK) * horizon * 3 * 8 + rollouts * horizon * 8


def check_run_memory(
    task: str,
    states: int,
    actions: int,
    horizon: int,
    time_in_state: bool,
    episodes: int,
    rollouts: int,
    *,
    tables: int = 1,
) -> None:
    """Raise :class:`~sadsl.errors.TaskError` (T021) if the run would need too much memory."""
    need = run_bytes(states, actions, horizon, time_in_state, episodes, rollouts, tables)
    if need <= RUN_MEMORY_LIMIT:
        return
    tis = " with time in the state" if time_in_state else ""
    raise TaskError.single(
        "T021",
        f"task {task}: training would need about {format_bytes(need)} ({states:,} product "
        f"states x {actions} actions{tis}, horizon {horizon:,}), more than the limit of "
        f"{format_bytes(RUN_MEMORY_LIMIT)}",
        None,
        "shorten the horizon"
        + (", or set time_in_state = false" if time_in_state else "")
        + ", or shrink the environment",
    )
