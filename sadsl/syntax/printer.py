"""IR expressions, names and numbers -> canonical ``.sa`` text (statements: ``formatter``)."""

from __future__ import annotations

import re
from fractions import Fraction

from ..ir import (
    Always,
    And,
    BoolConst,
    Bounds,
    Compare,
    Else,
    Eventually,
    Expr,
    Guard,
    Implies,
    Next,
    Not,
    Or,
    RegionRef,
    Until,
    negated,
)

__all__ = [
    "RESERVED",
    "format_expr",
    "format_guard",
    "format_name",
    "format_negation",
    "format_number",
]

RESERVED = frozenset(
    {
        "spec",
        "var",
        "region",
        "automaton",
        "formula",
        "initial",
        "accepting",
        "locations",
        "on",
        "else",
        "true",
        "false",
        "int",
        "real",
        "X",
        "F",
        "G",
        "U",
    }
)
_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")

# Binding strength, loosest first; children that bind looser than required get parentheses.
_IMPLIES, _OR, _AND, _UNTIL, _UNARY, _ATOM = range(1, 7)


def format_name(name: str) -> str:
    """A name as written in a spec: plain if it is an identifier, quoted otherwise."""
    if _PLAIN.match(name) and name not in RESERVED:
        return name
    escaped = name.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def format_number(value: Fraction) -> str:
    """Exact decimal text of ``value`` (its denominator must be of the form 2^a 5^b)."""
    if value.denominator == 1:
        return str(value.numerator)
    den = value.denominator
    twos = fives = 0
    while den % 2 == 0:
        den //= 2
        twos += 1
    while den % 5 == 0:
        den //= 5
        fives += 1
    if den != 1:
        raise ValueError(f"{value} has no finite decimal expansion")
    digits = max(twos, fives)
    scaled = abs(value) * 10**digits
    assert scaled.denominator == 1
    text = str(scaled.numerator).rjust(digits + 1, "0")
    sign = "-" if value < 0 else ""
    return f"{sign}{text[:-digits]}.{text[-digits:]}"


def _bounds(b: Bounds | None) -> str:
    return "" if b is None else f"[{format_number(b.lo)},{format_number(b.hi)}]"


def _prec(e: Expr) -> int:
    match e:
        case Implies():
            return _IMPLIES
        case Or():
            return _OR
        case And():
            return _AND
        case Until():
            return _UNTIL
        case Not() | Next() | Eventually() | Always():
            return _UNARY
        case _:
            return _ATOM


def format_expr(expr: Expr) -> str:
    """Print an expression with the fewest parentheses that preserve its tree."""
    # Iterative to stay safe on long chains: a work stack of pending strings and nodes.
    out: list[str] = []
    work: list[tuple[Expr, int] | str] = [(expr, 0)]
    while work:
        item = work.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        node, need = item
        wrap = _prec(node) < need
        seq: list[tuple[Expr, int] | str] = []
        match node:
            case BoolConst(value):
                seq = ["true" if value else "false"]
            case RegionRef(name):
                seq = [format_name(name)]
            case Compare(var, op, value, var_first):
                if var_first:
                    seq = [f"{format_name(var)} {op} {format_number(value)}"]
                else:
                    seq = [f"{format_number(value)} {op} {format_name(var)}"]
            case Not(arg):
                seq = ["!", (arg, _UNARY)]
            case Next(arg):
                seq = ["X ", (arg, _UNARY)]
            case Eventually(arg, bounds):
                seq = [f"F{_bounds(bounds)} ", (arg, _UNARY)]
            case Always(arg, bounds):
                seq = [f"G{_bounds(bounds)} ", (arg, _UNARY)]
            case Until(left, right, bounds):
                seq = [(left, _UNARY), f" U{_bounds(bounds)} ", (right, _UNTIL)]
            case And(left, right):
                seq = [(left, _AND), " & ", (right, _UNTIL)]
            case Or(left, right):
                seq = [(left, _OR), " | ", (right, _AND)]
            case Implies(left, right):
                seq = [(left, _OR), " -> ", (right, _IMPLIES)]
        if wrap:
            seq = ["(", *seq, ")"]
        work.extend(reversed(seq))
    return "".join(out)


def format_negation(expr: Expr) -> str:
    """A readable negation: a comparison's complement (``x > 3`` for ``!(x <= 3)``)."""
    return format_expr(expr.arg if isinstance(expr, Not) else negated(expr))


def format_guard(guard: Guard) -> str:
    return "else" if isinstance(guard, Else) else format_expr(guard)
