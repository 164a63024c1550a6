"""Lark, one way for both grammars (``.sa`` and HOA v1): the grammar files, the LALR parser,
and the spans of tokens and of built nodes."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree

from ..errors import SourceFile, Span

__all__ = ["SpanBuilder", "first_token", "grammar_text", "lalr_parser"]


def grammar_text(name: str) -> str:
    """The grammar file ``name`` (``sadsl.lark``, ``hoa.lark``), read from the installed
    package or from the source tree."""
    packaged = resources.files("sadsl").joinpath("grammar", name)
    if packaged.is_file():
        return packaged.read_text(encoding="utf-8")
    source_tree = Path(__file__).resolve().parents[2] / "grammar" / name
    return source_tree.read_text(encoding="utf-8")


def lalr_parser(name: str, strict: bool = False, **options: Any) -> Lark:
    """The LALR parser of the grammar file ``name``: contextual lexer, no positions
    propagated (the builders take them from the tokens), placeholders for optional parts;
    ``strict`` fails on any conflict.  ``options``: a postlexer, lexer callbacks."""
    return Lark(
        grammar_text(name),
        parser="lalr",
        lexer="contextual",
        propagate_positions=False,
        maybe_placeholders=True,
        strict=strict,
        **options,
    )


def first_token(node: Tree[Token] | Token) -> Token | None:
    """The first token of a parse tree (depth first, left to right), without recursion."""
    stack: list[Tree[Token] | Token] = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, Token):
            return item
        stack.extend(c for c in reversed(item.children) if c is not None)
    return None


class SpanBuilder:
    """The base of the tree builders: spans in ``source`` of tokens and of built parts."""

    def __init__(self, source: SourceFile) -> None:
        self.source = source

    def tok_span(self, tok: Token) -> Span | None:
        line, column = tok.line, tok.column
        if line is None or column is None:
            return None
        end = tok.end_column or column + len(tok)
        return Span(line, column, tok.end_line or line, end, self.source)

    def span(self, *parts: Any) -> Span | None:
        """From the start of the first part to the end of the last; a part is a token, a
        span, a node with a ``span``, a sequence of parts, or None (skipped)."""
        spans: list[Span] = []
        for p in parts:
            if isinstance(p, Token):
                s = self.tok_span(p)
            elif isinstance(p, Span):
                s = p
            elif isinstance(p, tuple | list):
                s = self.span(*p)
            else:
                s = getattr(p, "span", None)
            if s is not None and s.source is not None:
                spans.append(s)
        if not spans:
            return None
        first, last = spans[0], spans[-1]
        return Span(first.line, first.column, last.end_line, last.end_column, self.source)
