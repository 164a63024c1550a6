"""Small Boolean guards over the atoms for a set of letters (two-level minimisation).

An edge of the minimal automaton is taken on a set of letters (the *on-set*); the other
letters of the alphabet are the *off-set*, and every minterm of the atoms that is not a
letter is impossible -- a don't-care.  A *cube* (a conjunction of atom literals, given as
``(care, value)`` bitmasks) is a valid implicant iff it contains no off-letter; as every
point of the domain lies in exactly one letter, any set of valid cubes that covers the
on-set denotes exactly the union of the on-letters' cells.

For few atoms, all prime implicants are enumerated (Quine--McCluskey with don't-cares,
done directly: a cube is prime when dropping any literal makes it hit the off-set) and the
cover is chosen exactly (essential primes, then the cheapest subset of the rest, by number
of cubes and then of literals) when that is small, greedily otherwise.  For many atoms,
each uncovered on-letter is grown into a prime greedily, atom by atom.  A negated
comparison is written as its complement (``x < 2`` for ``!(x >= 2)``, exact for int and
real variables alike, SEMANTICS.md D1.3); other atoms are negated with ``!``.

>>> from sadsl.ir import RegionRef
>>> from sadsl.syntax.printer import format_expr
>>> atoms = (RegionRef("A"), RegionRef("B"))
>>> make = guard_maker(atoms, (0b01, 0b10, 0b00))  # A and B are disjoint: no 0b11
>>> [format_expr(make(on)) for on in ({0}, {2}, {0, 2}, {0, 1, 2})]
['A', '!A & !B', '!B', 'true']
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Collection, Sequence

from ..ir import And, BoolConst, Expr, Or, negated

__all__ = ["Cube", "cover", "guard_maker"]

Cube = tuple[int, int]  # (care mask, value mask)
_EXHAUSTIVE = 200_000  # work bound (2^atoms * on * off) for enumerating all primes
_EXACT_COVER = 14  # at most this many non-essential primes: choose the cover exactly


def _valid(care: int, value: int, off: Sequence[int]) -> bool:
    return all(o & care != value for o in off)


def _literals(care: int) -> int:
    return care.bit_count()


def _primes(n_atoms: int, on: Sequence[int], off: Sequence[int]) -> list[Cube]:
    full = (1 << n_atoms) - 1
    valid: set[Cube] = set()
    for m in on:
        for care in range(full + 1):
            if _valid(care, m & care, off):
                valid.add((care, m & care))
    primes = []
    for care, value in valid:
        bits = [1 << i for i in range(n_atoms) if care >> i & 1]
        if all((care & ~b, value & ~b) not in valid for b in bits):
            primes.append((care, value))
    return primes


def _grow(n_atoms: int, m: int, off: Sequence[int]) -> Cube:
    care = (1 << n_atoms) - 1
    for i in range(n_atoms):
        c = care & ~(1 << i)
        if _valid(c, m & c, off):
            care = c
    return care, m & care


def _covers(cube: Cube, m: int) -> bool:
    return m & cube[0] == cube[1]


def _cost(cubes: Collection[Cube]) -> tuple[int, int]:
    return len(cubes), sum(_literals(c) for c, _ in cubes)


def cover(n_atoms: int, on: Sequence[int], off: Sequence[int]) -> list[Cube]:
    """Valid cubes whose union contains every on-letter, few and small."""
    if 2**n_atoms * len(on) * max(len(off), 1) > _EXHAUSTIVE:
        chosen: list[Cube] = []
        for m in on:
            if not any(_covers(c, m) for c in chosen):
                chosen.append(_grow(n_atoms, m, off))
        return sorted(chosen)
    primes = sorted(_primes(n_atoms, on, off), key=lambda c: (_literals(c[0]), c))
    by_letter = {m: [p for p in primes if _covers(p, m)] for m in on}
    chosen_set = {ps[0] for ps in by_letter.values() if len(ps) == 1}  # essential primes
    left = [m for m in on if not any(_covers(c, m) for c in chosen_set)]
    rest = [p for p in primes if p not in chosen_set and any(_covers(p, m) for m in left)]
    if left and len(rest) <= _EXACT_COVER:
        best: tuple[Cube, ...] | None = None
        for size in range(1, len(rest) + 1):
            for combo in itertools.combinations(rest, size):
                if all(any(_covers(c, m) for c in combo) for m in left) and (
                    best is None or _cost(combo) < _cost(best)
                ):
                    best = combo
            if best is not None:
                break
        assert best is not None
        chosen_set.update(best)
    elif left:
        while left:
            p = max(rest, key=lambda c: (sum(_covers(c, m) for m in left), -_literals(c[0])))
            chosen_set.add(p)
            left = [m for m in left if not _covers(p, m)]
    return sorted(chosen_set)


def _cube_expr(cube: Cube, atoms: Sequence[Expr]) -> Expr:
    care, value = cube
    out: Expr | None = None
    for i, a in enumerate(atoms):
        if care >> i & 1:
            lit = a if value >> i & 1 else negated(a)
            out = lit if out is None else And(out, lit)
    return BoolConst(True) if out is None else out


def guard_maker(atoms: Sequence[Expr], letters: Sequence[int]) -> Callable[[Collection[int]], Expr]:
    """A memoised function: a set of letter indices -> its guard expression."""
    memo: dict[frozenset[int], Expr] = {}
    n_atoms = len(atoms)

    def make(on_indices: Collection[int]) -> Expr:
        key = frozenset(on_indices)
        got = memo.get(key)
        if got is not None:
            return got
        if len(key) == len(letters):
            got = BoolConst(True)
        else:
            on = [letters[k] for k in sorted(key)]
            off = [m for k, m in enumerate(letters) if k not in key]
            out: Expr | None = None
            for cube in cover(n_atoms, on, off):
                e = _cube_expr(cube, atoms)
                out = e if out is None else Or(out, e)
            got = BoolConst(False) if out is None else out
        memo[key] = got
        return got

    return make
