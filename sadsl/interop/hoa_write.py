"""A checked symbolic automaton -> HOA v1 text: a deterministic, complete Büchi automaton.

The atomic propositions and the possible letters are those of :mod:`sadsl.interop.hoa_atoms`.
Each state's successor on every possible letter is computed at a point having that letter;
the edges to one target get a label that is a small sum of cubes over the propositions
(:func:`sadsl.logic.guards.cover`).  Letters that no point of the domain has are don't-cares:
they may simplify a label but never change the language on possible letters.  With at most
``EXACT_APS`` propositions every impossible letter is also given to exactly one edge, so the
labels are deterministic and complete over *all* valuations, as Spot checks them, and the
header says so.  Acceptance is Büchi on the accepting sink: exact, since acceptance is
terminal.  The header records the variables and regions (``sadsl-vars:`` name, kind, lower
and upper bound for each; ``sadsl-regions:`` name and predicate for each; other tools ignore
lower-case headers) so that the file describes itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from ..errors import CompileError, Diagnostic
from ..ir import Expr, RegionRef, iter_subexprs
from ..logic.guards import Cube, cover
from ..regions import region_of
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_expr, format_number
from .hoa_atoms import ExportTooLarge, ap_name, atom_exprs, letters

__all__ = ["EXACT_APS", "hoa_string", "write_hoa"]

EXACT_APS = 12  # up to 2^12 valuations are enumerated to make the labels a partition


def hoa_string(text: str) -> str:
    """A HOA double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _cube_text(cube: Cube, n: int) -> str:
    care, value = cube
    lits = [("" if value >> i & 1 else "!") + str(i) for i in range(n) if care >> i & 1]
    return "&".join(lits) if lits else "t"


def _covered(cube: Cube, m: int) -> bool:
    return m & cube[0] == cube[1]


def state_labels(
    targets: dict[int, list[int]], possible: Sequence[int], n: int
) -> list[tuple[int, list[Cube]]]:
    """A label (cubes) per target; a partition of all 2^n valuations when n <= EXACT_APS."""
    order = sorted(targets)
    if len(order) == 1:
        return [(order[0], [(0, 0)])]
    if n > EXACT_APS:
        out = []
        for t in order:
            off = [m for u in order if u != t for m in targets[u]]
            out.append((t, cover(n, targets[t], off)))
        return out
    impossible = set(range(1 << n)) - set(possible)
    last = max(order, key=lambda t: (len(targets[t]), -t))
    claimed: set[int] = set()
    labels: dict[int, list[Cube]] = {}
    for t in order:
        if t == last:
            continue
        off = [m for u in order if u != t for m in targets[u]] + sorted(claimed)
        cubes = cover(n, targets[t], off)
        labels[t] = cubes
        claimed |= {m for m in impossible if any(_covered(c, m) for c in cubes)}
    others = {m for u in order if u != last for m in targets[u]} | claimed
    rest = [m for m in range(1 << n) if m not in others]
    labels[last] = cover(n, rest, sorted(others))
    return [(t, labels[t]) for t in order]


def write_hoa(
    auto: SymbolicAutomaton, name: str | None = None, version: str = "", *, plain: bool = False
) -> str:
    """The HOA text of ``auto`` (one accepting sink), see the module docstring; ``plain``
    leaves out the ``sadsl-`` headers (for parsers that reject unknown headers)."""
    space = auto.space
    exprs, _ = atom_exprs([e.guard for e in auto.edges], auto.region_exprs)
    regions = [region_of(e, space, auto.regions) for e in exprs]
    try:
        lets = letters(regions, space)
    except ExportTooLarge as err:
        raise CompileError(
            [
                Diagnostic(
                    "error",
                    "H112",
                    f"cannot export {name or 'the automaton'} to HOA: {err}",
                    None,
                    "name the predicates as regions and use the regions in the guards: the "
                    "export then has one atomic proposition per region",
                )
            ]
        ) from None
    n = len(exprs)
    possible = [m for m, _ in lets]
    acc = sorted(auto.accepting)
    props = ["trans-labels", "explicit-labels", "state-acc"]
    if n <= EXACT_APS:
        props += ["deterministic", "complete"]
    props.append("terminal")
    lines = ["HOA: v1"]
    if name is not None:
        lines.append(f"name: {hoa_string(name)}")
    lines.append("tool: " + hoa_string("sadsl") + (f" {hoa_string(version)}" if version else ""))
    lines += [
        f"States: {auto.n_locations}",
        f"Start: {auto.initial}",
        f"AP: {n}" + "".join(" " + hoa_string(ap_name(e)) for e in exprs),
        "acc-name: Buchi",
        "Acceptance: 1 Inf(0)",
        "properties: " + " ".join(props),
    ]
    if space.variables and not plain:
        vars_ = [
            (v.name, v.kind, format_number(Fraction(v.lo)), format_number(Fraction(v.hi)))
            for v in space.variables
        ]
        lines.append("sadsl-vars: " + " ".join(hoa_string(x) for v in vars_ for x in v))
    needed = _needed_regions(auto, exprs)
    if needed and not plain:
        lines.append(
            "sadsl-regions: "
            + " ".join(f"{hoa_string(r)} {hoa_string(format_expr(e))}" for r, e in needed)
        )
    lines.append("--BODY--")
    for q, qname in enumerate(auto.locations):
        mark = " {0}" if q in acc else ""
        lines.append(f"State: {q} {hoa_string(qname)}{mark}")
        targets: dict[int, list[int]] = {}
        for mask, pt in lets:
            targets.setdefault(auto.step(q, pt), []).append(mask)
        for t, cubes in state_labels(targets, possible, n):
            lines.append(f"[{' | '.join(_cube_text(c, n) for c in cubes)}] {t}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


def _needed_regions(auto: SymbolicAutomaton, exprs: Sequence[Expr]) -> list[tuple[str, Expr]]:
    """The regions the propositions use, with the regions those use, in declaration order."""
    need: set[str] = set()
    stack = [e.name for e in exprs if isinstance(e, RegionRef)]
    while stack:
        r = stack.pop()
        if r in need or r not in auto.region_exprs:
            continue
        need.add(r)
        stack.extend(
            e.name for e in iter_subexprs(auto.region_exprs[r]) if isinstance(e, RegionRef)
        )
    return [(r, e) for r, e in auto.region_exprs.items() if r in need]
