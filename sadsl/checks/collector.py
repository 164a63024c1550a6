"""The diagnostic collector that every check (the ``.sa`` checks and the HOA reader) extends."""

from __future__ import annotations

from typing import TypeAlias

from ..errors import Diagnostic, Span

__all__ = ["Collector", "Notes"]

Notes: TypeAlias = tuple[str, ...]


class Collector:
    """Collects diagnostics in the order they are found; nothing is raised here."""

    def __init__(self) -> None:
        self.diags: list[Diagnostic] = []

    def error(
        self, code: str, msg: str, span: Span | None, hint: str | None = None, notes: Notes = ()
    ) -> None:
        self.diags.append(Diagnostic("error", code, msg, span, hint, notes))

    def warn(
        self, code: str, msg: str, span: Span | None, hint: str | None = None, notes: Notes = ()
    ) -> None:
        self.diags.append(Diagnostic("warning", code, msg, span, hint, notes))

    def defined_twice(
        self, code: str, what: str, span: Span | None, hint: str, first: Span | None
    ) -> None:
        """The error "``what`` is defined twice", pointing at the first definition too."""
        notes = (f"first defined at {first.location()}",) if first else ()
        self.error(code, f"{what} is defined twice", span, hint, notes)

    @property
    def has_errors(self) -> bool:
        return any(d.severity == "error" for d in self.diags)
