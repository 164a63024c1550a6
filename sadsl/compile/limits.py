"""How large the dense tables may be: the cell limit of ``dense=None`` and the memory limit.

Two numbers, both documented in docs/compiled-format.md:

* :data:`DENSE_LIMIT` - ``dense=None`` (``--dense auto``) enumerates the domain, and keeps
  the ``next``/``potential`` tables, when locations x cells is at most this;
* :data:`TABLE_MEMORY_LIMIT` - whenever the domain is enumerated, the memory the tables
  need is estimated first (:func:`table_bytes`) and compiling stops with E604 if the
  estimate exceeds the limit (``max_table_bytes=``, ``--max-table-memory``), before
  anything is allocated;
* writing the tables *as JSON* (the default ``--tables json``) builds Python lists and
  text from them, about :data:`JSON_CELL_BYTES` per cell, an order of magnitude more
  than the arrays: :func:`check_json_memory` estimates it against the same limit (E605)
  before anything is built (``--tables npz`` writes the arrays as they are).

>>> table_bytes(4, (25, 25))        # the sequential task: 4 locations on a 25 x 25 grid
45000
>>> from sadsl.support.sizes import format_bytes
>>> format_bytes(table_bytes(2, (1_000_000_001, 1_000_000_001)))
'45.1 EiB'
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..errors import CompileError
from ..support.sizes import format_bytes

__all__ = [
    "DENSE_LIMIT",
    "JSON_CELL_BYTES",
    "TABLE_MEMORY_LIMIT",
    "check_json_memory",
    "check_table_memory",
    "json_bytes",
    "table_bytes",
]

#: ``dense=None`` keeps the dense tables up to this many locations x cells.
DENSE_LIMIT = 10_000_000
#: The default largest estimate of :func:`table_bytes` that compiling accepts (2 GiB).
TABLE_MEMORY_LIMIT = 2 * 2**30

_TEMPORARIES = 4  # float64 grids alive at once while one location's row is computed


def _index_bytes(n_locations: int) -> int:
    return 2 if n_locations < 2**15 else 4


def table_bytes(n_locations: int, shape: Sequence[int]) -> int:
    """Peak bytes of building ``next`` and ``potential`` for a grid of ``shape``.

    ``next`` (int16, or int32 from 2^15 locations) and ``potential`` (float64) have one
    entry per location and cell; building a location's row needs a few more float64 grids.
    """
    cells = math.prod(shape)
    return n_locations * cells * (_index_bytes(n_locations) + 8) + _TEMPORARIES * cells * 8


def check_table_memory(n_locations: int, shape: Sequence[int], limit: int | None = None) -> None:
    """Raise E604 if the dense tables of ``shape`` would need more than ``limit`` bytes."""
    _check_memory(
        "E604", "the dense tables", table_bytes(n_locations, shape), limit, n_locations, shape
    )


_HINTS = {
    "E604": "shrink the variables' domains, drop --dense yes (CompiledSpec.step and "
    "potential_at evaluate the guards exactly), or raise the limit with "
    "--max-table-memory (max_table_bytes= in Python)",
    "E605": "write them beside the JSON with --tables npz (tables='npz'), drop --dense yes, "
    "or raise the limit with --max-table-memory",
}


def _check_memory(
    code: str, what: str, need: int, limit: int | None, n_locations: int, shape: Sequence[int]
) -> None:
    """Raise ``code`` if ``what`` needs more than ``limit`` (default TABLE_MEMORY_LIMIT) bytes."""
    limit = TABLE_MEMORY_LIMIT if limit is None else limit
    if need <= limit:
        return
    grid = " x ".join(f"{s:,}" for s in shape) or "1"
    raise CompileError.single(
        code,
        f"{what} would need about {format_bytes(need)} ({n_locations:,} locations x {grid} "
        f"cells), more than the limit of {format_bytes(limit)}",
        None,
        _HINTS[code],
    )


#: Peak bytes per location-cell of writing both tables as JSON: the lists of Python ints
#: and floats (pointer and object), their text in a row, the joined document, its UTF-8.
JSON_CELL_BYTES = 160


def json_bytes(n_locations: int, shape: Sequence[int]) -> int:
    """Peak bytes of writing the dense tables of ``shape`` as JSON text."""
    return n_locations * math.prod(shape) * JSON_CELL_BYTES


def check_json_memory(n_locations: int, shape: Sequence[int], limit: int | None = None) -> None:
    """Raise E605 if writing the dense tables as JSON would need more than ``limit``."""
    _check_memory(
        "E605",
        "writing the dense tables as JSON",
        json_bytes(n_locations, shape),
        limit,
        n_locations,
        shape,
    )
