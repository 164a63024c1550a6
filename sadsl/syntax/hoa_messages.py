"""Lark's errors on a HOA file -> positioned diagnostics in words (H001-H003), with hints.

The same shape as the ``.sa`` messages (:mod:`sadsl.syntax.messages`): what was found, what
the grammar would take there (computed exactly from the LALR state), and a hint that names
the fix for the usual slips of hand-written HOA.
"""

from __future__ import annotations

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import Diagnostic, SourceFile, Span, SpecSyntaxError
from .messages import _accepted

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


def _describe_terminal(name: str, parser: Lark) -> str:
    if name in _WORDS:
        return _WORDS[name]
    try:
        pattern = parser.get_terminal(name).pattern
    except KeyError:
        return name.lower()
    return f"'{pattern.value}'"


def _expected_words(names: set[str], parser: Lark) -> str:
    if len(names & HEADER_TERMINALS) > 2:
        names = (names - HEADER_TERMINALS) | {"HEADER"}
    words = sorted(
        {
            "a header item (NAME: ...)" if n == "HEADER" else _describe_terminal(n, parser)
            for n in names
        }
    )
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _describe_token(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    text = str(tok).replace("\n", " ")
    if len(text) > 30:
        text = text[:27] + "..."
    return f"'{text}'"


def _span_at(source: SourceFile, line: int, column: int, width: int = 1) -> Span:
    return Span(line, column, line, column + max(width, 1), source)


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
    state = getattr(err, "state", None)
    stack = getattr(state, "value_stack", None)
    if stack:
        top = stack[-1]
        if isinstance(top, Token):
            return str(top)
        return ""  # a subtree: something came before
    return None


def hoa_syntax_error(err: UnexpectedInput, source: SourceFile, parser: Lark) -> SpecSyntaxError:
    """The diagnostic for one lark error on a HOA file."""
    if isinstance(err, UnexpectedCharacters):
        text = source.text
        at = err.pos_in_stream if isinstance(err.pos_in_stream, int) else -1
        ch = text[at] if 0 <= at < len(text) else ""
        shown = ch if ch.isprintable() else f"\\u{ord(ch):04x}" if ch else "?"
        expected = _accepted(err, parser) or set(err.allowed or ())
        msg = f"unexpected character '{shown}'"
        if expected:
            msg += f"; expected {_expected_words(expected, parser)}"
        span = _span_at(source, err.line, err.column)
        return SpecSyntaxError([Diagnostic("error", "H001", msg, span, _CHAR_HINTS.get(ch))])
    if isinstance(err, UnexpectedToken):
        tok = err.token
        expected = _accepted(err, parser) or set(err.expected)
        if tok.type != "$END":
            expected.discard("$END")
        msg = f"unexpected {_describe_token(tok)}"
        if expected:
            msg += f"; expected {_expected_words(expected, parser)}"
        if tok.type == "$END" or tok.line is None:
            line, column = source.end()
            span = _span_at(source, line, column)
            code = "H003"
            hint = "end the automaton with '--END--'" if "END" in expected else None
        else:
            span = _span_at(source, tok.line, tok.column or 1, len(str(tok).split("\n")[0]))
            code = "H002"
            hint = _token_hint(tok, expected, _previous(err), source.text)
        return SpecSyntaxError([Diagnostic("error", code, msg, span, hint)])
    if isinstance(err, UnexpectedEOF):
        line, column = source.end()
        msg = "unexpected end of file"
        if err.expected:
            msg += f"; expected {_expected_words(set(err.expected), parser)}"
        return SpecSyntaxError([Diagnostic("error", "H003", msg, _span_at(source, line, column))])
    raise AssertionError(f"unhandled lark error {type(err).__name__}")  # pragma: no cover
