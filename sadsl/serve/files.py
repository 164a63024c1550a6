"""The files the playground may read: those named on the command line, the ``.sa`` and
``.toml`` files under the folders named, the spec each such task file names, and the
bundled specs.  Nothing is ever written.

The page names a file by a key from :meth:`FileSet.listing`; a key is looked up in a table
built from the command line, never joined to a path, so ``../`` and absolute paths in a
request cannot reach other files.  Symbolic links under a folder that lead out of it are
left out.
"""

from __future__ import annotations

import threading
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .codes import Problem

__all__ = ["MAX_FILE", "FileSet", "Opened"]

MAX_FILE = 1 << 20  # bytes: a spec or task file larger than this is not opened
_KINDS = {".sa": "spec", ".toml": "task"}
_MAX_FILES = 2000
_FRESH = 2.0  # seconds a listing is reused


@dataclass(frozen=True)
class Opened:
    """A file read for the page (a task file with the text of the spec it names)."""

    key: str
    kind: str
    text: str
    path: Path
    spec_key: str | None = None


class FileSet:
    """The readable files, by key (their path as given, or ``bundled/NAME``)."""

    def __init__(self, given: list[str], *, bundled: Path | None) -> None:
        self._given = list(given)
        self._bundled = bundled
        self._cached: tuple[float, dict[str, Path]] | None = None
        self._lock = threading.Lock()

    def _table(self) -> dict[str, Path]:
        """The table, rebuilt when older than :data:`_FRESH` seconds (files added to a
        folder appear; a keystroke does not walk the folders again)."""
        import time

        with self._lock:
            now = time.monotonic()
            if self._cached is None or now - self._cached[0] > _FRESH:
                self._cached = (now, self._build())
            return self._cached[1]

    def _build(self) -> dict[str, Path]:
        table: dict[str, Path] = {}
        for text in self._given:
            path = Path(text)
            if path.is_dir():
                root = path.resolve()
                for found in sorted(path.rglob("*")):
                    if len(table) >= _MAX_FILES:
                        break
                    inside = found.resolve().is_relative_to(root)
                    if found.suffix in _KINDS and found.is_file() and inside:
                        table[found.as_posix()] = found
            elif path.suffix in _KINDS and path.is_file():
                table[path.as_posix()] = path
        if self._bundled is not None:
            for found in sorted(self._bundled.iterdir()):
                if found.suffix in _KINDS and found.is_file():
                    table.setdefault(f"bundled/{found.name}", found)
        for path in list(table.values()):
            spec = _spec_of(path) if path.suffix == ".toml" else None
            if spec is not None and spec.resolve() not in {p.resolve() for p in table.values()}:
                table[spec.as_posix()] = spec
        return table

    def listing(self) -> list[dict[str, str]]:
        """``[{"key": ..., "kind": "spec" | "task"}]``, the command line's files first."""
        return [{"key": k, "kind": _KINDS[p.suffix]} for k, p in self._table().items()]

    def path(self, key: object) -> Path:
        """The path of the file ``key`` (P003 unless it is one of :meth:`listing`'s)."""
        table = self._table()
        if not isinstance(key, str) or key not in table:
            raise Problem("P003", f"no file {key!r} is served here")
        return table[key]

    def open(self, key: object) -> Opened:
        """The file ``key`` (P003 unless it is one of :meth:`listing`'s)."""
        path = self.path(key)
        assert isinstance(key, str)
        table = self._table()
        text = _read(path)
        if path.suffix != ".toml":
            return Opened(key, "spec", text, path)
        spec = _spec_of(path)
        found = [k for k, p in table.items() if spec is not None and p.resolve() == spec.resolve()]
        return Opened(key, "task", text, path, found[0] if found else None)


def _read(path: Path) -> str:
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE + 1)
    except OSError as exc:
        raise Problem("P003", f"cannot read {path}: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE:
        raise Problem("P001", f"{path} is larger than {MAX_FILE} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise Problem("P003", f"{path} is not UTF-8 text") from None


def _spec_of(task: Path) -> Path | None:
    """The ``.sa`` file a task file names (relative to it), if it is a regular file."""
    try:
        data = tomllib.loads(_read(task))
    except (tomllib.TOMLDecodeError, Problem):
        return None
    section = data.get("task")
    ref = section.get("spec") if isinstance(section, dict) else None
    if not isinstance(ref, str):
        return None
    spec = task.parent / ref
    return spec if spec.suffix == ".sa" and spec.is_file() else None
