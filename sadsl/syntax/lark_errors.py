"""Lark's syntax errors -> one positioned diagnostic in words, for both grammars.

Each grammar (the ``.sa`` messages in :mod:`sadsl.syntax.messages`, the HOA ones in
:mod:`sadsl.syntax.hoa_messages`) gives a :class:`Dialect`: its codes, the words for its
terminals and the hints for stray characters, and places a bad token and names its fix.
The rest is shared: what was found, and what the grammar would take there, computed
exactly from the LALR state.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import Diagnostic, SourceFile, Span, SpecSyntaxError

__all__ = [
    "Dialect",
    "TokenPlace",
    "accepted",
    "previous_token",
    "span_at",
    "translate",
]

#: Where a bad token is reported and how it is fixed: (span, code, hint).
TokenPlace = tuple[Span, str, str | None]


@dataclass(frozen=True)
class Dialect:
    """What differs between the grammars' messages."""

    char_code: str  # an unexpected character
    end_code: str  # an unexpected end of file
    words: Mapping[str, str]  # terminal -> its words
    char_hints: Mapping[str, str]  # stray character -> its hint
    # Terminals shown as one word (the key in ``words``) when more than two are expected.
    fold: tuple[frozenset[str], str] = (frozenset(), "")


def span_at(source: SourceFile, line: int, column: int, width: int = 1) -> Span:
    return Span(line, column, line, column + max(width, 1), source)


def _describe_terminal(name: str, parser: Lark, dialect: Dialect) -> str:
    if name in dialect.words:
        return dialect.words[name]
    try:
        pattern = parser.get_terminal(name).pattern
    except KeyError:
        return name.lower()
    return f"'{pattern.value}'"


def _expected_words(names: set[str], parser: Lark, dialect: Dialect) -> str:
    folded, word = dialect.fold
    if len(names & folded) > 2:
        names = (names - folded) | {word}
    words = sorted({_describe_terminal(n, parser, dialect) for n in names})
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def accepted(err: UnexpectedInput, parser: Lark) -> set[str] | None:
    """The terminals the parser could really take at the error (exact, unlike lark's sets)."""
    state = getattr(err, "state", None)
    if state is None or not hasattr(state, "parse_conf"):
        return None
    terminals = {t.name for t in parser.terminals} | {"$END"}
    out: set[str] = set()
    for name in state.parse_conf.states[state.position]:
        if name not in terminals:
            continue
        trial = state.copy(deepcopy_values=False)
        try:
            trial.feed_token(Token(name, ""), is_end=name == "$END")
        except (UnexpectedInput, AssertionError, KeyError, IndexError, TypeError):
            continue
        out.add(name)
    return out


def previous_token(err: UnexpectedInput) -> Token | None:
    """The token on top of the parser's stack at the error, if the top is a token."""
    state = getattr(err, "state", None)
    stack = getattr(state, "value_stack", None)
    if stack:
        top = stack[-1]
        if isinstance(top, Token):
            return top
    return None


def _describe_token(tok: Token) -> str:
    if tok.type == "_NL":
        return "end of file" if str(tok) == "" else "end of line"
    if tok.type == "$END":
        return "end of file"
    text = str(tok).replace("\n", " ")
    if len(text) > 30:
        text = text[:27] + "..."
    return f"'{text}'"


def translate(
    err: UnexpectedInput,
    source: SourceFile,
    text: str,
    parser: Lark,
    dialect: Dialect,
    place: Callable[[Token, set[str]], TokenPlace],
    notes: tuple[str, ...] = (),
) -> SpecSyntaxError:
    """The diagnostic for one lark error on ``text``; ``place(token, expected)`` reports an
    unexpected token (its span, code and hint)."""
    if isinstance(err, UnexpectedCharacters):
        at = err.pos_in_stream if isinstance(err.pos_in_stream, int) else -1
        ch = text[at] if 0 <= at < len(text) else ""
        shown = ch if ch.isprintable() else f"\\u{ord(ch):04x}" if ch else "?"
        expected = accepted(err, parser) or set(err.allowed or ())
        msg = f"unexpected character '{shown}'"
        if expected:
            msg += f"; expected {_expected_words(expected, parser, dialect)}"
        span = span_at(source, err.line, err.column)
        hint = dialect.char_hints.get(ch)
        return SpecSyntaxError([Diagnostic("error", dialect.char_code, msg, span, hint, notes)])
    if isinstance(err, UnexpectedToken):
        tok = err.token
        expected = accepted(err, parser) or set(err.expected)
        if tok.type != "$END":
            expected.discard("$END")
        msg = f"unexpected {_describe_token(tok)}"
        if expected:
            msg += f"; expected {_expected_words(expected, parser, dialect)}"
        span, code, hint = place(tok, expected)
        return SpecSyntaxError([Diagnostic("error", code, msg, span, hint, notes)])
    if isinstance(err, UnexpectedEOF):
        line, column = source.end()
        msg = "unexpected end of file"
        if err.expected:
            msg += f"; expected {_expected_words(set(err.expected), parser, dialect)}"
        span = span_at(source, line, column)
        return SpecSyntaxError([Diagnostic("error", dialect.end_code, msg, span, None, notes)])
    raise AssertionError(f"unhandled lark error {type(err).__name__}")  # pragma: no cover
