"""Lark's syntax errors -> diagnostics in words, with a position and a hint that names a fix."""

from __future__ import annotations

import re
from collections.abc import Sequence

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput

from ..errors import Diagnostic, SourceFile, SpecSyntaxError
from .lark_errors import Dialect, TokenPlace, previous_token, span_at, translate

__all__ = ["syntax_error"]

_WORDS = {
    "NAME": "a name",
    "STRING": "a quoted name",
    "NUMBER": "a number",
    "CMP": "a comparison (<, <=, >, >=, ==, !=)",
    "_NL": "end of line",
    "$END": "end of file",
}
_BARE_PREFIX = re.compile(r"(?:^|[^A-Za-z0-9_\"\]])([XFG])[ \t\f]*\Z")
_BODY = re.compile(r"^\s*(automaton|formula)\b", re.MULTILINE)
_CHAR_HINTS = {
    "=": "compare with '=='",
    '"': 'a quoted name is written "like this" on one line; \\" escapes a quote',
    "{": "braces only delimit an 'automaton { ... }' block",
    "}": "braces only delimit an 'automaton { ... }' block",
    "-": "write negative numbers without a space ('-3'); arithmetic is not supported",
    "+": "arithmetic is not supported; compare a variable with a number",
    "*": "arithmetic is not supported; compare a variable with a number",
    "/": "arithmetic is not supported; compare a variable with a number",
    ";": "statements end at the end of the line; remove the ';'",
    ".": "write decimals with a leading digit, e.g. 0.5",
    "≥": "write '>='",
    "≤": "write '<='",
    "≠": "write '!='",
    "∧": "write '&'",
    "∨": "write '|'",
    "¬": "write '!'",
}
_WORD_HINTS = {
    "and": "write '&' for 'and'",
    "or": "write '|' for 'or'",
    "not": "write '!' for 'not'",
}
_EXPONENT = re.compile(r"[eE][+-]?[0-9]+")


def _until_after_prefix(err: UnexpectedInput, text: str) -> str | None:
    """The operator word before a 'U' that was read as 'until' (``F U`` with a region U)."""
    prev = previous_token(err)
    if prev is None or prev.type != "UNTIL_OP" or prev.start_pos is None:
        return None
    m = _BARE_PREFIX.search(text, 0, prev.start_pos)
    return m.group(1) if m else None


def _token_hint(
    tok: Token, expected: set[str], previous: str | None, body_before: bool, prefix: str | None
) -> str | None:
    value = str(tok)
    if prefix is not None:
        return (
            f"'U' right after '{prefix}' is read as the operator 'until'; for a region or "
            f'variable named U write {prefix} (U) or {prefix} "U"'
        )
    if value in ("automaton", "formula") and body_before:
        return "a spec has one body: either one 'automaton { ... }' block or one 'formula'"
    if value in ("region", "var") and body_before:
        return "declare variables and regions before (or after) the automaton block, not inside it"
    if value.lower() in _WORD_HINTS and tok.type == "NAME":
        return _WORD_HINTS[value.lower()]
    if tok.type == "NAME" and _EXPONENT.fullmatch(value):
        return "exponents are not supported; write the number out, e.g. 1000"
    if value == "=" and "CMP" in expected:
        return "compare with '==' ('=' only appears in 'region NAME = ...')"
    if value in ("&", "|") and previous == value:
        return f"write a single '{value}'"
    if value == ">" and previous == "=":
        return "an implication is written '->'"
    if value == "->" and "NAME" in expected:
        return "an edge is written 'SRC -> DST on GUARD'"
    if tok.type == "_NL" and previous == "on":
        return "every edge needs a guard after 'on' (use 'else' or 'true' for a catch-all)"
    if tok.type == "CMP" and previous is not None and re.fullmatch(r"[+-]?[0-9.]+", previous or ""):
        return "chained comparisons are not supported: write 'x >= 0 & x <= 3'"
    if tok.type == "NAME" and "NUMBER" in expected and "CMP" not in expected:
        return "compare a variable with a number (comparing two variables is not supported)"
    if tok.type == "NAME" and "CMP" in expected:
        return "comparisons are 'variable OP number' or 'number OP variable'"
    if tok.type == "NAME" and "_NL" in expected:
        return "put one statement per line; wrap long expressions in parentheses"
    return None


def _bad_escape(text: str, quote: int) -> int | None:
    """The offset of the first backslash that is not an escape in the quoted name at ``quote``."""
    i = quote + 1
    while i < len(text) and text[i] not in '"\n':
        if text[i] == "\\":
            if i + 1 >= len(text) or text[i + 1] in "\r\n":
                return None  # the name is not closed on its line: that is the error
            if text[i + 1] not in '"\\':
                return i
            i += 1
        i += 1
    return None


def _escape_error(
    source: SourceFile, text: str, at: int, notes: tuple[str, ...]
) -> SpecSyntaxError:
    before = text[:at]
    line = before.count("\n") + 1
    column = at - (before.rfind("\n") + 1) + 1
    nxt = text[at + 1 : at + 2]
    shown = "\\" + (nxt if nxt.isprintable() else f"u{ord(nxt):04x}")
    span = span_at(source, line, column, 2)
    return SpecSyntaxError(
        [
            Diagnostic(
                "error",
                "E007",
                f"unknown escape '{shown}' in a quoted name",
                span,
                'the escapes in quoted names are \\" (a quote) and \\\\ (a backslash); '
                f"for a backslash followed by {nxt!r} write \\\\{nxt}",
                notes,
            )
        ]
    )


def _unclosed(open_brackets: Sequence[Token], line: int | None) -> tuple[str, ...]:
    """Notes for brackets still open at an error on a later line (newlines were dropped)."""
    return tuple(
        f"'{t}' opened at {t.line}:{t.column} is not closed"
        for t in open_brackets
        if line is None or (t.line is not None and t.line < line)
    )


_DIALECT = Dialect("E001", "E003", _WORDS, _CHAR_HINTS)


def syntax_error(
    err: UnexpectedInput,
    source: SourceFile,
    text: str,
    parser: Lark,
    open_brackets: Sequence[Token] = (),
) -> SpecSyntaxError:
    """The diagnostic for one lark error."""
    pos = getattr(err, "pos_in_stream", None)
    body_before = bool(
        _BODY.search(text, 0, pos if isinstance(pos, int) and pos >= 0 else len(text))
    )
    notes = _unclosed(open_brackets, getattr(err, "line", None))
    if isinstance(err, UnexpectedCharacters):
        at = err.pos_in_stream if isinstance(err.pos_in_stream, int) else -1
        if 0 <= at < len(text) and text[at] == '"' and "STRING" in (err.allowed or ()):
            bad = _bad_escape(text, at)
            if bad is not None:
                return _escape_error(source, text, bad, notes)

    def place(tok: Token, expected: set[str]) -> TokenPlace:
        if tok.type == "$END" or tok.line is None:
            line, column = source.end()
            span = span_at(source, line, column)
            code = "E003"
        else:
            line, column = tok.line, tok.column or 1
            width = 1 if tok.type == "_NL" else len(str(tok))
            if tok.type == "_NL":
                # Point just past the statement, not at the next line.
                line_text = source.line(line) or ""
                column = len(line_text.split("#")[0].rstrip()) + 1 if line_text.strip() else column
            span = span_at(source, line, column, width)
            code = "E003" if tok.type == "_NL" and str(tok) == "" else "E002"
        prev = previous_token(err)
        hint = _token_hint(
            tok,
            expected,
            None if prev is None else str(prev),
            body_before,
            _until_after_prefix(err, text),
        )
        return span, code, hint

    return translate(err, source, text, parser, _DIALECT, place, notes)
