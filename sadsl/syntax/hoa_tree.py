"""Lark parse tree of a HOA file -> :mod:`sadsl.syntax.hoa_model` nodes (one rule, one method).

Bottom-up without recursion, like the ``.sa`` transformer; no validation happens here except
the two limits that protect later stages: nesting depth and the length of a number.
"""

from __future__ import annotations

import re
from typing import Any, cast

from lark import Token, Tree

from ..errors import SourceFile, Span
from .hoa_model import (
    AccAnd,
    AccConst,
    Acceptance,
    AccOr,
    AccSet,
    HeaderItem,
    HoaAcceptance,
    HoaAccName,
    HoaAlias,
    HoaAP,
    HoaAutomaton,
    HoaEdge,
    HoaFile,
    HoaName,
    HoaOther,
    HoaProperties,
    HoaStart,
    HoaState,
    HoaStates,
    HoaTool,
    Label,
    LabelAlias,
    LabelAnd,
    LabelAP,
    LabelConst,
    LabelNot,
    LabelOr,
)
from .lalr import SpanBuilder, bottom_up, first_token

__all__ = ["MAX_HOA_DEPTH", "MAX_INT", "MAX_INT_CHARS", "HoaLimit", "tree_to_hoa"]

MAX_HOA_DEPTH = 200
_CHAINS = frozenset({"label_or", "label_and", "acc_or", "acc_and"})
MAX_INT = 2**31  # HOA numbers are below 2^31
MAX_INT_CHARS = 10
_UNESCAPE = re.compile(r"\\(.)", re.DOTALL)


class HoaLimit(Exception):
    """A label nested too deeply, or a number literal too long to be a HOA number."""

    def __init__(self, kind: str, tok: Token | None) -> None:
        super().__init__(kind)
        self.kind = kind
        self.line = (tok.line or 1) if tok is not None else 1
        self.column = (tok.column or 1) if tok is not None else 1
        self.width = len(tok) if tok is not None else 1


class _Builder(SpanBuilder):
    """Constructors named after the grammar rules; children are already transformed."""

    @staticmethod
    def text(tok: Token) -> str:
        return _UNESCAPE.sub(r"\1", str(tok)[1:-1])

    # -- the file and its header ---------------------------------------------------------------
    def start(self, *automata: HoaAutomaton) -> HoaFile:
        return HoaFile(tuple(automata), self.source)

    def automaton(self, version: tuple[str, Span | None], *rest: Any) -> HoaAutomaton:
        headers: list[HeaderItem] = []
        states: list[HoaState] = []
        end: Token | None = None
        for item in rest:
            if isinstance(item, HoaState):
                states.append(item)
            elif isinstance(item, Token):
                if item.type == "END":
                    end = item
            else:
                headers.append(item)
        return HoaAutomaton(
            version[0],
            tuple(headers),
            tuple(states),
            self.span(version[1], end),
            version[1],
            None if end is None else self.tok_span(end),
        )

    def version(self, tok: Token, *parts: Token) -> tuple[str, Span | None]:
        return "".join(str(p) for p in parts), self.span(tok, *parts)

    def states_item(self, tok: Token, count: Token) -> HoaStates:
        return HoaStates(int(count), self.span(tok, count))

    def start_item(self, tok: Token, conj: tuple[tuple[int, ...], Span | None]) -> HoaStart:
        return HoaStart(conj[0], self.span(tok, conj[1]))

    def ap_item(self, tok: Token, count: Token, *names: Token) -> HoaAP:
        return HoaAP(
            int(count),
            tuple(self.text(n) for n in names),
            self.span(tok, count, *names),
            tuple(self.tok_span(n) for n in names),
        )

    def alias_item(self, tok: Token, name: Token, expr: Label) -> HoaAlias:
        return HoaAlias(str(name), expr, self.span(tok, expr))

    def acceptance_item(self, tok: Token, count: Token, cond: Acceptance) -> HoaAcceptance:
        return HoaAcceptance(int(count), cond, self.span(tok, cond))

    def acc_name_item(self, tok: Token, name: Token, *params: Token) -> HoaAccName:
        return HoaAccName(str(name), tuple(str(p) for p in params), self.span(tok, name, *params))

    def tool_item(self, tok: Token, name: Token, version: Token | None) -> HoaTool:
        return HoaTool(
            self.text(name),
            None if version is None else self.text(version),
            self.span(tok, name, version),
        )

    def name_item(self, tok: Token, name: Token) -> HoaName:
        return HoaName(self.text(name), self.span(tok, name))

    def properties_item(self, tok: Token, *props: tuple[str, Span | None]) -> HoaProperties:
        return HoaProperties(tuple(p[0] for p in props), self.span(tok, *(p[1] for p in props)))

    def property(self, neg: Token | None, name: Token) -> tuple[str, Span | None]:
        return ("!" if neg is not None else "") + str(name), self.span(neg, name)

    def other_item(self, tok: Token, *values: Token) -> HoaOther:
        return HoaOther(str(tok)[:-1], tuple(str(v) for v in values), self.span(tok, *values))

    # -- labels -------------------------------------------------------------------------------
    def label_or(self, left: Label, _bar: Token, right: Label) -> LabelOr:
        return LabelOr(left, right, self.span(left, right))

    def label_and(self, left: Label, _amp: Token, right: Label) -> LabelAnd:
        return LabelAnd(left, right, self.span(left, right))

    def label_not(self, tok: Token, arg: Label) -> LabelNot:
        return LabelNot(arg, self.span(tok, arg))

    def label_true(self, tok: Token) -> LabelConst:
        return LabelConst(True, self.tok_span(tok))

    def label_false(self, tok: Token) -> LabelConst:
        return LabelConst(False, self.tok_span(tok))

    def label_ap(self, tok: Token) -> LabelAP:
        return LabelAP(int(tok), self.tok_span(tok))

    def label_alias(self, tok: Token) -> LabelAlias:
        return LabelAlias(str(tok), self.tok_span(tok))

    def label_paren(self, lpar: Token, expr: Label, rpar: Token) -> Label:
        return expr

    # -- acceptance ---------------------------------------------------------------------------
    def acc_or(self, left: Acceptance, _bar: Token, right: Acceptance) -> AccOr:
        return AccOr(left, right, self.span(left, right))

    def acc_and(self, left: Acceptance, _amp: Token, right: Acceptance) -> AccAnd:
        return AccAnd(left, right, self.span(left, right))

    def acc_set(
        self, kind: Token, _lpar: Token, neg: Token | None, number: Token, rpar: Token
    ) -> AccSet:
        return AccSet(str(kind), neg is not None, int(number), self.span(kind, rpar))

    def acc_true(self, tok: Token) -> AccConst:
        return AccConst(True, self.tok_span(tok))

    def acc_false(self, tok: Token) -> AccConst:
        return AccConst(False, self.tok_span(tok))

    def acc_paren(self, lpar: Token, cond: Acceptance, rpar: Token) -> Acceptance:
        return cond

    # -- the body -----------------------------------------------------------------------------
    def state_conj(self, *toks: Token) -> tuple[tuple[int, ...], Span | None]:
        numbers = tuple(int(t) for t in toks if t.type == "INT")
        return numbers, self.span(*toks)

    def label(self, lsqb: Token, expr: Label, rsqb: Token) -> tuple[Label, Span | None]:
        return expr, self.span(lsqb, rsqb)

    def acc_sig(self, lbrace: Token, *rest: Token) -> tuple[tuple[int, ...], Span | None]:
        return tuple(int(t) for t in rest if t.type == "INT"), self.span(lbrace, *rest)

    def edge(
        self,
        label: tuple[Label, Span | None] | None,
        conj: tuple[tuple[int, ...], Span | None],
        acc: tuple[tuple[int, ...], Span | None] | None,
    ) -> HoaEdge:
        return HoaEdge(
            None if label is None else label[0],
            conj[0],
            None if acc is None else acc[0],
            self.span(
                None if label is None else label[1], conj[1], None if acc is None else acc[1]
            ),
        )

    def state(
        self,
        tok: Token,
        label: tuple[Label, Span | None] | None,
        number: Token,
        name: Token | None,
        acc: tuple[tuple[int, ...], Span | None] | None,
        *edges: HoaEdge,
    ) -> HoaState:
        return HoaState(
            int(number),
            None if label is None else label[0],
            None if name is None else self.text(name),
            None if acc is None else acc[0],
            edges,
            self.span(
                tok,
                None if label is None else label[1],
                number,
                name,
                None if acc is None else acc[1],
            ),
        )


def tree_to_hoa(tree: Tree[Token], source: SourceFile) -> HoaFile:
    """Transform bottom-up; raises HoaLimit past MAX_HOA_DEPTH or on a number >= MAX_INT."""

    def number(tok: Token) -> None:
        if tok.type == "INT" and (len(tok) > MAX_INT_CHARS or int(tok) >= MAX_INT):
            raise HoaLimit("number", tok)

    built = bottom_up(
        tree,
        _Builder(source),
        max_depth=MAX_HOA_DEPTH,
        too_deep=lambda node: HoaLimit("depth", first_token(node)),
        # [0 | 1 | 2 | ...] is a flat list, not nesting (as in .sa files)
        flat=lambda node, child: child.data == node.data and node.data in _CHAINS,
        check_token=number,
    )
    return cast(HoaFile, built)
