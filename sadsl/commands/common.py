"""Helpers shared by the command modules: exit codes, reading inputs, messages."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..ir import Spec

__all__ = [
    "EXIT_ERRORS",
    "EXIT_OK",
    "EXIT_TOOL",
    "EXIT_USAGE",
    "HelpFormatter",
    "UsageError",
    "add_max_locations",
    "err",
    "formula_limits",
    "load_spec",
    "read_spec_text",
    "task_path",
]

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_TOOL = 0, 1, 2, 3


class UsageError(Exception):
    """A bad command line (unreadable file, bad option value): exit status 2."""


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: ...)`` to every option whose default means something.

    Unlike argparse's ``ArgumentDefaultsHelpFormatter`` it leaves out defaults of None and
    False (flags, "not given"), and help texts that already say their default.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or "(default" in text
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or default == ""
            or not (action.option_strings or action.nargs in ("?", "*"))
        ):
            return action.help
        return f"{text} (default: %(default)s)"


def _max_locations(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_max_locations(p: argparse.ArgumentParser) -> None:
    """The ``--max-locations N`` option: the size limit of the formula translation (E404)."""
    from ..logic.limits import DEFAULT_MAX_LOCATIONS

    p.add_argument(
        "--max-locations",
        type=_max_locations,
        default=DEFAULT_MAX_LOCATIONS,
        metavar="N",
        help="the largest automaton a formula may translate to, in locations (E404 beyond)",
    )


@contextmanager
def formula_limits(args: argparse.Namespace) -> Iterator[None]:
    """Apply ``--max-locations`` to every formula translation inside the block."""
    from ..logic.limits import location_limit

    with location_limit(getattr(args, "max_locations", None)):
        yield


def err(text: str) -> None:
    """Print a message to stderr."""
    print(text, file=sys.stderr)


def read_spec_text(path: str) -> str:
    from ..syntax import decode_source

    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise UsageError(f"sadsl: cannot read {path}: {exc.strerror or exc}") from None
    return decode_source(data, path)


def task_path(name_or_path: str) -> Path:
    """A task file: a path, or the name of a bundled task (reach, recurrence, ...); a name
    that is neither is a usage error."""
    from ..errors import TaskError
    from ..rl.tasks import find_task

    try:
        return find_task(name_or_path)
    except TaskError as exc:
        d = exc.diagnostics[0]
        raise UsageError(f"sadsl: {d.message} ({d.hint})") from None


def load_spec(path: str, *, check: bool = True) -> Spec:
    """Parse (and check) a spec file; SadslError propagates to the CLI's handler."""
    from ..api import parse

    return parse(read_spec_text(path), path, check=check)
