"""Bounded input: every file sadsl reads goes through :func:`read_input`.

* Only a regular file (possibly through symlinks) is read; a character device
  (``/dev/zero``, ``/dev/urandom``), a FIFO, a directory or a socket is refused with
  :class:`~sadsl.errors.InputError` I001 before anything is read.
* A file larger than the input limit is refused with I002 before it is read (and a file
  that grows while it is read stops at the limit): :data:`MAX_INPUT_BYTES`, 256 MiB by
  default, or the environment variable ``SADSL_MAX_INPUT_BYTES`` (a size: ``64M``, ``2G``).
  docs/limits.md lists this limit with every other one.
* While :func:`track_inputs` is active (the CLI activates it for every command), each file
  read is remembered by device and inode, so that :mod:`sadsl.support.outputs` refuses to
  replace one of them (O010): ``sadsl compile a.sa -o a.sa`` leaves ``a.sa`` as it was,
  whether the output names it directly, through a symlink or through a hard link.

>>> import os, tempfile
>>> with tempfile.TemporaryDirectory() as d:
...     p = os.path.join(d, "a.sa")
...     _ = open(p, "w").write("x")
...     read_input(p)
b'x'
"""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterator
from contextvars import ContextVar
from pathlib import Path

from ..errors import Diagnostic, InputError

__all__ = [
    "LIMIT_VARIABLE",
    "MAX_INPUT_BYTES",
    "input_limit",
    "is_tracked_input",
    "read_input",
    "track_inputs",
]

#: The default input limit, in bytes.
MAX_INPUT_BYTES = 256 * 2**20
#: The environment variable that changes it (a size such as ``64M`` or ``2G``).
LIMIT_VARIABLE = "SADSL_MAX_INPUT_BYTES"

_READ: ContextVar[set[tuple[int, int]] | None] = ContextVar("sadsl_inputs", default=None)


def input_limit() -> int:
    """The input limit in bytes: ``$SADSL_MAX_INPUT_BYTES`` if set (and valid), else 256 MiB."""
    from .arguments import Arg
    from .sizes import parse_size

    text = os.environ.get(LIMIT_VARIABLE)
    if not text:
        return MAX_INPUT_BYTES
    try:
        return max(parse_size(Arg(LIMIT_VARIABLE), text), 0)
    except ValueError:
        return MAX_INPUT_BYTES


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _refuse(path: str | Path, code: str, reason: str, hint: str) -> InputError:
    message = f"cannot read {path}: {reason}"
    error = InputError([Diagnostic("error", code, message, None, hint)], path=str(path))
    error.strerror = reason  # what callers that say "cannot read X: ..." themselves quote
    return error


def _too_large(path: str | Path, size: str, limit: int) -> InputError:
    from .sizes import format_bytes

    return _refuse(
        path,
        "I002",
        f"it is {size}, more than the input limit of {format_bytes(limit)}",
        f"set {LIMIT_VARIABLE} to a larger size (e.g. {LIMIT_VARIABLE}=1G) if the file "
        "is meant to be this large",
    )


def read_input(path: str | Path, *, limit: int | None = None, track: bool = True) -> bytes:
    """The bytes of the regular file ``path`` (at most ``limit``, default
    :func:`input_limit`); ``track=False``: a file of the command's own state (a sweep
    plan it updates), not an input that no output may replace.  Raises
    :class:`~sadsl.errors.InputError` (I001 not a regular file, I002 too large; also an
    ``OSError``) or the ``OSError`` of opening it."""
    limit = input_limit() if limit is None else limit
    try:
        info = os.stat(path)
    except OSError:
        info = None  # open() below raises the precise error (missing, denied, loop, ...)
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise _refuse(
            path,
            "I001",
            f"it is {_kind(info.st_mode)}, not a regular file",
            "name a file (sadsl reads regular files only, so that an input is bounded)",
        )
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):  # replaced between stat and open
            raise _refuse(
                path,
                "I001",
                f"it is {_kind(info.st_mode)}, not a regular file",
                "name a file",
            )
        if info.st_size > limit:
            from .sizes import format_bytes

            raise _too_large(path, format_bytes(info.st_size), limit)
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise _too_large(path, "growing past the limit", limit)
    finally:
        os.close(fd)
    seen = _READ.get()
    if seen is not None and track:
        seen.add((info.st_dev, info.st_ino))
    return b"".join(chunks)


@contextlib.contextmanager
def track_inputs() -> Iterator[None]:
    """Remember the files read inside the block, so that no output replaces one (O010)."""
    token = _READ.set(set())
    try:
        yield
    finally:
        _READ.reset(token)


def is_tracked_input(info: os.stat_result) -> bool:
    """Whether the file ``info`` describes was read inside the current :func:`track_inputs`."""
    seen = _READ.get()
    return seen is not None and (info.st_dev, info.st_ino) in seen
