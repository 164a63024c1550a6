"""``sadsl compile SPEC``: compile a spec to eta, Phi_sym and Phi tables (JSON)

Compile a spec to the sadsl-compiled/1 JSON format (docs/compiled-format.md): eta, Phi_sym
and, for finite int domains, the transition and potential tables.
"""

from __future__ import annotations

import argparse
import sys

from . import common

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    common.add_option(p, "spec", help="the .sa file to compile")
    out = "write the JSON here, atomically (default: stdout; '-' is stdout too)"
    common.add_option(p, "output", metavar="OUT.json", help=out)
    common.add_options(p, "metric", "region_distance")
    dense = "include the next/potential tables: auto (when they fit), yes (or fail), no"
    common.add_choice(p, "--dense", ("auto", "yes", "no"), f"{dense} (default: auto)")
    p.add_argument("--compact", action="store_true", help="no indentation in the JSON")
    tables = "where the dense tables go: in the JSON (default), or a NAME.npz sidecar (needs -o)"
    common.add_choice(p, "--tables", ("json", "npz"), tables)
    p.add_argument(
        "--max-table-memory",
        metavar="SIZE",
        help="refuse dense tables needing more memory than this, e.g. 8G (default: 2G)",
    )
    common.add_max_locations(p)


def run(args: argparse.Namespace) -> int:
    from ..compile import compile_spec
    from ..compile.layout import dumps
    from ..compile.limits import check_json_memory
    from ..support.arguments import Arg
    from ..support.sizes import parse_size

    limit = None
    if args.max_table_memory is not None:
        try:
            limit = parse_size(Arg("--max-table-memory"), args.max_table_memory)
        except ValueError as exc:
            raise common.UsageError(f"sadsl compile: {exc}") from None
    to_stdout = args.output in (None, "-")
    if args.tables == "npz" and to_stdout:
        raise common.UsageError(
            "sadsl compile: --tables npz writes a sidecar file: give -o OUT.json"
        )
    dense = {"auto": None, "yes": True, "no": False}[args.dense]
    with common.formula_limits(args):
        spec = common.load_spec(args.spec, check=False)  # compile_spec checks it (once)
        compiled = compile_spec(
            spec,
            metric=args.metric,
            region_distance=args.region_distance,
            dense=dense,
            max_table_bytes=limit,
        )
    if to_stdout:
        if compiled.next_table is not None:
            shape = compiled.next_table.shape
            check_json_memory(shape[0], shape[1:], limit)
        sys.stdout.write(dumps(compiled.to_dict(), args.compact) + "\n")
    else:
        common.announce_directory(args.output)
        compiled.save(args.output, tables=args.tables, compact=args.compact, max_table_bytes=limit)
    if args.dense == "auto" and not compiled.dense and compiled.space.finite_int:
        common.err(f"note: {args.spec}: {_left_out(compiled.n_locations, compiled.space)}")
    return common.EXIT_OK


def _left_out(n_locations: int, space: object) -> str:
    import math

    from ..compile.grid import grid_shape
    from ..compile.limits import DENSE_LIMIT, table_bytes
    from ..support.sizes import format_bytes

    shape = grid_shape(space)  # type: ignore[arg-type]
    cells = n_locations * math.prod(shape)
    return (
        f"the dense tables were left out: {cells:,} location-cells is more than the "
        f"{DENSE_LIMIT:,} of --dense auto; --dense yes includes them (about "
        f"{format_bytes(table_bytes(n_locations, shape))} of memory)"
    )
