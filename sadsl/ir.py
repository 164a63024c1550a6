"""The intermediate representation: frozen dataclasses for specs, predicates and formulas.

Every node carries an optional source ``span`` that is ignored by ``==`` so that
``parse(format_spec(spec)) == spec``.  Numbers are exact (:class:`fractions.Fraction`).
Behaviour lives in functions elsewhere (``regions``, ``checks``, ``logic``), not here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal, TypeAlias

from .errors import Span
from .support.display import show

__all__ = [
    "CMP_OPS",
    "Always",
    "And",
    "Automaton",
    "AutomatonImport",
    "Binding",
    "BoolConst",
    "Bounds",
    "CmpOp",
    "Compare",
    "Edge",
    "Else",
    "Eventually",
    "Expr",
    "Formula",
    "Guard",
    "Implies",
    "LocName",
    "Next",
    "Not",
    "Or",
    "Region",
    "RegionRef",
    "Spec",
    "Until",
    "VarKind",
    "Variable",
    "is_temporal",
    "iter_subexprs",
    "negated",
    "var_op",
]

LocName: TypeAlias = str
VarKind = Literal["int", "real"]
CmpOp = Literal["<", "<=", ">", ">=", "==", "!="]
CMP_OPS: tuple[CmpOp, ...] = ("<", "<=", ">", ">=", "==", "!=")


def _span() -> Span | None:
    return field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class BoolConst:
    """``true`` or ``false``."""

    value: bool
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Compare:
    """``var op value`` (or ``value op var`` when ``var_first`` is False, as written)."""

    var: str
    op: CmpOp
    value: Fraction
    var_first: bool = True
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class RegionRef:
    """A use of a named region."""

    name: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Not:
    arg: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class And:
    left: Expr
    right: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Or:
    left: Expr
    right: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Implies:
    left: Expr
    right: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Bounds:
    """A step interval ``[lo, hi]`` of a temporal operator (checked to be integers)."""

    lo: Fraction
    hi: Fraction
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Next:
    """``X arg``: arg holds at the next position (which must exist)."""

    arg: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Eventually:
    """``F[a,b] arg`` (``bounds`` None: unbounded)."""

    arg: Expr
    bounds: Bounds | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Always:
    """``G[a,b] arg`` (``bounds`` None: unbounded)."""

    arg: Expr
    bounds: Bounds | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Until:
    """``left U[a,b] right`` (``bounds`` None: unbounded)."""

    left: Expr
    right: Expr
    bounds: Bounds | None = None
    span: Span | None = _span()


Expr: TypeAlias = (
    BoolConst | Compare | RegionRef | Not | And | Or | Implies | Next | Eventually | Always | Until
)


@dataclass(frozen=True, slots=True)
class Else:
    """The guard ``else``: no other guard of the edge's source location holds."""

    span: Span | None = _span()


Guard: TypeAlias = Expr | Else


@dataclass(frozen=True, slots=True)
class Variable:
    """``var name : kind [lo, hi]`` -- a bounded state variable."""

    name: str
    kind: VarKind
    lo: Fraction
    hi: Fraction
    span: Span | None = _span()
    domain_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Region:
    """``region name = expr`` -- a named predicate."""

    name: str
    expr: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Edge:
    """``src -> dst on guard``."""

    src: LocName
    dst: LocName
    guard: Guard
    span: Span | None = _span()
    src_span: Span | None = _span()
    dst_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Automaton:
    """An explicit symbolic automaton: declarations, in source order, and its edges."""

    initial: tuple[LocName, ...]
    accepting: tuple[LocName, ...]
    edges: tuple[Edge, ...]
    locations: tuple[LocName, ...] | None = None
    span: Span | None = _span()
    initial_spans: tuple[Span | None, ...] = field(default=(), compare=False, repr=False)
    accepting_spans: tuple[Span | None, ...] = field(default=(), compare=False, repr=False)
    location_spans: tuple[Span | None, ...] = field(default=(), compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class Binding:
    """``AP = predicate``: the meaning of one atomic proposition of an imported automaton."""

    ap: str
    expr: Expr
    span: Span | None = _span()
    ap_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class AutomatonImport:
    """``automaton from "FILE.hoa" with a = ..., ...``: an automaton read from a HOA file.

    ``path`` is relative to the spec file; sadsl.interop reads it (docs/interop.md).
    """

    path: str
    bindings: tuple[Binding, ...]
    span: Span | None = _span()
    path_span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Formula:
    """``formula expr`` -- a temporal objective, translated to an automaton by ``sadsl.logic``."""

    expr: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Spec:
    """A whole ``.sa`` file."""

    name: str | None
    variables: tuple[Variable, ...]
    regions: tuple[Region, ...]
    body: Automaton | Formula | AutomatonImport | None
    span: Span | None = _span()
    name_span: Span | None = _span()

    def __repr__(self) -> str:
        """One short line: the name, the variables, the regions and the objective's size."""
        parts = [", ".join(_var_text(v) for v in self.variables) or "no variables"]
        if self.regions:
            parts.append("regions " + ", ".join(r.name for r in self.regions))
        parts.append(_body_text(self.body))
        name = repr(self.name) if self.name is not None else "(unnamed)"
        return f"<Spec {name}: {'; '.join(parts)}>"

    def _repr_markdown_(self) -> str:
        """Jupyter shows the canonical source (sadsl.render.notebook)."""
        shown = show("spec", self)
        return shown if isinstance(shown, str) else repr(self)


def _number_text(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else repr(float(x))


def _var_text(v: Variable) -> str:
    return f"{v.name} : {v.kind} [{_number_text(v.lo)}, {_number_text(v.hi)}]"


def _body_text(body: Automaton | Formula | AutomatonImport | None) -> str:
    match body:
        case Automaton(edges=edges, locations=locations, initial=initial, accepting=acc):
            names = set(locations or ()) | set(initial) | set(acc)
            names |= {e.src for e in edges} | {e.dst for e in edges}
            return f"automaton with {len(names)} locations and {len(edges)} edges"
        case Formula():
            return "a formula"
        case AutomatonImport(path=path):
            return f"automaton from {path!r}"
        case _:
            return "no objective"


_MIRROR: dict[CmpOp, CmpOp] = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def var_op(c: Compare) -> CmpOp:
    """The comparison read with the variable on the left (``3 <= x`` is ``x >= 3``)."""
    return c.op if c.var_first else _MIRROR[c.op]


_COMPLEMENT: dict[CmpOp, CmpOp] = {
    "<": ">=",
    "<=": ">",
    ">": "<=",
    ">=": "<",
    "==": "!=",
    "!=": "==",
}


def negated(expr: Expr) -> Expr:
    """``!expr``; a comparison becomes its exact complement (``!(x >= 2)`` is ``x < 2``,
    SEMANTICS.md D1.3)."""
    if isinstance(expr, Compare):
        return Compare(expr.var, _COMPLEMENT[expr.op], expr.value, expr.var_first)
    return Not(expr)


def iter_subexprs(expr: Expr) -> list[Expr]:
    """All subexpressions of ``expr`` (itself included), pre-order, without recursion."""
    out: list[Expr] = []
    stack: list[Expr] = [expr]
    while stack:
        node = stack.pop()
        out.append(node)
        match node:
            case Not(arg) | Next(arg) | Eventually(arg) | Always(arg):
                stack.append(arg)
            case And(left, right) | Or(left, right) | Implies(left, right) | Until(left, right):
                stack.append(right)
                stack.append(left)
            case _:
                pass
    return out


def is_temporal(expr: Expr) -> bool:
    """Whether ``expr`` contains a temporal operator (X, F, G, U)."""
    return any(isinstance(e, Next | Eventually | Always | Until) for e in iter_subexprs(expr))
