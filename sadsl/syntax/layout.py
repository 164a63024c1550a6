"""What the IR does not keep of a source file: its comments and blank lines.

The parser records every comment token and the closing brace of the automaton while it
lexes (lark lexer callbacks); :func:`layout_of` adds, from the text, where the blank
lines are and whether each comment has a line of its own.  The formatter
(:mod:`sadsl.syntax.formatter`) uses this record to keep comments next to the
statements they annotate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["Comment", "Layout", "layout_of"]


@dataclass(frozen=True, slots=True)
class Comment:
    """``# text`` at ``line``:``column`` (1-based); ``text`` includes the ``#``.

    ``own_line``: nothing but blanks before it on its line (else it trails code).
    ``blank_before``: the source line just above it is blank.
    """

    line: int
    column: int
    text: str
    own_line: bool
    blank_before: bool


@dataclass(frozen=True, slots=True)
class Layout:
    """The comments of a file, in order, where its ``}`` are, and its blank lines."""

    comments: tuple[Comment, ...] = ()
    closing_braces: tuple[tuple[int, int], ...] = ()  # (line, column)
    blank_lines: frozenset[int] = frozenset()

    def blank_before(self, line: int) -> bool:
        """Whether the source line just above ``line`` is blank."""
        return line - 1 in self.blank_lines


def layout_of(
    text: str,
    comments: Iterable[tuple[int, int, str]],
    closing_braces: Iterable[tuple[int, int]] = (),
) -> Layout:
    """The layout of ``text`` given its comment tokens ``(line, column, text)``."""
    lines = text.split("\n")
    blank = frozenset(i for i, t in enumerate(lines, start=1) if not t.strip())
    out = []
    for line, column, body in comments:
        before = lines[line - 1][: column - 1] if 0 < line <= len(lines) else ""
        out.append(Comment(line, column, body.rstrip(), not before.strip(), line - 1 in blank))
    return Layout(tuple(out), tuple(closing_braces), blank)
