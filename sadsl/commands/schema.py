"""``sadsl schema NAME``: print a JSON Schema of a sadsl file format (for editors and validators)"""

from __future__ import annotations

import argparse

from .common import EXIT_OK, add_option, write_output

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    from ..schemas import SCHEMAS

    listed = "; ".join(f"{name}: {what}" for name, (_file, what) in SCHEMAS.items())
    p.description = f"Print the JSON Schema (draft 2020-12) of a file format. {listed}."
    p.add_argument("name", choices=list(SCHEMAS), metavar="NAME", help=f"one of: {listed}")
    add_option(p, "output", metavar="OUT.json")


def run(args: argparse.Namespace) -> int:
    from ..schemas import schema_text

    if args.name == "task":  # completed with the registered methods and their constants
        from ..rl.methods import methods
        from ..rl.tasks.schema import task_schema_text

        text = task_schema_text(methods())
    else:
        text = schema_text(args.name)
    write_output(args.output, text)
    return EXIT_OK
