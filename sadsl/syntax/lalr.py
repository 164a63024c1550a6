"""Lark, one way for both grammars (``.sa`` and HOA v1): the grammar files, the LALR parser,
and the spans of tokens and of built nodes."""

from __future__ import annotations

from collections.abc import Callable, Collection
from importlib import resources
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree

from ..errors import SourceFile, Span

__all__ = ["SpanBuilder", "bottom_up", "first_token", "grammar_text", "lalr_parser"]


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


def bottom_up(
    tree: Tree[Token],
    builder: object,
    *,
    max_depth: int,
    too_deep: Callable[[Tree[Token]], Exception],
    flat: Callable[[Tree[Token], Tree[Token]], bool],
    check_token: Callable[[Token], None],
    skip: Collection[str] = (),
) -> Any:
    """``builder.RULE(*children)`` on every node of ``tree``, children first, without
    recursion (the depth limit protects the later stages); the result at the root.

    A child for which ``flat(node, child)`` holds is no level deeper than its node (a
    chain of one operator, a declaration); past ``max_depth`` levels ``too_deep(node)``
    is raised.  ``check_token`` sees every token before any node is built (it raises on
    one it refuses); tokens of the types in ``skip`` are not passed to the builder.
    """
    results: dict[int, Any] = {}
    stack: list[tuple[Tree[Token], int, bool]] = [(tree, 0, False)]
    while stack:
        node, depth, expanded = stack.pop()
        if not expanded:
            if depth > max_depth:
                raise too_deep(node)
            stack.append((node, depth, True))
            for child in node.children:
                if isinstance(child, Tree):
                    stack.append((child, depth if flat(node, child) else depth + 1, False))
                elif isinstance(child, Token):
                    check_token(child)
            continue
        args = [
            results.pop(id(child)) if isinstance(child, Tree) else child
            for child in node.children
            if not (isinstance(child, Token) and child.type in skip)
        ]
        method: Callable[..., Any] = getattr(builder, node.data)
        results[id(node)] = method(*args)
    return results[id(tree)]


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
