"""The reader of HOA v1 files (grammar/hoa.lark): text -> :class:`~sadsl.syntax.hoa_model.HoaFile`.

Before lexing, one pass over the text blanks out comments (they nest: ``/* a /* b */ c */``
is one comment) with spaces, keeping newlines so that every position is unchanged, and
stops at ``--ABORT--``, the token a producer writes to discard the automaton it was printing
(``foo--ABORT--`` is an identifier, not an abort).  Syntax errors are diagnostics H001-H006.
"""

from __future__ import annotations

import functools

from lark import Lark
from lark.exceptions import LarkError, UnexpectedInput

from ..errors import Diagnostic, SourceFile, Span, SpecSyntaxError
from .hoa_messages import hoa_syntax_error
from .hoa_model import HoaFile
from .hoa_tree import MAX_HOA_DEPTH, HoaLimit, tree_to_hoa
from .lalr import lalr_parser

__all__ = ["HOA_GRAMMAR_FILE", "make_hoa_parser", "parse_hoa"]

HOA_GRAMMAR_FILE = "hoa.lark"
_WORD = frozenset("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_-")
_ABORT = "--ABORT--"


@functools.cache
def make_hoa_parser(strict: bool = False) -> Lark:
    """The LALR parser of HOA files, built once per process."""
    return lalr_parser(HOA_GRAMMAR_FILE, strict)


def _error(
    source: SourceFile, code: str, line: int, column: int, width: int, msg: str, hint: str
) -> SpecSyntaxError:
    span = Span(line, column, line, column + width, source)
    return SpecSyntaxError([Diagnostic("error", code, msg, span, hint)])


def _position(text: str, at: int) -> tuple[int, int]:
    line = text.count("\n", 0, at) + 1
    return line, at - (text.rfind("\n", 0, at) + 1) + 1


def _blank_comments(text: str, source: SourceFile) -> str:
    """``text`` with every comment replaced by spaces (newlines kept); stops at --ABORT--."""
    out: list[str] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == '"':  # a string: copy it whole (an unclosed one is lark's to report)
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(text[i : j + 1])
            i = j + 1
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            if depth:
                line, column = _position(text, i)
                raise _error(
                    source,
                    "H004",
                    line,
                    column,
                    2,
                    "comment not closed before the end of the file",
                    "close it with '*/' (comments nest: every '/*' needs its own '*/')",
                )
            out.append("".join(c if c in "\r\n" else " " for c in text[i:j]))
            i = j
        elif text.startswith(_ABORT, i) and (i == 0 or text[i - 1] not in _WORD):
            line, column = _position(text, i)
            raise _error(
                source,
                "H005",
                line,
                column,
                len(_ABORT),
                "the automaton was aborted by the tool that wrote it (--ABORT--)",
                "the producer hit an error while printing; run it again and check its messages",
            )
        elif ch in _WORD:  # a whole word: '--ABORT--' inside an identifier is no abort
            j = i + 1
            while j < n and text[j] in _WORD:
                j += 1
            out.append(text[i:j])
            i = j
        else:
            out.append(ch)
            i += 1
    return "".join(out)


def parse_hoa(text: str, filename: str = "<hoa>") -> HoaFile:
    """Parse HOA text; raises :class:`~sadsl.errors.SpecSyntaxError` (H001-H006)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    source = SourceFile(filename, text)
    cleaned = _blank_comments(text, source)
    if not cleaned.lstrip().startswith("HOA:"):  # maybe no HOA file at all: quote nothing
        raise SpecSyntaxError(
            [
                Diagnostic(
                    "error",
                    "H002",
                    f"{filename} is not a HOA file: it does not begin with 'HOA:'",
                    None,
                    "a HOA file starts with 'HOA: v1' (the file's text is not shown: it may "
                    "be any file)",
                )
            ]
        )
    try:
        tree = make_hoa_parser().parse(cleaned)
    except UnexpectedInput as err:
        raise hoa_syntax_error(err, source, make_hoa_parser()) from None
    except LarkError as err:  # pragma: no cover - defensive: no lark error escapes
        raise _error(source, "H002", 1, 1, 1, f"cannot parse: {err}", "check the file") from None
    try:
        return tree_to_hoa(tree, source)
    except HoaLimit as limit:
        if limit.kind == "depth":
            raise _error(
                source,
                "H006",
                limit.line,
                limit.column,
                1,
                f"label expression nested too deeply (more than {MAX_HOA_DEPTH} levels)",
                "simplify the label, e.g. with an alias ('Alias: @x ...')",
            ) from None
        raise _error(
            source,
            "H006",
            limit.line,
            limit.column,
            limit.width,
            "number too large for HOA",
            "HOA numbers (of states, propositions and sets) are below 2^31 = 2147483648",
        ) from None
