"""``sadsl fmt FILE...``: print a spec in canonical form

Print specs in canonical form (docs/language.md), keeping their comments; or rewrite them in
place (-w), or only check them (--check).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from . import common

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    common.add_option(p, "files", help="the .sa files to format")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument(
        "-w", "--write", action="store_true", help="rewrite the files in place (atomically)"
    )
    mode.add_argument(
        "--check",
        action="store_true",
        help="print nothing; exit 1 if a file is not in canonical form",
    )
    p.add_argument(
        "--expand",
        action="store_true",
        help="replace a formula or 'automaton from FILE.hoa' by its explicit automaton "
        "(the spec must pass the checks)",
    )
    common.add_max_locations(p)


@common.limited
def run(args: argparse.Namespace) -> int:
    from ..support.outputs import atomic_write_text
    from ..syntax import format_source

    status = common.EXIT_OK
    for path in args.files:
        source = common.read_spec_text(path)
        text = _expanded(source, path) if args.expand else format_source(source, path)
        if args.write:
            if text != source:
                atomic_write_text(path, text, replaces_input=True)
        elif args.check:
            if source != text:
                common.err(f"{path}: not in canonical form (run 'sadsl fmt -w {path}')")
                status = common.EXIT_ERRORS
        else:
            sys.stdout.write(text)
    return status


def _expanded(source: str, path: str) -> str:
    """The canonical text with a formula replaced by its automaton (comments kept)."""
    from ..checks import analyse
    from ..errors import SpecError
    from ..interop import expand_import
    from ..ir import Automaton
    from ..logic import expand_spec
    from ..syntax import format_spec, parse_with_layout

    spec, layout = parse_with_layout(source, path)
    errors = analyse(spec).errors
    if errors:
        raise SpecError(errors)
    expanded = expand_import(expand_spec(spec))
    body = expanded.body
    if isinstance(body, Automaton) and body.span is None and spec.body is not None:
        # Placed where the formula or the import was: its comments stay there.
        expanded = dataclasses.replace(
            expanded, body=dataclasses.replace(body, span=spec.body.span)
        )
    return format_spec(expanded, layout)
