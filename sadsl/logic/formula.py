"""Hash-consed temporal formulas in negation normal form, built from the IR.

A formula of the IR is turned into *nodes* of a :class:`Table`: every node is a tuple
``(kind, strong, lo, hi, left, right, children)`` interned to an ``int`` id, so that structurally
equal subformulas share one id and equality is ``==`` on ints.  Negations are pushed down
to the atoms (the maximal temporal-free subformulas, see :mod:`sadsl.logic.alphabet`),
which needs the *weak* dual of every strong operator on finite traces:

=============  ===============================================================
``X φ``        strong: the next position exists and φ holds there
``X~ φ``       weak: if the next position exists, φ holds there (= ``!X !φ``)
``F[a,b] φ``   strong: φ at some existing j in [i+a, i+b]
``F~[a,b] φ``  weak: the trace ends before i+b, or φ at some such j (= ``!G[a,b] !φ``)
``G[a,b] φ``   strong: the trace reaches i+b and φ holds on [i+a, i+b]
``G~[a,b] φ``  weak: φ at every existing j in [i+a, i+b] (= ``!F[a,b] !φ``); also ``G φ``
``φ U[a,b] ψ`` strong: ψ at some existing j in [i+a, i+b], φ on [i, j)
``φ R[a,b] ψ`` weak: at every existing j in the window, ψ at j or φ somewhere in [i, j)
=============  ===============================================================

``hi`` is ``None`` for an unbounded operator (``F φ``, ``G φ``, ``φ U ψ``: ``lo`` is 0).
The constructors simplify locally (flattening, sorting and deduplicating ``&``/``|``,
constants, complementary literals) and :meth:`Table.implies` decides a cheap, sound
implication between nodes with the same body (window containment), which the residual
layer uses for subsumption.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TypeAlias

from ..ir import (
    Always,
    And,
    BoolConst,
    Eventually,
    Expr,
    Implies,
    Next,
    Not,
    Or,
    Until,
    iter_subexprs,
)
from ..syntax.printer import format_expr

__all__ = [
    "AND",
    "EV",
    "FALSE",
    "GL",
    "LIT",
    "NEXT",
    "OR",
    "TRUE",
    "UNT",
    "Node",
    "NodeId",
    "Table",
    "expr_key",
    "strip_not",
    "temporal_free_ids",
]

NodeId: TypeAlias = int
Node: TypeAlias = tuple[int, bool, int, int | None, int, int, tuple[int, ...]]

# Node kinds.  LIT: left = atom index, strong = polarity.  AND/OR: sorted children ids;
# NEXT, EV, GL: left = the argument; UNT: left U right.  Unused fields are 0 / ().
TRUE_K, FALSE_K, LIT, AND, OR, NEXT, EV, GL, UNT = range(9)
TRUE: NodeId = 0
FALSE: NodeId = 1


def strip_not(expr: Expr) -> tuple[Expr, bool]:
    """``expr`` without its leading negations, and whether an odd number was removed."""
    neg = False
    while isinstance(expr, Not):
        expr, neg = expr.arg, not neg
    return expr, neg


def temporal_free_ids(expr: Expr) -> set[int]:
    """The ``id()`` of every subexpression of ``expr`` that contains no temporal operator."""
    temporal: set[int] = set()
    for e in reversed(iter_subexprs(expr)):  # children before their parents
        match e:
            case Next() | Eventually() | Always() | Until():
                temporal.add(id(e))
            case Not(arg) if id(arg) in temporal:
                temporal.add(id(e))
            case And(l, r) | Or(l, r) | Implies(l, r) if id(l) in temporal or id(r) in temporal:
                temporal.add(id(e))
            case _:
                pass
    return {id(e) for e in iter_subexprs(expr) if id(e) not in temporal}


def expr_key(expr: Expr) -> str:
    """A structural key of an IR expression: equal keys exactly for equal expressions.

    Its canonical text (``parse(format_expr(e)) == e``), computed without recursion;
    hashing the frozen IR nodes themselves recurses once per level of a deep tree.
    """
    return format_expr(expr)


def _kind(e: Expr, neg: bool) -> int:
    """AND or OR: the connective ``e`` (a Boolean operator) becomes in NNF under ``neg``."""
    disjunctive = isinstance(e, Or | Implies)
    return AND if disjunctive == neg else OR


def _window(e: Eventually | Always | Until) -> tuple[int, int | None]:
    if e.bounds is None:
        return 0, None
    return int(e.bounds.lo), int(e.bounds.hi)


def _operands(e: Expr, neg: bool, free: set[int]) -> list[tuple[Expr, bool]]:
    """The operands of ``e`` with their polarities; a chain of one connective is flattened."""
    match e:
        case Not(arg):
            return [(arg, not neg)]
        case Next(arg) | Eventually(arg) | Always(arg):
            return [(arg, neg)]
        case Until(left, right):
            return [(left, neg), (right, neg)]
        case And() | Or() | Implies():
            kind = _kind(e, neg)
            out: list[tuple[Expr, bool]] = []
            todo: list[tuple[Expr, bool]] = [(e, neg)]
            while todo:
                node, pol = todo.pop()
                if (
                    isinstance(node, And | Or | Implies)
                    and id(node) not in free
                    and _kind(node, pol) == kind
                ):
                    left_pol = not pol if isinstance(node, Implies) else pol
                    todo += [(node.right, pol), (node.left, left_pol)]
                else:
                    out.append((node, pol))
            return out
    raise TypeError(f"unexpected node {type(e).__name__}")


class Table:
    """The interning table of one translation: node tuples <-> ids, plus memo tables.

    Only ever grows; every id stays valid, so results can be memoised by id.
    """

    def __init__(self) -> None:
        self.nodes: list[Node] = []
        self._ids: dict[Node, NodeId] = {}
        self._implies: dict[tuple[NodeId, NodeId], bool] = {}
        self._intern((TRUE_K, True, 0, 0, 0, 0, ()))
        self._intern((FALSE_K, True, 0, 0, 0, 0, ()))

    def _intern(self, node: Node) -> NodeId:
        got = self._ids.get(node)
        if got is None:
            got = len(self.nodes)
            self.nodes.append(node)
            self._ids[node] = got
        return got

    # -- constructors ---------------------------------------------------------------------
    def lit(self, atom: int, positive: bool) -> NodeId:
        return self._intern((LIT, positive, 0, 0, atom, 0, ()))

    def _nary(self, kind: int, children: list[NodeId]) -> NodeId:
        unit, zero = (TRUE, FALSE) if kind == AND else (FALSE, TRUE)
        flat: set[NodeId] = set()
        for c in children:
            node = self.nodes[c]
            if node[0] == kind:
                flat.update(node[6])
            elif c == zero:
                return zero
            elif c != unit:
                flat.add(c)
        lits = {(n[4], n[1]) for n in (self.nodes[c] for c in flat) if n[0] == LIT}
        if any((a, not pol) in lits for a, pol in lits):
            return zero  # p & !p, or p | !p
        if not flat:
            return unit
        if len(flat) == 1:
            return next(iter(flat))
        return self._intern((kind, True, 0, 0, 0, 0, tuple(sorted(flat))))

    def conj(self, *children: NodeId) -> NodeId:
        return self._nary(AND, list(children))

    def disj(self, *children: NodeId) -> NodeId:
        return self._nary(OR, list(children))

    def next(self, strong: bool, arg: NodeId) -> NodeId:
        if arg == (FALSE if strong else TRUE):
            return arg
        return self._intern((NEXT, strong, 0, 0, arg, 0, ()))

    def ev(self, strong: bool, lo: int, hi: int | None, arg: NodeId) -> NodeId:
        """``F[lo,hi]`` (strong) or ``F~[lo,hi]`` (weak, bounded only)."""
        if hi == 0:  # F[0,0] φ = φ: nodes are only evaluated at existing positions
            return arg
        if strong and arg == FALSE:
            return FALSE
        if not strong and (arg == TRUE or hi is None):
            return TRUE
        return self._intern((EV, strong, lo, hi, arg, 0, ()))

    def gl(self, strong: bool, lo: int, hi: int | None, arg: NodeId) -> NodeId:
        """``G[lo,hi]`` (strong, bounded only) or ``G~[lo,hi]`` (weak)."""
        if hi == 0:
            return arg
        if strong and (arg == FALSE or hi is None):
            return FALSE
        if not strong and arg == TRUE:
            return TRUE
        return self._intern((GL, strong, lo, hi, arg, 0, ()))

    def unt(self, strong: bool, lo: int, hi: int | None, left: NodeId, right: NodeId) -> NodeId:
        """``left U[lo,hi] right`` (strong) or ``left R[lo,hi] right`` (weak)."""
        if hi == 0:
            return right
        if strong and right == FALSE:
            return FALSE
        if not strong and right == TRUE:
            return TRUE
        return self._intern((UNT, strong, lo, hi, left, right, ()))

    def shifted(self, node_id: NodeId, lo: int, hi: int | None) -> NodeId:
        """The F/G/U node ``node_id`` with the window ``[lo, hi]``."""
        kind, strong, _, _, left, right, _ = self.nodes[node_id]
        if kind == EV:
            return self.ev(strong, lo, hi, left)
        if kind == GL:
            return self.gl(strong, lo, hi, left)
        return self.unt(strong, lo, hi, left, right)

    # -- from the IR ----------------------------------------------------------------------
    def from_expr(self, expr: Expr, atoms: Mapping[str, int]) -> NodeId:
        """The NNF node of ``expr``; ``atoms`` maps the :func:`expr_key` of each of its
        temporal-free parts (without leading negations) to the atom's index.

        Evaluated without recursion: a flat chain of thousands of ``&`` is a deep IR tree.
        A chain of one Boolean operator becomes one n-ary node at once.
        """
        free = temporal_free_ids(expr)
        memo: dict[tuple[int, bool], NodeId] = {}
        # (node, polarity, operands): operands None = to expand, else the (operand,
        # polarity) pairs whose nodes are in ``memo`` by the time the entry is popped again.
        stack: list[tuple[Expr, bool, list[tuple[Expr, bool]] | None]] = [(expr, False, None)]
        while stack:
            e, neg, operands = stack.pop()
            key = (id(e), neg)
            if key in memo:
                continue
            if operands is not None:
                memo[key] = self._combine(e, neg, [memo[id(c), n] for c, n in operands])
                continue
            if id(e) in free:
                core, flip = strip_not(e)
                positive = flip == neg
                if isinstance(core, BoolConst):
                    memo[key] = TRUE if core.value == positive else FALSE
                else:
                    memo[key] = self.lit(atoms[expr_key(core)], positive)
                continue
            ops = _operands(e, neg, free)
            stack.append((e, neg, ops))
            stack.extend((c, n, None) for c, n in reversed(ops) if (id(c), n) not in memo)
        return memo[id(expr), False]

    def _combine(self, e: Expr, neg: bool, parts: list[NodeId]) -> NodeId:
        """The node of ``e`` (under ``neg``) from the nodes of its operands."""
        match e:
            case Not():
                return parts[0]
            case And() | Or() | Implies():
                return self.disj(*parts) if _kind(e, neg) == OR else self.conj(*parts)
            case Next():
                return self.next(not neg, parts[0])
            case Eventually():
                lo, hi = _window(e)
                return self.gl(False, lo, hi, parts[0]) if neg else self.ev(True, lo, hi, parts[0])
            case Always():
                lo, hi = _window(e)
                if hi is None:  # unbounded G is weak: its negation is the strong F
                    return (
                        self.ev(True, lo, hi, parts[0]) if neg else self.gl(False, lo, hi, parts[0])
                    )
                return self.ev(False, lo, hi, parts[0]) if neg else self.gl(True, lo, hi, parts[0])
            case Until():
                lo, hi = _window(e)
                return self.unt(not neg, lo, hi, parts[0], parts[1])
        raise TypeError(f"unexpected node {type(e).__name__}")

    # -- implication ------------------------------------------------------------------------
    def implies(self, a: NodeId, b: NodeId) -> bool:
        """A sound (incomplete) test of ``a => b`` at every position of every trace.

        Decides equal ids, constants, and the same operator on the same body(ies) whose
        windows nest: ``F[a,b] => F[a',b']`` when ``[a,b]`` lies in ``[a',b']``, ``G`` and
        ``R`` the other way round, strong => weak; and, along short chains, ``z => F[0,b] z``,
        ``z => φ U[0,b] z``, ``G[0,b] z => z`` and ``φ R[0,b] z => z``.  Iterative; memoised.
        """
        if a in (b, FALSE) or b == TRUE:
            return True
        key = (a, b)
        got = self._implies.get(key)
        if got is None:
            weaker = self._chain(b, (EV, UNT), 5)  # b, then what b is implied by
            stronger = self._chain(a, (GL, UNT), 5)  # a, then what a implies
            nodes = self.nodes
            got = any(
                x == y or self._implies_kernel(nodes[x], nodes[y]) for x in stronger for y in weaker
            )
            self._implies[key] = got
        return got

    def _chain(self, node: NodeId, kinds: tuple[int, int], limit: int) -> list[NodeId]:
        """``node`` and up to ``limit`` bodies below a lo = 0 window: for ``F``/``U``
        (strong) each body implies its parent; for ``G``/``R`` (weak for R) the parent
        implies its body."""
        out = [node]
        first, second = kinds
        for _ in range(limit):
            kind, strong, lo, _, left, right, _ = self.nodes[out[-1]]
            if lo != 0:
                break
            if kind == first:
                out.append(left)
            elif kind == second and strong == (first == EV):
                out.append(right)
            else:
                break
        return out

    @staticmethod
    def _implies_kernel(x: Node, y: Node) -> bool:
        kind = x[0]
        if kind != y[0] or x[4] != y[4] or x[5] != y[5] or kind not in (NEXT, EV, GL, UNT):
            return False
        xs, ys = x[1], y[1]
        if kind == NEXT:
            return xs or not ys
        inf = float("inf")
        xlo, xhi = x[2], inf if x[3] is None else x[3]
        ylo, yhi = y[2], inf if y[3] is None else y[3]
        if kind == EV or (kind == UNT and xs and ys):  # existential: windows grow
            return (xs or not ys) and ylo <= xlo and xhi <= yhi
        if kind == GL or (kind == UNT and not xs and not ys):  # universal: windows shrink
            return (xs or not ys) and xlo <= ylo and yhi <= xhi
        return False
