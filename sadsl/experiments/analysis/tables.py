"""A sweep's tables: ``curves.csv`` (every run's curve) and ``pooled.csv`` (per group and
checkpoint), written a whole column at a time, with ``summary.json`` beside them.

Every cell is what the csv module writes for the value: an integral value as an integer,
any other by ``repr``; a text cell quoted when it must be.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from ...support.outputs import atomic_write_text
from ..run import CURVE_COLUMNS
from .aggregate import POOLED_COLUMNS, Report, pooled
from .summary import summary_document

__all__ = ["write_tables"]


def write_tables(
    report: Report, out_dir: str | Path, document: dict[str, Any] | None = None
) -> list[Path]:
    """``curves.csv`` (every run's curve), ``pooled.csv`` (per task, method, configuration
    and checkpoint) and ``summary.json`` (``document``, by default the groups without the
    seed-level statistics).  The configuration is the last column of both CSV files."""
    d = Path(out_dir)
    parts = [",".join(("task", "method", "seed", *CURVE_COLUMNS, "configuration")) + "\n"]
    for r in report.runs:
        lead = f"{_cell(r.task)},{_cell(r.method)},{r.seed},"
        parts.append(_rows(lead, [r.curve[c] for c in CURVE_COLUMNS], "," + _cell(r.configuration)))
    atomic_write_text(d / "curves.csv", "".join(parts))
    cols = POOLED_COLUMNS
    parts = [",".join(("task", "method", *cols, "configuration")) + "\n"]
    for s in report.summaries:
        p = pooled(report.group(s.task, s.method, s.configuration))
        lead = f"{_cell(s.task)},{_cell(s.method)},"
        parts.append(_rows(lead, [p[c] for c in cols], "," + _cell(s.configuration)))
    atomic_write_text(d / "pooled.csv", "".join(parts))
    if document is None:
        document = summary_document(report)
    atomic_write_text(d / "summary.json", json.dumps(document, indent=2) + "\n")
    return [d / "curves.csv", d / "pooled.csv", d / "summary.json"]


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def _column(values: list[float]) -> list[str]:
    """:func:`_num` of every value, a whole column at a time: integral values as integers
    (all at once when the column is integral), the others by ``repr`` (C)."""
    a = np.asarray(values, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        integral = np.isfinite(a) & (a == np.floor(a))
    if integral.all() and (np.abs(a) < 2.0**62).all():
        return list(map(str, a.astype(np.int64).tolist()))
    out = list(map(repr, a.tolist()))
    for i in np.flatnonzero(integral).tolist():
        out[i] = str(int(a[i]))
    return out


def _rows(lead: str, columns: list[list[float]], tail: str) -> str:
    """CSV lines ``lead`` + the columns' cells (:func:`_num`) + ``tail``, one per index."""
    cells = [_column(c) for c in columns]
    body = "\n".join(lead + ",".join(row) + tail for row in zip(*cells, strict=True))
    return body + "\n" if body else ""


def _cell(text: str) -> str:
    """A CSV cell as the csv module writes it (quoted when it must be)."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow((text,))
    return buf.getvalue()
