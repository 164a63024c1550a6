"""Checks of formulas: the translation to an automaton and what its checks mean for a formula."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import FormulaTooLargeError
from ..ir import (
    Always,
    Automaton,
    Formula,
    iter_subexprs,
)
from ..regions import (
    Region,
    RegionTooComplex,
    Space,
)
from ..symbolic import SymbolicAutomaton
from .automaton import AutomatonChecks

__all__ = ["FormulaChecks"]


class FormulaChecks(AutomatonChecks):
    def formula(
        self,
        f: Formula,
        space: Space,
        env: dict[str, Region],
        translate: Callable[[Formula, Space, dict[str, Region]], Automaton] | None,
    ) -> SymbolicAutomaton | None:
        if not self.expression(f.expr, "the formula", temporal_ok=True):
            return None
        self.constants(f.expr, space)
        if translate is None:
            from ..logic import translate_formula

            translate = translate_formula
        try:
            auto = translate(f, space, env)
        except FormulaTooLargeError as err:
            self.diags.extend(err.diagnostics)
            return None
        except RegionTooComplex as err:
            self.error(
                err.code,
                f"the formula's regions are too complex: {err}",
                f.span,
                "split them into simpler regions",
            )
            return None
        before = len(self.diags)
        result = self.automaton(auto, space, env, warn_constants=False)
        # The translation is correct by construction; the one expected failure is E311,
        # which for a formula is reported in the formula's own terms.
        produced = self.diags[before:]
        del self.diags[before:]
        for d in produced:
            if d.code == "E311":
                self.formula_never_accepted(f)
            elif d.code == "W304":
                self.warn(
                    "W304",
                    "the formula holds on every run: it is trivially true",
                    f.expr.span or f.span,
                    "check the formula",
                )
            elif d.code != "W301":  # internal locations of the translation
                self.diags.append(d)
        return result

    def formula_never_accepted(self, f: Formula) -> None:
        unbounded = [e for e in iter_subexprs(f.expr) if isinstance(e, Always) and e.bounds is None]
        hint = "check the formula; no finite run satisfies it in every continuation"
        span = f.expr.span or f.span
        if unbounded:
            hint = "an unbounded G can never be discharged on a finite run; bound it: G[0,T]"
            span = unbounded[0].span or span
        self.error("E403", "the formula can never be accepted on a finite prefix", span, hint)
