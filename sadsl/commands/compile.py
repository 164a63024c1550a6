"""``sadsl compile SPEC``: eta, Phi_sym and the dense tables as ``sadsl-compiled/1`` JSON.

``--tables npz`` puts the dense tables in a ``.npz`` sidecar beside ``-o OUT.json``.
"""

from __future__ import annotations

import argparse
import sys

from .common import (
    EXIT_OK,
    UsageError,
    add_max_locations,
    announce_directory,
    err,
    formula_limits,
    load_spec,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "compile",
        help="compile a spec to eta, Phi_sym and Phi tables (JSON)",
        description="Compile a spec to the sadsl-compiled/1 JSON format "
        "(docs/compiled-format.md): eta, Phi_sym and, for finite int domains, the "
        "transition and potential tables.",
    )
    p.add_argument("spec", metavar="SPEC", help="the .sa file to compile")
    p.add_argument(
        "-o",
        "--output",
        metavar="OUT.json",
        help="write the JSON here, atomically (default: stdout; '-' is stdout too)",
    )
    p.add_argument(
        "--metric",
        choices=["l1", "linf"],
        default="l1",
        help="distance between valuations (default: l1, the paper's)",
    )
    p.add_argument(
        "--region-distance",
        choices=["set", "hausdorff"],
        default="set",
        help="distance between guard regions for Phi_sym (default: set)",
    )
    p.add_argument(
        "--dense",
        choices=["auto", "yes", "no"],
        default="auto",
        help="include the next/potential tables: auto (when they fit), yes (or fail), no "
        "(default: auto)",
    )
    p.add_argument("--compact", action="store_true", help="no indentation in the JSON")
    p.add_argument(
        "--tables",
        choices=["json", "npz"],
        default="json",
        help="where the dense tables go: in the JSON (default), or a NAME.npz sidecar (needs -o)",
    )
    p.add_argument(
        "--max-table-memory",
        metavar="SIZE",
        help="refuse dense tables needing more memory than this, e.g. 8G (default: 2G)",
    )
    add_max_locations(p)
    p.set_defaults(func=run)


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
            raise UsageError(f"sadsl compile: {exc}") from None
    to_stdout = args.output in (None, "-")
    if args.tables == "npz" and to_stdout:
        raise UsageError("sadsl compile: --tables npz writes a sidecar file: give -o OUT.json")
    dense = {"auto": None, "yes": True, "no": False}[args.dense]
    with formula_limits(args):
        spec = load_spec(args.spec, check=False)  # compile_spec checks it (once)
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
        announce_directory(args.output)
        compiled.save(args.output, tables=args.tables, compact=args.compact, max_table_bytes=limit)
    if args.dense == "auto" and not compiled.dense and compiled.space.finite_int:
        err(f"note: {args.spec}: {_left_out(compiled.n_locations, compiled.space)}")
    return EXIT_OK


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
