"""Positions in a task file's TOML text, so every problem points at its key."""

from __future__ import annotations

import re

from ...errors import Diagnostic, Severity, SourceFile, Span

__all__ = ["Errors", "Located", "Override", "SectionProblems"]


class Override:
    """``section.key = value`` given outside the file (``--set``, keyword arguments).

    ``origin`` is how the user wrote it (``--set env.slip=0.2``); a problem with the key
    points at that text instead of the file.
    """

    def __init__(self, key: str, value: object, origin: str | None = None) -> None:
        section, _, name = key.partition(".")
        if not section or not name or "." in name:
            raise ValueError(f"an override names SECTION.KEY (e.g. env.slip), got {key!r}")
        self.section, self.key, self.value = section, name, value
        self.origin = origin if origin is not None else f"{key}={value!r}"

    def span(self) -> Span:
        text = self.origin
        where = "<command line>" if text.startswith("-") else "<override>"
        return Span(1, 1, 1, len(text) + 1, SourceFile(where, text))

    def __repr__(self) -> str:
        return f"Override({self.section}.{self.key}={self.value!r})"


class Located:
    """The text of a task file, with the span of a section header or of a key in it."""

    def __init__(self, path: str, text: str) -> None:
        self.source = SourceFile(path, text)
        self.lines = text.splitlines()

    def span(self, section: str | None, key: str | None = None) -> Span | None:
        current: str | None = None
        header = re.compile(r"^\s*\[\s*([A-Za-z0-9_.-]+)\s*\]")
        for i, line in enumerate(self.lines, start=1):
            m = header.match(line)
            if m:
                current = m.group(1)
                if key is None and current == section:
                    return Span(i, m.start(1) + 1, i, m.end(1) + 1, self.source)
                continue
            if key is not None and current == section:
                k = re.match(rf"^\s*({re.escape(key)})\s*=", line)
                if k:
                    return Span(i, k.start(1) + 1, i, k.end(1) + 1, self.source)
        return None


class Errors:
    """Every problem of one task file, each positioned at its key (or its section)."""

    def __init__(self, where: Located, overrides: tuple[Override, ...] = ()) -> None:
        self.where = where
        self.diags: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self.overridden = {(o.section, o.key): o for o in overrides}

    def add(
        self, code: str, section: str | None, key: str | None, msg: str, hint: str | None = None
    ) -> None:
        self.diags.append(self._diagnostic("error", code, section, key, msg, hint))

    def warn(
        self, code: str, section: str | None, key: str | None, msg: str, hint: str | None = None
    ) -> None:
        """A warning: reported with the task, which still loads."""
        self.warnings.append(self._diagnostic("warning", code, section, key, msg, hint))

    def _diagnostic(
        self,
        severity: Severity,
        code: str,
        section: str | None,
        key: str | None,
        msg: str,
        hint: str | None,
    ) -> Diagnostic:
        override = self.overridden.get((section or "", key or ""))
        if override is None and key is None and self.where.span(section) is None:
            # a section that only an override names (--set foo.bar=1): point at it
            override = next((o for o in self.overridden.values() if o.section == section), None)
        span = (
            (override.span() if override is not None else None)
            or self.where.span(section, key)
            or self.where.span(section)
            or Span(1, 1, 1, 2, self.where.source)
        )
        label = f"[{section}] {key}" if key else f"[{section}]"
        return Diagnostic(severity, code, f"{label}: {msg}", span, hint)


class SectionProblems:
    """:class:`Errors` of one section, as the ``Problems`` an environment reader takes."""

    def __init__(self, errors: Errors, section: str) -> None:
        self.errors = errors
        self.section = section

    def add(self, code: str, key: str | None, message: str, hint: str | None = None) -> None:
        self.errors.add(code, self.section, key, message, hint)
