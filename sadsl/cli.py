"""The ``sadsl`` command line: parse arguments, call the public API, print, return a code.

Exit codes: 0 ok (warnings allowed), 1 errors in a spec, task or compiled file, 2 usage
errors and files that cannot be written (OutputError, Oxxx), 3 a rendering tool (Graphviz
``dot``) is missing.  Messages go to stderr.
Each command lives in ``sadsl.commands.<name>`` and imports its stage lazily, so
``sadsl --help`` loads no numpy.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Sequence

from .commands import COMMANDS
from .commands.common import EXIT_ERRORS, EXIT_USAGE, UsageError, err
from .errors import OutputError, SadslError

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="sadsl",
        description="Symbolic-automaton objectives for reinforcement learning.",
        epilog="Run 'sadsl COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"sadsl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"sadsl.commands.{name}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.func(args))
    except UsageError as exc:
        err(str(exc))
        return EXIT_USAGE
    except OutputError as exc:  # a file could not be written: it names the path
        err(str(exc))
        return EXIT_USAGE
    except SadslError as exc:
        err(str(exc))
        return EXIT_ERRORS
    except OSError as exc:  # anything else the OS refused: name every path it names
        paths = [str(p) for p in (exc.filename, exc.filename2) if p]
        where = f" {' -> '.join(paths)}" if paths else ""
        err(f"sadsl: cannot write or read{where}: {exc.strerror or exc}")
        return EXIT_USAGE
    except KeyboardInterrupt:
        err("sadsl: interrupted")
        return 130
