"""Phi(s, q) of one location as plain data for the page: a grid or a table.

Two or more int variables give a grid over the plane :func:`sadsl.render.plane.plane`
picks (the other variables at the task's start state, else at their lower bounds), with the
cells no episode of the task can enter marked as walls; one int variable gives a table;
real variables have no dense table, so there is nothing to draw.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from ..compile import CompiledSpec
    from ..rl.tasks import Task

__all__ = ["potential_view"]

JSON = dict[str, Any]


def _number(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _points(compiled: CompiledSpec, task: Task) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """The task's states as valuations of the spec's variables, and which are reachable."""
    import numpy as np

    mdp = task.mdp
    names = [v.name for v in compiled.space.variables]
    idx = [mdp.label_names.index(n) for n in names]
    return mdp.labels[:, idx].astype(np.int64), np.asarray(mdp.reachable, dtype=bool)


def potential_view(compiled: CompiledSpec, task: Task | None, name: str, rows: int) -> JSON:
    """The page's view of Phi(., name): ``kind`` is ``grid``, ``table`` or ``none``."""
    q = compiled.location_index(name)
    head: JSON = {"location": name, "eta": _number(float(compiled.eta[q]))}
    variables = compiled.space.variables
    if compiled.potential is None or not compiled.space.finite_int:
        why = (
            "Phi is drawn for specs over int variables with dense tables; this spec has "
            + ", ".join(f"{v.name} : {v.kind}" for v in variables)
        )
        return {**head, "kind": "none", "message": why}
    if len(variables) >= 2:
        return {**head, **_grid(compiled, task, q)}
    return {**head, **_table(compiled, task, q, rows)}


def _grid(compiled: CompiledSpec, task: Task | None, q: int) -> JSON:
    from ..render.plane import plane, plane_axes

    assert compiled.potential is not None
    variables = compiled.space.variables
    names = [v.name for v in variables]
    row, col = plane_axes(compiled)
    points = reachable = None
    if task is not None:
        points, reachable = _points(compiled, task)
        first = [int(v) for v in points[int(task.mdp.start_states[0])]]
    else:
        first = [int(v.lo) for v in variables]
    at = {names[i]: first[i] for i in range(len(names)) if i not in (row, col)}
    p = plane(compiled, at=at)
    values = compiled.potential[q][p.index(compiled)]
    if row > col:
        values = values.T
    lo = [int(v.lo) for v in variables]
    out: JSON = {
        "kind": "grid",
        "row": {"name": names[row], "lo": lo[row], "hi": int(variables[row].hi)},
        "col": {"name": names[col], "lo": lo[col], "hi": int(variables[col].hi)},
        "values": [[_number(float(x)) for x in line] for line in values.tolist()],
        "caption": p.caption,
        "walls": [],
        "start": None,
    }
    if points is not None and reachable is not None:
        on = [True] * len(points)
        for i, value in at.items():
            k = names.index(i)
            on = [a and int(pt[k]) == value for a, pt in zip(on, points, strict=True)]
        seen = {
            (int(pt[row]) - lo[row], int(pt[col]) - lo[col])
            for pt, ok, r in zip(points, on, reachable, strict=True)
            if ok and r
        }
        out["walls"] = [
            [r, c] for r in range(len(values)) for c in range(len(values[0])) if (r, c) not in seen
        ]
        out["start"] = [first[row] - lo[row], first[col] - lo[col]]
    return out


def _table(compiled: CompiledSpec, task: Task | None, q: int, rows: int) -> JSON:
    assert compiled.potential is not None
    variables = compiled.space.variables
    lo = [int(v.lo) for v in variables]
    table = compiled.potential[q]
    if task is not None:
        points, reachable = _points(compiled, task)
        cells = sorted(
            {tuple(int(x) for x in pt) for pt, r in zip(points, reachable, strict=True) if r}
        )
    else:
        cells = [(lo[0] + i,) for i in range(table.shape[0])]
    body = [
        [*cell, _number(float(table[tuple(c - lo[i] for i, c in enumerate(cell))]))]
        for cell in cells[:rows]
    ]
    return {
        "kind": "table",
        "columns": [v.name for v in variables] + ["Φ"],
        "rows": body,
        "truncated": len(cells) > rows,
    }
