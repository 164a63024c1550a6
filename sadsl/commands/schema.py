"""``sadsl schema NAME``: print (or write) a JSON Schema shipped with sadsl, for editors."""

from __future__ import annotations

import argparse
import sys

from .common import EXIT_OK, announce_directory

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from ..schemas import SCHEMAS

    listed = "; ".join(f"{name}: {what}" for name, (_file, what) in SCHEMAS.items())
    p = sub.add_parser(
        "schema",
        help="print a JSON Schema of a sadsl file format (for editors and validators)",
        description=f"Print the JSON Schema (draft 2020-12) of a file format. {listed}.",
    )
    p.add_argument("name", choices=list(SCHEMAS), metavar="NAME", help=f"one of: {listed}")
    p.add_argument("-o", "--output", metavar="OUT.json", help="write here (default: stdout)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..schemas import schema_text

    text = schema_text(args.name)
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        from ..support.outputs import atomic_write_text

        announce_directory(args.output)
        atomic_write_text(args.output, text)
    return EXIT_OK
