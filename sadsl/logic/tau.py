"""The shape the tau-MDP baseline needs: ``F[0,T] Phi`` or ``G[0,T] Phi`` with a bounded Phi.

Aksaray et al. (CDC 2016) learn on histories of the last ``tau = hrz(Phi) + 1`` states
(SEMANTICS.md D4.4); this module decides whether a spec's formula has that shape and
returns its parts, or raises :class:`~sadsl.errors.NotApplicableError` (T014).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..errors import Diagnostic, NotApplicableError, Span
from ..ir import Always, Eventually, Expr, Formula, Spec
from ..syntax.printer import format_expr
from .robustness import horizon, spec_regions

__all__ = ["TauShape", "tau_shape"]


@dataclass(frozen=True)
class TauShape:
    """``op[0,T] phi`` and ``tau = hrz(phi) + 1``; ``text`` is the formula, printed."""

    op: Literal["F", "G"]
    T: int
    phi: Expr
    tau: int

    @property
    def text(self) -> str:
        return f"{self.op}[0,{self.T}] ({format_expr(self.phi)})"


def _not_applicable(name: str, why: str, span: Span | None = None) -> NotApplicableError:
    msg = f"the tau-MDP baseline does not apply to task '{name}': {why}"
    hint = (
        "the method needs 'formula F[0,T] Phi' or 'formula G[0,T] Phi' with a bounded Phi "
        "(SEMANTICS.md D4.4); use an automaton method (sparse, symbolic, lavaei)"
    )
    return NotApplicableError([Diagnostic("error", "T014", msg, span, hint)])


def tau_shape(spec: Spec, name: str = "task") -> TauShape:
    """The parts of ``spec``'s formula ``F[0,T] Phi`` / ``G[0,T] Phi`` (else raise
    :class:`~sadsl.errors.NotApplicableError`, T014, naming task ``name``)."""
    body = spec.body
    if not isinstance(body, Formula):
        kind = "an explicit automaton" if body is not None else "missing"
        raise _not_applicable(name, f"its objective is {kind}, not a temporal formula")
    e = body.expr
    if not isinstance(e, Eventually | Always):
        raise _not_applicable(
            name,
            f"the formula '{format_expr(e)}' is not of the form F[0,T] Phi or G[0,T] Phi",
            e.span,
        )
    op: Literal["F", "G"] = "F" if isinstance(e, Eventually) else "G"
    if e.bounds is None:
        raise _not_applicable(
            name, f"the outer {op} is unbounded: there is no time bound T", e.span
        )
    if e.bounds.lo != 0:
        why = f"the outer interval [{e.bounds.lo}, {e.bounds.hi}] does not start at 0"
        raise _not_applicable(name, why, e.span)
    h = horizon(e.arg, spec_regions(spec))
    if h is None:
        why = f"Phi = '{format_expr(e.arg)}' has an unbounded operator, so no history length tau"
        raise _not_applicable(name, why, e.arg.span)
    return TauShape(op, int(e.bounds.hi), e.arg, h + 1)
