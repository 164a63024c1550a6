"""``sadsl export SPEC --format hoa``: the compiled automaton for other tools (HOA v1)."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_OK, load_spec

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "export", help="write a spec's automaton for other tools (HOA v1, e.g. for Spot)"
    )
    p.add_argument("spec", metavar="SPEC", help="the .sa spec file to export")
    p.add_argument(
        "--format",
        choices=["hoa"],
        default="hoa",
        help="hoa: a deterministic, complete Büchi automaton in the Hanoi Omega-Automata "
        "format (the default and only format)",
    )
    p.add_argument("-o", "--output", metavar="FILE", help="write here (default: stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..compile import compile_spec
    from ..interop import to_hoa
    from ..support.outputs import atomic_write_text

    text = to_hoa(compile_spec(load_spec(args.spec), dense=False))
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        atomic_write_text(args.output, text)
    return EXIT_OK
