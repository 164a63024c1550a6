"""Lark's errors on a HOA file -> positioned diagnostics in words (H001-H003), with hints.

The same shape as the ``.sa`` messages (:mod:`sadsl.syntax.messages`): what was found, what
the grammar would take there (computed exactly from the LALR state), and a hint that names
the fix for the usual slips of hand-written HOA.
"""

from __future__ import annotations

from lark import Lark, Token
from lark.exceptions import UnexpectedInput

from ..errors import SourceFile, SpecSyntaxError
from .lark_errors import Dialect, TokenPlace, previous_token, span_at, translate

__all__ = ["HEADER_TERMINALS", "hoa_syntax_error"]

HEADER_TERMINALS = frozenset(
    {
        "STATES_H",
        "START_H",
        "AP_H",
        "ALIAS_H",
        "ACCEPTANCE_H",
        "ACC_NAME_H",
        "TOOL_H",
        "NAME_H",
        "PROPERTIES_H",
        "HEADERNAME",
    }
)
_WORDS = {
    "INT": "a number",
    "STRING": 'a quoted string ("...")',
    "IDENTIFIER": "an identifier",
    "ANAME": "an alias (@name)",
    "TRUE": "'t'",
    "FALSE": "'f'",
    "$END": "end of file",
}
_CHAR_HINTS = {
    ":": "a header name is glued to its colon, e.g. 'States: 3'",
    "-": "the body is enclosed in '--BODY--' and '--END--'",
    "=": "labels are Boolean expressions over AP numbers: '!', '&', '|', 't', 'f'",
    ";": "HOA needs no separators: whitespace and newlines separate tokens",
    "#": "comments are written /* ... */",
    "/": "comments are written /* ... */",
}


def _token_hint(tok: Token, expected: set[str], previous: str | None, text: str) -> str | None:
    value = str(tok)
    after = text[tok.end_pos :].lstrip(" \t\r\n") if isinstance(tok.end_pos, int) else ""
    if tok.type in ("IDENTIFIER", "TRUE", "FALSE") and after.startswith(":"):
        return f"a header name is glued to its colon: '{value}:'"
    if previous is None and tok.type != "HOA_H":
        return "a HOA file starts with 'HOA: v1'"
    if tok.type == "IDENTIFIER" and "INT" in expected and "ANAME" in expected:
        return (
            "labels name atomic propositions by number (0 is the first name on the 'AP:' "
            "line) or by an alias such as @a defined with 'Alias: @a 0'"
        )
    if tok.type == "IDENTIFIER" and "STRING" in expected:
        return f'names are quoted strings: "{value}"'
    if tok.type in ("IDENTIFIER", "LPAR", "TRUE", "FALSE") and previous in (
        "Acceptance:",
        "AP:",
    ):
        what = "acceptance sets" if previous == "Acceptance:" else "atomic propositions"
        example = "'Acceptance: 1 Inf(0)'" if previous == "Acceptance:" else '\'AP: 2 "a" "b"\''
        return f"write the number of {what} first, e.g. {example}"
    if tok.type in ("INT", "LSQB") and "INT" not in expected and "STATE_H" in expected:
        return "edges follow a 'State: N' line"
    if tok.type == "STRING" and "INT" in expected and previous == "State:":
        return "a state is numbered before its name: 'State: 0 \"name\"'"
    if tok.type in HEADER_TERMINALS and "BODY" not in expected:
        return "headers come before '--BODY--'"
    return None


def _previous(err: UnexpectedInput) -> str | None:
    """The text of the token before the error; "" after a subtree; None at the start."""
    if not getattr(getattr(err, "state", None), "value_stack", None):
        return None
    tok = previous_token(err)
    return "" if tok is None else str(tok)


_DIALECT = Dialect(
    "H001",
    "H003",
    {**_WORDS, "HEADER": "a header item (NAME: ...)"},
    _CHAR_HINTS,
    (HEADER_TERMINALS, "HEADER"),
)


def hoa_syntax_error(err: UnexpectedInput, source: SourceFile, parser: Lark) -> SpecSyntaxError:
    """The diagnostic for one lark error on a HOA file."""

    def place(tok: Token, expected: set[str]) -> TokenPlace:
        if tok.type == "$END" or tok.line is None:
            line, column = source.end()
            hint = "end the automaton with '--END--'" if "END" in expected else None
            return span_at(source, line, column), "H003", hint
        span = span_at(source, tok.line, tok.column or 1, len(str(tok).split("\n")[0]))
        return span, "H002", _token_hint(tok, expected, _previous(err), source.text)

    return translate(err, source, source.text, parser, _DIALECT, place)
