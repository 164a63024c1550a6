"""Residual obligations on the rest of a trace: canonical DNFs over Now/WNow literals.

After reading a prefix ``w`` of a trace, what is left of the formula is a *residual*: a
property of the continuation ``u`` (possibly empty) such that ``w u`` satisfies the
formula iff ``u`` satisfies the residual.  Residuals are positive Boolean combinations of
two kinds of *literal* over the NNF nodes of :mod:`sadsl.logic.formula`:

* ``Now(φ)``: the continuation is non-empty and φ holds at its first position;
* ``WNow(φ)``: the continuation is empty, or φ holds at its first position.

A residual is kept as a DNF: a sorted tuple of *terms*, each a sorted tuple of literal ids;
``()`` is false and ``((),)`` is true.  Two rules make the form canonical enough for the
exploration to stay finite and small:

* inside a term, a literal implied by another one is dropped (``Now(F[0,3]p) & Now(F[0,5]p)``
  keeps ``F[0,3]``; ``Now(G[0,5]p) & Now(G[0,2]p)`` keeps ``G[0,5]``; ``Now(x)`` absorbs
  ``WNow(x)`` and ``Now(true)``; ``WNow(false)``, "the trace has ended", contradicts every
  ``Now``);
* a term that implies another term is dropped (absorption, which also merges
  ``Now(F[0,j]ψ) | Now(F[0,k]ψ)`` into the larger window).

Every literal has a value on the empty continuation, ``emp`` (false for Now, true for
WNow), and a progression by a letter, ``step(φ, ℓ)``: φ evaluated at a position carrying
the letter ℓ, which yields a new residual (the recurrences are in :meth:`Residuals.step`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TypeAlias

from ..ir import Expr
from .formula import AND, EV, FALSE, GL, LIT, NEXT, OR, TRUE, UNT, NodeId, Table, expr_key

__all__ = ["DNF", "D_FALSE", "D_TRUE", "LitId", "ResidualTooLarge", "Residuals", "Term"]

LitId: TypeAlias = int
Term: TypeAlias = tuple[LitId, ...]
DNF: TypeAlias = tuple[Term, ...]
D_TRUE: DNF = ((),)
D_FALSE: DNF = ()


class ResidualTooLarge(Exception):
    """One residual needs more than ``max_terms`` alternatives."""


class Residuals:
    """Literals, DNF algebra and progression for one formula over a fixed alphabet.

    ``letters`` are bitmasks over the atoms (bit i set: atom i holds).  All results are
    memoised by id, so progressing many residuals that share obligations is cheap.
    """

    def __init__(
        self,
        expr: Expr,
        atoms: Sequence[Expr],
        letters: Sequence[int] | None = None,
        max_terms: int = 20_000,
    ) -> None:
        self.table = Table()
        self.letters = None if letters is None else tuple(letters)
        self._possible: dict[tuple[int, int], bool] = {}
        self._via_body: dict[tuple[Term, LitId], bool] = {}
        self._term_implies_memo: dict[tuple[Term, Term], bool] = {}
        self.root = self.table.from_expr(expr, {expr_key(a): i for i, a in enumerate(atoms)})
        self.max_terms = max_terms
        self.lits: list[tuple[bool, NodeId]] = []  # (strong, node)
        self._lit_ids: dict[tuple[bool, NodeId], LitId] = {}
        self._now: dict[tuple[bool, NodeId], DNF] = {}
        self._step: dict[tuple[NodeId, int], DNF] = {}
        self._term_step: dict[tuple[Term, int], DNF] = {}
        self._lit_implies: dict[tuple[LitId, LitId], bool] = {}
        self.nonempty = self._lit(True, TRUE)  # Now(true): the trace goes on
        self.ended = self._lit(False, FALSE)  # WNow(false): the trace has ended

    def initial(self) -> DNF:
        """``WNow(φ)``: the empty prefix is accepted iff every non-empty trace satisfies φ."""
        return self.now(False, self.root)

    # -- literals ---------------------------------------------------------------------------
    def _lit(self, strong: bool, node: NodeId) -> LitId:
        key = (strong, node)
        got = self._lit_ids.get(key)
        if got is None:
            got = self._lit_ids[key] = len(self.lits)
            self.lits.append(key)
        return got

    def lit_implies(self, a: LitId, b: LitId) -> bool:
        if a == b:
            return True
        key = (a, b)
        got = self._lit_implies.get(key)
        if got is None:
            (sa, na), (sb, nb) = self.lits[a], self.lits[b]
            if b == self.nonempty:
                got = sa
            elif a == self.ended:
                got = not sb
            else:
                got = (sa or not sb) and self.table.implies(na, nb)
            self._lit_implies[key] = got
        return got

    def now(self, strong: bool, node: NodeId) -> DNF:
        """``Now(node)`` (strong) or ``WNow(node)`` as a DNF, pushed through ``&`` and ``|``."""
        key = (strong, node)
        got = self._now.get(key)
        if got is not None:
            return got
        kind, _, _, _, _, _, children = self.table.nodes[node]
        if node == TRUE:
            got = ((self.nonempty,),) if strong else D_TRUE
        elif node == FALSE:
            got = D_FALSE if strong else ((self.ended,),)
        elif kind == AND:
            got = self.conj([self.now(strong, c) for c in children])
        elif kind == OR:
            got = self.disj([self.now(strong, c) for c in children])
        else:
            got = ((self._lit(strong, node),),)
        self._now[key] = got
        return got

    def emp(self, dnf: DNF) -> bool:
        """Whether the empty continuation satisfies the residual."""
        lits = self.lits
        return any(all(not lits[x][0] for x in term) for term in dnf)

    # -- DNF algebra --------------------------------------------------------------------------
    def _simplify_term(self, lits: Iterable[LitId]) -> Term | None:
        """A conjunction without implied literals; None when it is contradictory."""
        uniq = sorted(set(lits))
        if len(uniq) <= 1:
            return tuple(uniq)
        if self.ended in uniq and any(self.lits[x][0] for x in uniq):
            return None
        if not self._possible_now(uniq):
            return None
        kept: list[LitId] = []
        implies = self.lit_implies
        for x in uniq:
            if any(implies(k, x) for k in kept):
                continue
            kept = [k for k in kept if not implies(x, k)]
            kept.append(x)
        return tuple(sorted(kept))

    def _possible_now(self, lits: Sequence[LitId]) -> bool:
        """Whether some letter satisfies every atom literal required by ``Now(p)`` literals
        (so ``Now(A) & Now(B)`` is false when the regions A and B are disjoint)."""
        if self.letters is None:
            return True
        care = value = 0
        nodes = self.table.nodes
        for x in lits:
            strong, node = self.lits[x]
            kind, positive, _, _, atom, _, _ = nodes[node]
            if strong and kind == LIT:
                care |= 1 << atom
                value |= (1 << atom) if positive else 0
        if care & (care - 1) == 0:  # at most one atom literal: it is satisfiable
            return True
        key = (care, value)
        got = self._possible.get(key)
        if got is None:
            got = self._possible[key] = any(m & care == value for m in self.letters)
        return got

    def _term_implies(self, t: Term, u: Term) -> bool:
        """``t => u``: every literal of ``u`` is implied by one of ``t``, or (for
        ``N(F[0,b] z)`` and ``N(φ U[0,b] z)``) ``t`` implies the residual ``N(z)``."""
        key = (t, u)
        got = self._term_implies_memo.get(key)
        if got is None:
            implies = self.lit_implies
            got = all(
                y in t or any(implies(x, y) for x in t) or self._term_implies_via_body(t, y)
                for y in u
            )
            self._term_implies_memo[key] = got
        return got

    def _term_implies_via_body(self, t: Term, y: LitId) -> bool:
        key = (t, y)
        got = self._via_body.get(key)
        if got is None:
            self._via_body[key] = False  # no cycles: a body is smaller than its parent
            strong, node = self.lits[y]
            kind, node_strong, lo, _, left, right, _ = self.table.nodes[node]
            body = left if kind == EV else right if kind == UNT and node_strong else None
            got = (
                lo == 0
                and body is not None
                and any(self._term_implies(t, v) for v in self.now(strong, body))
            )
            self._via_body[key] = got
        return got

    def _absorb(self, terms: Iterable[Term]) -> DNF:
        uniq = sorted(set(terms), key=lambda t: (len(t), t))
        if len(uniq) > self.max_terms:
            raise ResidualTooLarge(len(uniq))
        if uniq and uniq[0] == ():
            return D_TRUE
        if len(uniq) <= 1:
            return tuple(uniq)
        kept: list[Term] = []
        for t in uniq:
            if any(self._term_implies(t, k) for k in kept):
                continue
            kept = [k for k in kept if not self._term_implies(k, t)]
            kept.append(t)
        return tuple(sorted(kept))

    def disj(self, dnfs: Iterable[DNF]) -> DNF:
        terms: list[Term] = []
        for d in dnfs:
            if d == D_TRUE:
                return D_TRUE
            terms.extend(d)
        return self._absorb(terms)

    def conj(self, dnfs: Iterable[DNF]) -> DNF:
        acc = D_TRUE
        for d in sorted(dnfs, key=len):
            if not d:
                return D_FALSE
            if d == D_TRUE:
                continue
            if acc == D_TRUE:
                acc = d
                continue
            out: list[Term] = []
            for t in acc:
                for u in d:
                    s = self._simplify_term((*t, *u))
                    if s is not None:
                        out.append(s)
            if len(out) > self.max_terms:
                raise ResidualTooLarge(len(out))
            acc = self._absorb(out)
            if not acc:
                return D_FALSE
        return acc

    # -- progression --------------------------------------------------------------------------
    def step(self, node: NodeId, letter: int) -> DNF:
        """The residual of ``node`` evaluated at a position that carries ``letter``.

        With ``N`` = Now for strong operators and WNow for weak ones::

            step(X φ)      = N(φ)
            step(F[a,b] φ) = N(F[a-1,b-1] φ)                       if a > 0
                           = step(φ) | N(F[0,b-1] φ)
            step(G[a,b] φ) = N(G[a-1,b-1] φ)                       if a > 0
                           = step(φ) & N(G[0,b-1] φ)
            step(φ U[a,b] ψ) = step(φ) & N(φ U[a-1,b-1] ψ)          if a > 0
                           = step(ψ) | step(φ) & N(φ U[0,b-1] ψ)
            step(φ R[a,b] ψ) = step(φ) | N(φ R[a-1,b-1] ψ)          if a > 0
                           = step(ψ) & (step(φ) | N(φ R[0,b-1] ψ))

        and an unbounded operator keeps itself (``step(F φ) = step(φ) | Now(F φ)``,
        ``step(G~ φ) = step(φ) & WNow(G~ φ)``).  No node has a ``[0,0]`` window (it is
        folded into its body), so ``b > 0`` here.  Recursion depth = formula depth.
        """
        key = (node, letter)
        got = self._step.get(key)
        if got is None:
            got = self._step[key] = self._step_kernel(node, letter)
        return got

    def _step_kernel(self, node: NodeId, letter: int) -> DNF:
        table = self.table
        kind, strong, lo, hi, left, right, children = table.nodes[node]
        if node == TRUE:
            return D_TRUE
        if node == FALSE:
            return D_FALSE
        if kind == LIT:
            holds = bool((letter >> left) & 1)
            return D_TRUE if holds == strong else D_FALSE
        if kind == AND:
            return self.conj([self.step(c, letter) for c in children])
        if kind == OR:
            return self.disj([self.step(c, letter) for c in children])
        if kind == NEXT:
            return self.now(strong, left)
        if lo > 0:
            later = self.now(strong, table.shifted(node, lo - 1, None if hi is None else hi - 1))
        elif hi is None:
            later = self.now(strong, node)
        else:  # hi > 0: the constructors fold [0,0] windows (F[0,0] φ = G[0,0] φ = φ)
            later = self.now(strong, table.shifted(node, 0, hi - 1))
        if kind == EV:
            return later if lo > 0 else self.disj([self.step(left, letter), later])
        if kind == GL:
            return later if lo > 0 else self.conj([self.step(left, letter), later])
        assert kind == UNT
        here = self.step(left, letter)
        if strong and lo > 0:
            return self.conj([here, later])
        if strong:
            return self.disj([self.step(right, letter), self.conj([here, later])])
        if lo > 0:
            return self.disj([here, later])
        return self.conj([self.step(right, letter), self.disj([here, later])])

    def progress(self, dnf: DNF, letter: int) -> DNF:
        """The residual after reading one more letter: each literal ``N(φ)`` -> ``step(φ)``."""
        parts: list[DNF] = []
        for term in dnf:
            key = (term, letter)
            got = self._term_step.get(key)
            if got is None:
                lits = self.lits
                got = self.conj([self.step(lits[x][1], letter) for x in term])
                self._term_step[key] = got
            if got == D_TRUE:
                return D_TRUE
            parts.append(got)
        return self.disj(parts)
