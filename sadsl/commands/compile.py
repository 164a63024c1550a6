"""``sadsl compile SPEC``: eta, Phi_sym and the dense tables as ``sadsl-compiled/1`` JSON."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_OK, add_max_locations, err, formula_limits, load_spec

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
    add_max_locations(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..compile import compile_spec
    from ..support.outputs import atomic_write_text

    dense = {"auto": None, "yes": True, "no": False}[args.dense]
    with formula_limits(args):
        spec = load_spec(args.spec, check=False)  # compile_spec checks it (once)
        compiled = compile_spec(
            spec, metric=args.metric, region_distance=args.region_distance, dense=dense
        )
    text = compiled.to_json(indent=None if args.compact else 1) + "\n"
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        atomic_write_text(args.output, text)
        if not compiled.dense and compiled.space.finite_int:
            err(f"note: {args.spec}: the dense tables are too large and were left out")
    return EXIT_OK
