"""Source spans, diagnostics and the SadslError hierarchy, with caret rendering."""

from __future__ import annotations

import json
import unicodedata
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Literal, NamedTuple, Self

__all__ = [
    "CONTROL_CATEGORIES",
    "ArgumentTypeError",
    "ArgumentValueError",
    "ClaimsError",
    "CompileError",
    "CompiledFileError",
    "Diagnostic",
    "FormulaTooLargeError",
    "InputError",
    "NotApplicableError",
    "OutputError",
    "SadslError",
    "Severity",
    "SourceFile",
    "Span",
    "SpecError",
    "SpecSyntaxError",
    "SweepError",
    "TaskError",
    "diagnostics_to_json",
    "render_diagnostic",
    "render_diagnostics",
    "visible",
]

Severity = Literal["error", "warning", "note"]

#: The Unicode categories a name or a message line may not hold (sadsl/support/text.py):
#: control characters and the line and paragraph separators.
CONTROL_CATEGORIES = ("Cc", "Zl", "Zp")


def visible(text: str, keep: str = "\n") -> str:
    """``text`` with each control character but those in ``keep`` (the line break)
    written as an escape, so that a name holding ESC cannot drive the terminal.

    >>> visible("x\\x1b[31m")
    'x\\\\x1b[31m'
    """
    if text.isprintable():
        return text
    return "".join(
        repr(ch)[1:-1] if ch not in keep and unicodedata.category(ch) in CONTROL_CATEGORIES else ch
        for ch in text
    )


@dataclass(frozen=True, eq=False)
class SourceFile:
    """The text of one spec file; spans point into it so diagnostics can quote it."""

    name: str
    text: str

    @cached_property
    def lines(self) -> tuple[str, ...]:
        # Split on "\n" only, as the lexer counts lines; "\r" is dropped when rendering.
        return tuple(line.rstrip("\r") for line in self.text.split("\n"))

    def end(self) -> tuple[int, int]:
        """(line, column) just after the last non-blank character (1-based)."""
        n = max((i for i, text in enumerate(self.lines, start=1) if text.strip()), default=1)
        return n, len((self.line(n) or "").rstrip()) + 1

    def line(self, number: int) -> str | None:
        """Line ``number`` (1-based) without its end-of-line characters, if it exists."""
        if 1 <= number <= len(self.lines):
            return self.lines[number - 1]
        return None


class Span(NamedTuple):
    """A region of a source file: 1-based line and column, end exclusive.

    A named tuple (immutable and cheap to create: large specs have ~10^5 spans).
    """

    line: int
    column: int
    end_line: int
    end_column: int
    source: SourceFile | None = None

    @property
    def file(self) -> str:
        return self.source.name if self.source is not None else "<input>"

    def location(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem found in a spec or task file.

    ``code`` identifies the kind of problem (see docs/errors.md); ``hint`` names a fix.
    """

    severity: Severity
    code: str
    message: str
    span: Span | None = None
    hint: str | None = None
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "severity": self.severity,
            "code": self.code,
            "message": self.message,
            "hint": self.hint,
            "notes": list(self.notes),
        }
        if self.span is not None:
            out.update(
                file=self.span.file,
                line=self.span.line,
                column=self.span.column,
                end_line=self.span.end_line,
                end_column=self.span.end_column,
            )
        else:
            out.update(file=None, line=None, column=None, end_line=None, end_column=None)
        return out


_WINDOW = 120  # characters of a long source line shown around the caret


def _caret_line(text: str, span: Span) -> str:
    start = max(span.column - 1, 0)
    if span.end_line == span.line:
        width = max(span.end_column - span.column, 1)
    else:
        width = max(len(text) - start, 1)
    width = min(width, max(len(text) - start, 1))
    prefix = "".join("\t" if ch == "\t" else " " for ch in text[:start])
    return prefix + "^" + "~" * (width - 1)


def _window(text: str, span: Span) -> tuple[str, Span]:
    """A long line is cut to a window around the span, marked with '...' at the cuts."""
    if len(text) <= _WINDOW:
        return text, span
    start = max(span.column - 1 - _WINDOW // 3, 0)
    end = min(start + _WINDOW, len(text))
    head = "..." if start > 0 else ""
    tail = "..." if end < len(text) else ""
    shift = start - len(head)
    cut = Span(
        span.line,
        span.column - shift,
        span.line,
        min(span.end_column if span.end_line == span.line else end + 1, end + 1) - shift,
    )
    return head + text[start:end] + tail, cut


def render_diagnostic(diag: Diagnostic, default_file: str | None = None) -> str:
    """Render as ``file:line:col: severity: message [code]``, the source line, a caret, a hint."""
    parts: list[str] = []
    if diag.span is not None:
        where = diag.span.location() + ": "
    elif default_file is not None:
        where = default_file + ": "
    else:
        where = ""
    parts.append(visible(f"{where}{diag.severity}: {diag.message} [{diag.code}]"))
    if diag.span is not None and diag.span.source is not None:
        text = diag.span.source.line(diag.span.line)
        if text is not None:
            gutter = f"{diag.span.line:>5} | "
            printable = "".join(ch if ch == "\t" or ch.isprintable() else "?" for ch in text)
            shown, span = _window(printable, diag.span)
            parts.append(gutter + shown)
            parts.append(" " * (len(gutter) - 2) + "| " + _caret_line(shown, span))
    for note in diag.notes:
        parts.append(visible(f"note: {note}"))
    if diag.hint:
        parts.append(visible(f"hint: {diag.hint}"))
    return "\n".join(parts)


def render_diagnostics(diags: list[Diagnostic] | tuple[Diagnostic, ...]) -> str:
    return "\n\n".join(render_diagnostic(d) for d in diags)


def diagnostics_to_json(diags: list[Diagnostic] | tuple[Diagnostic, ...]) -> str:
    return json.dumps([d.to_dict() for d in diags], indent=2)


class SadslError(Exception):
    """Root of every error sadsl raises on bad input; ``str()`` is the rendered diagnostic."""

    def __init__(self, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...]) -> None:
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        super().__init__(render_diagnostics(self.diagnostics))

    def __str__(self) -> str:
        return render_diagnostics(self.diagnostics)

    def __reduce__(self) -> tuple[object, ...]:
        # Errors cross process boundaries (sweep workers): rebuild from the diagnostics,
        # not from ``args`` (the rendered text).
        return (_restore, (type(self), self.diagnostics, {}))

    @classmethod
    def single(
        cls,
        code: str,
        message: str,
        span: Span | None = None,
        hint: str | None = None,
    ) -> Self:
        return cls([Diagnostic("error", code, message, span, hint)])


class SpecSyntaxError(SadslError):
    """The spec text does not follow the grammar (or is not valid UTF-8 text)."""


class SpecError(SadslError):
    """The spec parses but breaks a semantic rule (names, domains, determinism, ...)."""


class CompileError(SadslError):
    """A checked spec cannot be compiled as asked (e.g. a dense table would be too large)."""


class FormulaTooLargeError(SpecError):
    """Translating a temporal formula would exceed the configured automaton size."""


class NotApplicableError(SadslError):
    """A method does not apply to this spec (e.g. the tau-MDP baseline on an unbounded task)."""


class TaskError(SadslError):
    """A task file (TOML) is malformed or inconsistent with its spec."""


class SweepError(SadslError):
    """A sweep cannot start, resume or finish as asked (codes S001-S099)."""


class ClaimsError(SadslError):
    """A claims file (TOML: the paper's claims as comparisons) is malformed."""


def _restore(
    cls: type[SadslError], diagnostics: tuple[Diagnostic, ...], state: dict[str, Any]
) -> SadslError:
    """Unpickle the errors below (their ``__init__`` takes more than the diagnostics)."""
    return cls(diagnostics, **state)


class OutputError(SadslError, OSError):
    """A file could not be written (``path`` names it; ``errno`` is the OS error, if any).

    Also an :class:`OSError`, so ``except OSError`` keeps working; the CLI exits 2.
    """

    def __init__(
        self,
        diagnostics: list[Diagnostic] | tuple[Diagnostic, ...],
        *,
        path: str | None = None,
        errno: int | None = None,
    ) -> None:
        super().__init__(diagnostics)
        self.path = path
        self.errno = errno
        self.filename = path
        self.strerror = diagnostics[0].message if diagnostics else None

    def __reduce__(self) -> tuple[object, ...]:
        return (_restore, (type(self), self.diagnostics, {"path": self.path, "errno": self.errno}))


class InputError(SadslError, OSError):
    """A file cannot be read safely: not a regular file (I001) or larger than the input
    limit (I002); ``path`` names it.  Also an :class:`OSError`; the CLI exits 2."""

    def __init__(
        self, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...], *, path: str | None = None
    ) -> None:
        super().__init__(diagnostics)
        self.path = path
        self.filename = path
        self.strerror = diagnostics[0].message if diagnostics else None

    def __reduce__(self) -> tuple[object, ...]:
        return (_restore, (type(self), self.diagnostics, {"path": self.path}))


class CompiledFileError(SadslError, ValueError):
    """A compiled file (``sadsl-compiled/1``) is malformed or disagrees with its own spec.

    ``fields`` holds, per diagnostic, its position: a JSON path such as ``edges[3].phi_sym``
    (empty for the whole document); ``source`` names the file.
    """

    def __init__(
        self,
        diagnostics: list[Diagnostic] | tuple[Diagnostic, ...],
        *,
        fields: tuple[str, ...] = (),
        source: str = "<compiled>",
    ) -> None:
        self.fields = tuple(fields) + ("",) * (len(diagnostics) - len(fields))
        self.source = source
        super().__init__(diagnostics)

    def __str__(self) -> str:
        return "\n\n".join(
            render_diagnostic(d, f"{self.source}: {f}" if f else self.source)
            for d, f in zip(self.diagnostics, self.fields, strict=True)
        )

    def __reduce__(self) -> tuple[object, ...]:
        state = {"fields": self.fields, "source": self.source}
        return (_restore, (type(self), self.diagnostics, state))


class ArgumentTypeError(SadslError, TypeError):
    """A public function got an argument of the wrong type (also a :class:`TypeError`)."""

    def __reduce__(self) -> tuple[object, ...]:
        return (_restore, (type(self), self.diagnostics, {}))


class ArgumentValueError(SadslError, ValueError):
    """A public function got an argument of the right type but a bad value (a ValueError)."""

    def __reduce__(self) -> tuple[object, ...]:
        return (_restore, (type(self), self.diagnostics, {}))
