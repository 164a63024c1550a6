"""The atoms of a formula and its letters: the satisfiable minterms of the atoms' regions.

An *atom* is a maximal temporal-free subformula, without its leading negations (``!A``
and ``A`` are one atom) and deduplicated structurally (spans are ignored by ``==``);
constants are not atoms.  A *letter* is a non-empty cell of the partition of the domain
by all atoms, found with the exact region algebra by splitting ``[full]`` by each atom in
turn (``cell & atom``, ``cell - atom``, empty cells dropped).  Regions that cannot
overlap therefore create no impossible letters: for disjoint A and B there are three
letters (A, B, neither), not four.

>>> from sadsl.ir import Eventually, Not, Or, RegionRef
>>> from sadsl.regions import Space, atom
>>> space = Space.of([("x", "int", 0, 3)])
>>> env = {"A": atom(space, "x", "==", 0), "B": atom(space, "x", "==", 3)}
>>> alpha = make_alphabet(Or(Eventually(RegionRef("A")), Not(RegionRef("B"))), space, env)
>>> [a.name for a in alpha.atoms], alpha.letters
(['A', 'B'], (1, 2, 0))
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ..ir import Always, And, BoolConst, Eventually, Expr, Implies, Next, Not, Or, Until
from ..regions import Region, Space, region_of
from .formula import expr_key, strip_not, temporal_free_ids

__all__ = ["MAX_LETTERS", "Alphabet", "AlphabetTooLarge", "formula_atoms", "make_alphabet"]

MAX_LETTERS = 256  # satisfiable minterms; progression costs (residuals x letters)


class AlphabetTooLarge(ValueError):
    """The atoms' satisfiable minterms exceed MAX_LETTERS (2^atoms in the worst case)."""

    def __init__(self, atoms: int, letters: int) -> None:
        super().__init__(f"{atoms} atoms")
        self.atoms = atoms
        self.letters = letters


@dataclass(frozen=True, slots=True)
class Alphabet:
    """``letters[k]`` is a bitmask over ``atoms`` (bit i: atom i holds) of cell ``cells[k]``."""

    atoms: tuple[Expr, ...]
    letters: tuple[int, ...]
    cells: tuple[Region, ...]


def formula_atoms(expr: Expr) -> tuple[Expr, ...]:
    """The atoms of ``expr`` in order of first occurrence (pre-order, left to right)."""
    free = temporal_free_ids(expr)
    out: dict[str, Expr] = {}  # by expr_key: structurally equal atoms are one
    stack = [expr]
    while stack:
        e = stack.pop()
        if id(e) in free:  # a maximal temporal-free subformula: do not look inside
            core, _ = strip_not(e)
            if not isinstance(core, BoolConst):
                out.setdefault(expr_key(core), core)
            continue
        match e:
            case Not(arg) | Next(arg) | Eventually(arg) | Always(arg):
                stack.append(arg)
            case And(l, r) | Or(l, r) | Implies(l, r) | Until(l, r):
                stack.extend((r, l))
            case _:
                pass
    return tuple(out.values())


def make_alphabet(
    expr: Expr, space: Space, env: Mapping[str, Region], max_letters: int = MAX_LETTERS
) -> Alphabet:
    """The atoms of ``expr`` and the non-empty minterms of their regions.

    Raises :class:`AlphabetTooLarge` as soon as there are more than ``max_letters``.
    """
    atoms = formula_atoms(expr)
    cells: list[tuple[int, Region]] = [(0, space.full())] if not space.full().empty else []
    for i, a in enumerate(atoms):
        r = region_of(a, space, env)
        nxt: list[tuple[int, Region]] = []
        for mask, cell in cells:
            inside, outside = cell & r, cell - r
            if not inside.empty:
                nxt.append((mask | (1 << i), inside))
            if not outside.empty:
                nxt.append((mask, outside))
        cells = nxt
        if len(cells) > max_letters:
            raise AlphabetTooLarge(len(atoms), len(cells))
    return Alphabet(atoms, tuple(m for m, _ in cells), tuple(c for _, c in cells))
