"""The Lark LALR parser for ``.sa`` files; the only module that imports lark."""

from __future__ import annotations

import functools
import threading
from collections.abc import Iterator
from pathlib import Path

from lark import Lark, Token
from lark.exceptions import LarkError, UnexpectedInput

from ..errors import Diagnostic, SourceFile, Span, SpecSyntaxError
from ..ir import Spec
from ..support.perf import paused_gc
from .lalr import lalr_parser
from .layout import Layout, layout_of
from .messages import syntax_error
from .transformer import MAX_DEPTH, MAX_NUMBER_CHARS, TransformLimit, tree_to_spec

__all__ = ["GRAMMAR_FILE", "load", "make_parser", "parse", "parse_with_layout"]

GRAMMAR_FILE = "sadsl.lark"
_OPEN = {"LPAR", "LSQB"}
_CLOSE = {"RPAR", "RSQB"}


class _PostLexer:
    """Drops newlines inside ( ) and [ ], merges blank/comment lines, ends the file with one."""

    always_accept = ("_NL",)

    def __init__(self) -> None:
        self.open_brackets: list[Token] = []  # of the current parse, for error messages

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        # No lookahead here: the contextual lexer lexes each token in the parser state left
        # by the previous one, so a token must be yielded before the next is read.
        opened = self.open_brackets = []
        last: Token | None = None
        for tok in stream:
            if tok.type == "_NL":
                if opened or last is None or last.type == "_NL":
                    continue
            elif tok.type in _OPEN:
                opened.append(tok)
            elif tok.type in _CLOSE and opened:
                opened.pop()
            last = tok
            yield tok
        if last is not None and last.type != "_NL":
            # The end of the file ends the last statement; its empty text marks it.
            end = Token.new_borrow_pos("_NL", "", last)
            end.column = last.end_column or last.column or 1
            yield end


_POSTLEX = _PostLexer()


class _Trivia(threading.local):
    """The comment and closing-brace tokens of the parse running in this thread."""

    def __init__(self) -> None:
        self.comments: list[tuple[int, int, str]] = []
        self.braces: list[tuple[int, int]] = []

    def reset(self) -> None:
        self.comments = []
        self.braces = []

    def comment(self, tok: Token) -> Token:
        self.comments.append((tok.line or 1, tok.column or 1, str(tok)))
        return tok

    def brace(self, tok: Token) -> Token:
        self.braces.append((tok.line or 1, tok.column or 1))
        return tok


_TRIVIA = _Trivia()


@functools.cache
def make_parser(strict: bool = False) -> Lark:
    """The LALR parser, built once per process."""
    callbacks = {"COMMENT": _TRIVIA.comment, "RBRACE": _TRIVIA.brace}
    return lalr_parser(GRAMMAR_FILE, strict, postlex=_POSTLEX, lexer_callbacks=callbacks)


def _span_at(source: SourceFile, line: int, column: int, width: int = 1) -> Span:
    return Span(line, column, line, column + max(width, 1), source)


def parse(text: str, filename: str = "<input>") -> Spec:
    """Parse spec text into IR; raises :class:`SpecSyntaxError` on malformed input."""
    return parse_with_layout(text, filename)[0]


def parse_with_layout(text: str, filename: str = "<input>") -> tuple[Spec, Layout]:
    """Parse spec text into IR, with what the IR leaves out: comments and blank lines."""
    if text.startswith("\ufeff"):
        text = text[1:]
    source = SourceFile(filename, text)
    _TRIVIA.reset()
    with paused_gc():
        spec = _parse(text, source)
    return spec, layout_of(text, _TRIVIA.comments, _TRIVIA.braces)


def _parse(text: str, source: SourceFile) -> Spec:
    try:
        tree = make_parser().parse(text)
    except UnexpectedInput as err:
        raise syntax_error(err, source, text, make_parser(), list(_POSTLEX.open_brackets)) from None
    except LarkError as err:  # pragma: no cover - defensive: no lark error escapes
        raise SpecSyntaxError(
            [Diagnostic("error", "E001", f"cannot parse: {err}", _span_at(source, 1, 1))]
        ) from None
    try:
        return tree_to_spec(tree, source)
    except TransformLimit as limit:
        span = _span_at(source, limit.line, limit.column)
        if limit.kind == "depth":
            diag = Diagnostic(
                "error",
                "E004",
                f"expression nested too deeply (more than {MAX_DEPTH} levels)",
                span,
                "split the expression into named regions",
            )
        else:
            span = _span_at(source, limit.line, limit.column, limit.width)
            diag = Diagnostic(
                "error",
                "E006",
                f"number literal longer than {MAX_NUMBER_CHARS} characters",
                span,
                "numbers must lie within -10^15 .. 10^15",
            )
        raise SpecSyntaxError([diag]) from None


def decode_source(data: bytes, filename: str) -> str:
    """Decode spec bytes as UTF-8, turning a bad byte into a positioned syntax error."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        before = data[: err.start].decode("utf-8", errors="replace")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        source = SourceFile(filename, before)
        raise SpecSyntaxError(
            [
                Diagnostic(
                    "error",
                    "E005",
                    f"the file is not valid UTF-8 (byte 0x{data[err.start]:02x})",
                    _span_at(source, line, column),
                    "save the file as UTF-8 text",
                )
            ]
        ) from None
    if text.startswith("\ufeff"):
        text = text[1:]
    return text


def load(path: str | Path) -> Spec:
    """Read and parse a spec file (no semantic checks)."""
    from ..support.inputs import read_input

    return parse(decode_source(read_input(path), str(path)), str(path))
