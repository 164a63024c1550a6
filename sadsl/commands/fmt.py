"""``sadsl fmt FILE...``: the canonical form (``--expand``: a formula or an imported HOA
automaton as its explicit automaton)."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_ERRORS, EXIT_OK, err, load_spec, read_spec_text

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("fmt", help="print a spec in canonical form")
    p.add_argument("files", nargs="+", metavar="FILE")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("-w", "--write", action="store_true", help="rewrite the files in place")
    mode.add_argument("--check", action="store_true", help="fail if a file is not canonical")
    p.add_argument(
        "--expand",
        action="store_true",
        help="replace a formula or 'automaton from FILE.hoa' by its explicit automaton",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..support.outputs import atomic_write_text
    from ..syntax import format_spec

    status = EXIT_OK
    for path in args.files:
        spec = load_spec(path, check=args.expand)
        if args.expand:
            from ..interop import expand_import
            from ..logic import expand_spec

            spec = expand_import(expand_spec(spec))
        text = format_spec(spec)
        if args.write:
            atomic_write_text(path, text)
        elif args.check:
            if read_spec_text(path) != text:
                err(f"{path}: not in canonical form (run 'sadsl fmt -w {path}')")
                status = EXIT_ERRORS
        else:
            sys.stdout.write(text)
    return status
