"""Safe file output: never destroy what is at the target path, never leave half a file.

:func:`atomic_write_bytes` looks at what the path names before writing:

* nothing (or a dangling symlink): a new file, written to a temporary file beside the
  final name and renamed into place (so readers see all of it or nothing);
* a regular file, possibly through symlinks (absolute, relative, chains): the *real*
  file is replaced atomically, in its own directory, keeping its mode (and owner, where
  allowed); the links stay links;
* a character device or a FIFO (``/dev/null``, a terminal, a named pipe): written
  directly, with no temporary file (a FIFO waits for its reader, as ``echo > fifo`` does);
* one of this process's open files (``/dev/stdout``, ``/dev/stderr``, ``/dev/fd/N``,
  ``/proc/self/fd/N``): written to that file descriptor, so ``-o /dev/stdout >> log``
  appends to ``log`` as the shell asked, rather than replacing it;
* anything else (a directory, a socket, a block device): refused;
* a file this command has read (:func:`sadsl.support.inputs.track_inputs`: the same
  file after links, hard links included): refused (O010), unless the caller means to
  replace it (``sadsl fmt -w``).

Every failure is an :class:`~sadsl.errors.OutputError` naming the path (a full disk, a
read-only directory, ...), and the temporary file is removed on every exit path,
including ``KeyboardInterrupt``.  Codes O001-O010: docs/errors.md.
"""

from __future__ import annotations

import contextlib
import errno as errnos
import os
import re
import stat
import sys
import tempfile
from pathlib import Path

from ..errors import Diagnostic, OutputError
from .inputs import is_tracked_input

__all__ = [
    "Data",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_not_input",
    "is_stream",
    "make_directory",
    "output_error",
    "resolve_output",
]

#: What :func:`atomic_write_bytes` writes: bytes, any buffer, or a tuple of buffers.
Data = bytes | bytearray | memoryview | tuple[bytes | bytearray | memoryview, ...]

_MAX_LINKS = 40  # as the kernel's limit for one lookup

# errno -> (code, what went wrong, how to fix it)
_NO_SPACE = ("O003", "free some space, or write somewhere else")
_DENIED = ("O004", "choose a writable place, or change its permissions")
_BY_ERRNO: dict[int, tuple[str, str]] = {
    errnos.ENOSPC: _NO_SPACE,
    errnos.EDQUOT: ("O003", "free some space within your quota, or write somewhere else"),
    errnos.EFBIG: ("O003", "the file is larger than this file system allows: write elsewhere"),
    errnos.EIO: ("O003", "the device reported an I/O error: check it, or write elsewhere"),
    errnos.EACCES: _DENIED,
    errnos.EPERM: _DENIED,
    errnos.EROFS: ("O004", "the file system is read-only: write somewhere else"),
    errnos.EISDIR: ("O001", "name a file inside the directory, e.g. DIR/out.json"),
    errnos.ENOTDIR: ("O005", "a component of the path is a file, not a directory"),
    errnos.ELOOP: ("O006", "the path has a symbolic-link loop: fix or remove the links"),
    errnos.ENOENT: ("O005", "create the directory first"),
    errnos.ENAMETOOLONG: ("O005", "use a shorter name"),
}


def output_error(
    path: str | Path,
    exc: OSError | None,
    problem: str | None = None,
    *,
    code: str | None = None,
    hint: str | None = None,
) -> OutputError:
    """An :class:`OutputError` for ``path``: its code and hint follow ``exc.errno`` (unless
    given; callers that refuse a path for their own reasons pass ``exc=None``)."""
    number = exc.errno if exc is not None else None
    default_code, default_hint = _BY_ERRNO.get(number or 0, ("O009", "check the path"))
    code, hint = code or default_code, hint or default_hint
    if problem is None:
        reason = (exc.strerror if exc is not None else None) or str(exc)
        problem = f"cannot write {path}: {reason[:1].lower()}{reason[1:]}"
    return OutputError(
        [Diagnostic("error", code, problem, None, hint)], path=str(path), errno=number
    )


def _refuse(path: Path, code: str, what: str, hint: str) -> OutputError:
    return OutputError(
        [Diagnostic("error", code, f"cannot write {path}: it is {what}", None, hint)],
        path=str(path),
    )


_FD_PATH = re.compile(r"/(?:proc/(self|\d+)/fd|dev/fd)/(\d+)")
_STD = {"/dev/stdout": 1, "/dev/stderr": 2}


def _own_fd(path: Path) -> int | None:
    """The file descriptor of this process that ``path`` names (through links), if any."""
    for _hop in range(_MAX_LINKS):
        text = os.path.normpath(os.path.abspath(path))
        if text in _STD:
            return _STD[text]
        m = _FD_PATH.fullmatch(text)
        if m and m.group(1) in (None, "self", str(os.getpid())):
            return int(m.group(2))
        if not os.path.islink(path):
            return None
        path = path.parent / os.readlink(path)
    return None


def _follow(path: Path) -> Path:
    """Where writing through ``path`` creates a file: the end of its chain of symlinks."""
    hops = 0
    while True:
        try:
            info = os.lstat(path)
        except FileNotFoundError:
            return path
        if not stat.S_ISLNK(info.st_mode):
            return path
        hops += 1
        if hops > _MAX_LINKS:
            raise output_error(path, OSError(errnos.ELOOP, os.strerror(errnos.ELOOP)))
        path = path.parent / os.readlink(path)


def resolve_output(path: str | Path) -> tuple[Path, os.stat_result | None]:
    """The file that writing to ``path`` changes and what it is now (None: to be created).

    Symlinks are followed (a dangling link gives the path it points at); directories,
    sockets, block devices and other non-regular files are refused with an OutputError.
    """
    target = Path(path)
    try:
        info: os.stat_result | None = os.stat(target)  # follows links, as the kernel does
    except FileNotFoundError:
        info = None
    except OSError as exc:
        raise output_error(target, exc) from None
    if info is None:
        real = _follow(target)
        if real != target and not real.parent.is_dir():
            raise _refuse(
                target,
                "O005",
                f"a symbolic link to {real}, whose directory does not exist",
                f"create {real.parent}, or remove the link",
            )
        return real, None
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise _refuse(target, "O001", "a directory", "name a file inside it, e.g. DIR/out.json")
    if stat.S_ISREG(mode):
        return Path(os.path.realpath(target)), info
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return target, info  # written directly; the kernel follows /dev/stdout-like links
    kind = (
        "a socket"
        if stat.S_ISSOCK(mode)
        else ("a block device" if stat.S_ISBLK(mode) else "not a regular file")
    )
    raise _refuse(target, "O002", kind, "write to a regular file (or a FIFO, or /dev/null)")


def make_directory(path: str | Path) -> Path:
    """``mkdir -p path``, with an OutputError naming what is in the way: a dangling
    symbolic link says where it points (O005), a file says it is one (O005)."""
    target = Path(path)
    try:
        target.mkdir(parents=True, exist_ok=True)
        return target
    except FileExistsError:
        pass
    except OSError as exc:
        raise output_error(target, exc) from None
    for part in (target, *target.parents):  # the first component that is not a directory
        if os.path.islink(part) and not part.exists():
            raise _refuse(
                target,
                "O005",
                f"a path through the symbolic link {part} -> {os.readlink(part)}, "
                "which points at nothing",
                f"create {os.readlink(part)}, or remove the link {part}",
            )
        if part.exists() and not part.is_dir():
            raise _refuse(
                target,
                "O005",
                f"a path through {part}, which is a file, not a directory",
                "choose another folder",
            )
    raise output_error(target, OSError(errnos.EEXIST, os.strerror(errnos.EEXIST)))


def check_not_input(path: str | Path, info: os.stat_result | None) -> None:
    """Refuse (O010) to write over a file this command has read (an input)."""
    if info is not None and stat.S_ISREG(info.st_mode) and is_tracked_input(info):
        raise _refuse(
            Path(path),
            "O010",
            "one of this command's inputs (the same file, through a link or not)",
            "write the output to another file: writing it here would destroy the input",
        )


def is_stream(path: str | Path) -> bool:
    """Whether writing to ``path`` goes to a stream (one of our file descriptors, a
    character device, a FIFO) rather than to a file that can have a file beside it."""
    if _own_fd(Path(path)) is not None:
        return True
    _target, info = resolve_output(path)
    return info is not None and not stat.S_ISREG(info.st_mode)


def atomic_write_bytes(path: str | Path, data: Data, *, replaces_input: bool = False) -> Path:
    """Write ``data`` to ``path`` safely (see the module docstring); returns the file written.

    ``data`` is bytes, or any buffer, or a tuple of buffers written one after the other
    (a large array goes out without a copy: its header, then ``memoryview(array)``).
    ``replaces_input``: the file may be one this command read (``fmt -w``).
    Raises :class:`~sadsl.errors.OutputError` (also an ``OSError``) naming the path.
    """
    fd = _own_fd(Path(path))
    if fd is not None:
        _write_fd(Path(path), fd, data)
        return Path(path)
    target, info = resolve_output(path)
    if not replaces_input:
        check_not_input(path, info)
    if info is not None and not stat.S_ISREG(info.st_mode):
        _write_stream(target, data)
        return target
    if info is None and target == Path(path):
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise output_error(target, exc) from None
    _replace(target, data, info)
    return target


def _parts(data: Data) -> tuple[memoryview, ...]:
    chunks = data if isinstance(data, tuple) else (data,)
    return tuple(memoryview(c).cast("B") for c in chunks)


def _write_all(fd: int, data: Data) -> None:
    for view in _parts(data):
        while view:
            view = view[os.write(fd, view) :]


def _write_fd(target: Path, fd: int, data: Data) -> None:
    """Write to one of our own file descriptors, after what Python has buffered for it."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            if stream is not None and stream.fileno() == fd:
                stream.flush()
    try:
        _write_all(fd, data)
    except OSError as exc:
        raise output_error(target, exc) from None


def _write_stream(target: Path, data: Data) -> None:
    """A character device or FIFO: open it for writing (no truncation, no temp file)."""
    try:
        fd = os.open(target, os.O_WRONLY | os.O_NOCTTY)
    except OSError as exc:
        raise output_error(target, exc) from None
    try:
        _write_all(fd, data)
    except OSError as exc:
        raise output_error(target, exc) from None
    finally:
        os.close(fd)


def _replace(target: Path, data: Data, info: os.stat_result | None) -> None:
    """Write a temporary file beside ``target``, flush it to disk, rename it over ``target``."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise output_error(target, exc) from None
    try:
        try:
            if info is not None:
                with contextlib.suppress(OSError):  # keep the owner where we may (root)
                    os.fchown(fd, info.st_uid, info.st_gid)
            os.fchmod(fd, _mode_for(info))  # mkstemp makes 0600 files; keep the usual mode
            with os.fdopen(fd, "wb") as fh:
                fd = -1
                for part in _parts(data):
                    fh.write(part)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except OSError as exc:
            raise output_error(target, exc) from None
    except BaseException:
        if fd >= 0:
            os.close(fd)
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _mode_for(info: os.stat_result | None) -> int:
    if info is not None:
        return stat.S_IMODE(info.st_mode)
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_text(path: str | Path, text: str, *, replaces_input: bool = False) -> Path:
    """:func:`atomic_write_bytes` of ``text`` encoded as UTF-8."""
    return atomic_write_bytes(path, text.encode("utf-8"), replaces_input=replaces_input)
