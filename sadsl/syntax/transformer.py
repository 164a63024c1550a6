"""Lark parse tree -> IR: one grammar rule, one constructor; no validation here.

Spans are computed from the tokens (the parser runs without ``propagate_positions``,
which is 25% faster on large specs): a node spans from its first to its last token.
"""

from __future__ import annotations

import dataclasses
import re
from fractions import Fraction
from typing import Any, cast

from lark import Token, Tree

from ..errors import SourceFile, Span
from ..ir import (
    Always,
    And,
    Automaton,
    AutomatonImport,
    Binding,
    BoolConst,
    Bounds,
    CmpOp,
    Compare,
    Edge,
    Else,
    Eventually,
    Expr,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    Region,
    RegionRef,
    Spec,
    Until,
    Variable,
    VarKind,
)
from .lalr import SpanBuilder, bottom_up, first_token

__all__ = ["MAX_DEPTH", "MAX_NUMBER_CHARS", "TransformLimit", "tree_to_spec"]

MAX_DEPTH = 200
# Chains of these operators are flat lists (evaluated without recursion downstream);
# ``a U b U c`` is ``a U (b U c)``, real nesting, and counts one level per operator.
_CHAINS = frozenset({"conj", "disj", "implies"})
_DECLARATIONS = frozenset(
    {
        "start",
        "region_decl",
        "formula",
        "automaton",
        "edge",
        "bindings",
        "binding",
        "automaton_import",
    }
)
MAX_NUMBER_CHARS = 40
_UNESCAPE = re.compile(r"\\(.)")


class TransformLimit(Exception):
    """The tree is too deep, or a number literal too long, to be turned into IR safely."""

    def __init__(self, kind: str, line: int, column: int, width: int = 1) -> None:
        super().__init__(kind)
        self.kind = kind
        self.line = line
        self.column = column
        self.width = width


class _Name(str):
    """A name with the span it was written at (only lives during the transform)."""

    span: Span | None


class _Builder(SpanBuilder):
    """Constructors named after the grammar rules; children are already transformed."""

    def name(self, tok: Token) -> _Name:
        text = str(tok)
        if tok.type == "STRING":
            text = _UNESCAPE.sub(r"\1", text[1:-1])
        out = _Name(text)
        out.span = self.tok_span(tok)
        return out

    # -- declarations -------------------------------------------------------------------
    def name_list(self, *names: Token) -> tuple[_Name, ...]:
        return tuple(self.name(n) for n in names)

    def var_type(self, tok: Token) -> VarKind:
        return cast(VarKind, str(tok))

    def spec_decl(self, name: Token) -> tuple[str, _Name]:
        return ("spec", self.name(name))

    def var_decl(
        self,
        names: tuple[_Name, ...],
        kind: VarKind,
        lsqb: Token,
        lo: Token,
        hi: Token,
        rsqb: Token,
    ) -> list[Variable]:
        domain = self.span(lsqb, rsqb)
        return [
            Variable(str(n), kind, Fraction(str(lo)), Fraction(str(hi)), n.span, domain)
            for n in names
        ]

    def region_decl(self, name: Token, expr: Expr) -> Region:
        n = self.name(name)
        return Region(str(n), expr, n.span)

    def formula(self, expr: Expr) -> Formula:
        return Formula(expr, expr.span)

    def initial_decl(self, names: tuple[_Name, ...]) -> tuple[str, tuple[_Name, ...]]:
        return ("initial", names)

    def accepting_decl(self, names: tuple[_Name, ...]) -> tuple[str, tuple[_Name, ...]]:
        return ("accepting", names)

    def locations_decl(self, names: tuple[_Name, ...]) -> tuple[str, tuple[_Name, ...]]:
        return ("locations", names)

    def edge(self, src: Token, dst: Token, guard: Expr | Else) -> Edge:
        s, d = self.name(src), self.name(dst)
        return Edge(str(s), str(d), guard, self.span(src, guard), s.span, d.span)

    def else_guard(self, tok: Token) -> Else:
        return Else(self.tok_span(tok))

    def automaton(self, keyword: Token, *stmts: Any) -> Automaton:
        initial: list[_Name] = []
        accepting: list[_Name] = []
        locations: list[_Name] | None = None
        edges: list[Edge] = []
        for stmt in stmts:
            if isinstance(stmt, Edge):
                edges.append(stmt)
            elif isinstance(stmt, tuple):
                kind, names = stmt
                if kind == "initial":
                    initial.extend(names)
                elif kind == "accepting":
                    accepting.extend(names)
                else:
                    locations = (locations or []) + list(names)
        return Automaton(
            initial=tuple(str(n) for n in initial),
            accepting=tuple(str(n) for n in accepting),
            edges=tuple(edges),
            locations=None if locations is None else tuple(str(n) for n in locations),
            span=self.tok_span(keyword),
            initial_spans=tuple(n.span for n in initial),
            accepting_spans=tuple(n.span for n in accepting),
            location_spans=tuple(n.span for n in locations or ()),
        )

    def automaton_import(
        self, keyword: Token, path: Token, bindings: tuple[Binding, ...] | None
    ) -> AutomatonImport:
        return AutomatonImport(
            _UNESCAPE.sub(r"\1", str(path)[1:-1]),
            bindings or (),
            self.span(keyword, path, bindings or ()),
            self.tok_span(path),
        )

    def bindings(self, *items: Binding) -> tuple[Binding, ...]:
        return items

    def binding(self, name: Token, expr: Expr) -> Binding:
        n = self.name(name)
        return Binding(str(n), expr, self.span(name, expr), n.span)

    def start(self, *items: Any) -> Spec:
        name: _Name | None = None
        variables: list[Variable] = []
        regions: list[Region] = []
        body: Automaton | Formula | AutomatonImport | None = None
        for item in items:
            if isinstance(item, tuple) and item and item[0] == "spec":
                name = item[1]
            elif isinstance(item, list):
                variables.extend(item)
            elif isinstance(item, Region):
                regions.append(item)
            elif isinstance(item, Automaton | Formula | AutomatonImport):
                body = item
        return Spec(
            name=None if name is None else str(name),
            variables=tuple(variables),
            regions=tuple(regions),
            body=body,
            span=Span(1, 1, 1, 2, self.source),
            name_span=None if name is None else name.span,
        )

    # -- expressions --------------------------------------------------------------------
    def true(self, tok: Token) -> BoolConst:
        return BoolConst(True, self.tok_span(tok))

    def false(self, tok: Token) -> BoolConst:
        return BoolConst(False, self.tok_span(tok))

    def region_ref(self, name: Token) -> RegionRef:
        n = self.name(name)
        return RegionRef(str(n), n.span)

    def compare_var_first(self, var: Token, op: Token, value: Token) -> Compare:
        return Compare(
            str(self.name(var)),
            cast(CmpOp, str(op)),
            Fraction(str(value)),
            True,
            self.span(var, value),
        )

    def compare_const_first(self, value: Token, op: Token, var: Token) -> Compare:
        return Compare(
            str(self.name(var)),
            cast(CmpOp, str(op)),
            Fraction(str(value)),
            False,
            self.span(value, var),
        )

    def negation(self, op: Token, arg: Expr) -> Not:
        return Not(arg, self.span(op, arg))

    def next(self, op: Token, arg: Expr) -> Next:
        return Next(arg, self.span(op, arg))

    def conj(self, left: Expr, right: Expr) -> And:
        return And(left, right, self.span(left, right))

    def disj(self, left: Expr, right: Expr) -> Or:
        return Or(left, right, self.span(left, right))

    def implies(self, left: Expr, right: Expr) -> Implies:
        return Implies(left, right, self.span(left, right))

    def bounds(self, lsqb: Token, lo: Token, hi: Token, rsqb: Token) -> Bounds:
        return Bounds(Fraction(str(lo)), Fraction(str(hi)), self.span(lsqb, rsqb))

    def paren(self, lpar: Token, expr: Expr, rpar: Token) -> Expr:
        """Parentheses leave no node; they only widen the span of what they enclose."""
        return dataclasses.replace(expr, span=self.span(lpar, rpar))

    def eventually(self, op: Token, *rest: Any) -> Eventually:
        """``F[a,b] arg`` or ``F arg`` (two grammar alternatives: see the grammar)."""
        bounds, arg = rest if len(rest) == 2 else (None, rest[0])
        return Eventually(arg, bounds, self.span(op, arg))

    def always(self, op: Token, *rest: Any) -> Always:
        """``G[a,b] arg`` or ``G arg``."""
        bounds, arg = rest if len(rest) == 2 else (None, rest[0])
        return Always(arg, bounds, self.span(op, arg))

    def until(self, left: Expr, op: Token, bounds: Bounds | None, right: Expr) -> Until:
        return Until(left, right, bounds, self.span(left, right))


def tree_to_spec(tree: Tree[Token], source: SourceFile) -> Spec:
    """Transform bottom-up without recursion (the depth limit protects later stages).

    Raises :class:`TransformLimit` for expressions nested more than MAX_DEPTH levels deep
    (a chain of one binary operator counts as one level) and for number literals longer
    than MAX_NUMBER_CHARS.
    """

    def too_deep(node: Tree[Token]) -> TransformLimit:
        tok = first_token(node)
        return TransformLimit("depth", tok.line or 1 if tok else 1, tok.column or 1 if tok else 1)

    def flat(node: Tree[Token], child: Tree[Token]) -> bool:
        # A chain of one operator (a & b & c, a -> b -> c) is one level, not one per
        # operand: it is a flat list, not nesting.  Declarations are no level: n nested
        # parentheses are n levels.
        chained = child.data == node.data and node.data in _CHAINS
        return chained or node.data in _DECLARATIONS

    def number(tok: Token) -> None:
        if tok.type == "NUMBER" and len(tok) > MAX_NUMBER_CHARS:
            raise TransformLimit("number", tok.line or 1, tok.column or 1, len(tok))

    built = bottom_up(
        tree,
        _Builder(source),
        max_depth=MAX_DEPTH,
        too_deep=too_deep,
        flat=flat,
        check_token=number,
        skip=("_NL",),
    )
    return cast(Spec, built)
