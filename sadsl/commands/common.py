"""Helpers shared by the command modules: exit codes, reading inputs, messages."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..ir import Spec

__all__ = [
    "EXIT_ERRORS",
    "EXIT_OK",
    "EXIT_TOOL",
    "EXIT_USAGE",
    "UsageError",
    "err",
    "load_spec",
    "read_spec_text",
    "task_path",
]

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_TOOL = 0, 1, 2, 3


class UsageError(Exception):
    """A bad command line (unreadable file, bad option value): exit status 2."""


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
