"""Checks of declarations: numbers, variables, names in expressions, constants, regions."""

from __future__ import annotations

from fractions import Fraction

from ..errors import Span
from ..ir import (
    Always,
    Automaton,
    AutomatonImport,
    Compare,
    Else,
    Eventually,
    Expr,
    Formula,
    Next,
    RegionRef,
    Until,
    iter_subexprs,
    var_op,
)
from ..regions import (
    Region,
    RegionTooComplex,
    Space,
    VarDomain,
    atom_intervals,
    region_of,
)
from ..syntax.printer import format_expr, format_name, format_number
from .base import CheckerBase, _did_you_mean, _q


def _operator_word_hint(name: str) -> str | None:
    """For ``formula G``: the word was read as a name because no operand follows it."""
    if name not in ("X", "F", "G", "U"):
        return None
    example = {"X": "X A", "F": "F[0,10] A", "G": "G[0,10] A", "U": "A U B"}[name]
    return (
        f"'{name}' is read as a region name here because no operand follows it; "
        f"the operator needs operands ({example}), or declare: region {name} = ..."
    )


__all__ = ["DeclarationChecks"]


class DeclarationChecks(CheckerBase):
    def declared_twice(
        self, code: str, kind: str, name: str, span: Span | None, first: Span | None
    ) -> None:
        self.error(
            code,
            f"{kind} {_q(name)} is declared twice",
            span,
            "remove or rename one declaration",
            (f"first declared at {first.location()}",) if first else (),
        )

    def variables(self) -> Space:
        """The space of the well-formed declarations (bad ones are reported and left out)."""
        seen: dict[str, Span | None] = {}
        decls: list[VarDomain] = []
        for v in self.spec.variables:
            if v.name in seen:
                self.declared_twice("E101", "variable", v.name, v.span, seen[v.name])
                continue
            seen[v.name] = v.span
            dom_span = v.domain_span or v.span
            if not (self.number_ok(v.lo, dom_span) & self.number_ok(v.hi, dom_span)):
                self.bad_vars.add(v.name)
                continue
            if v.kind == "int" and (v.lo.denominator != 1 or v.hi.denominator != 1):
                self.error(
                    "E202",
                    f"int variable {_q(v.name)} has non-integer bounds "
                    f"[{format_number(v.lo)}, {format_number(v.hi)}]",
                    dom_span,
                    "use integer bounds, or declare the variable 'real'",
                )
                self.bad_vars.add(v.name)
                continue
            if v.lo > v.hi:
                self.error(
                    "E201",
                    f"variable {_q(v.name)} has an empty domain "
                    f"[{format_number(v.lo)}, {format_number(v.hi)}]",
                    dom_span,
                    "write the smaller bound first: "
                    f"[{format_number(v.hi)}, {format_number(v.lo)}]",
                )
                self.bad_vars.add(v.name)
                continue
            lo = int(v.lo) if v.kind == "int" else v.lo
            hi = int(v.hi) if v.kind == "int" else v.hi
            decls.append(VarDomain(v.name, v.kind, lo, hi))
        self.space = Space(tuple(decls))
        return self.space

    # -- expressions --------------------------------------------------------------------
    def expression(self, expr: Expr, where: str, *, temporal_ok: bool) -> bool:
        """Names, numbers, operator placement; returns whether the expression is usable."""
        ok = True
        var_names, region_names = self.var_names, self.region_names
        reported_temporal = False
        for e in iter_subexprs(expr):
            match e:
                case Compare(var, _, value):
                    if not self.number_ok(value, e.span):
                        ok = False
                    if var in self.bad_vars:
                        ok = False
                    elif var not in var_names:
                        ok = False
                        if var in region_names:
                            self.error(
                                "E109",
                                f"{_q(var)} is a region, not a variable; it cannot be compared",
                                e.span,
                                f"use the region on its own: {format_name(var)}",
                            )
                        else:
                            self.error(
                                "E104",
                                f"undeclared variable {_q(var)} in {where}",
                                e.span,
                                _did_you_mean(var, var_names)
                                or f"declare it: var {format_name(var)} : int [LO, HI]",
                            )
                case RegionRef(name):
                    if name in self.bad_regions:
                        ok = False
                    elif name not in region_names:
                        ok = False
                        if name in var_names:
                            self.error(
                                "E108",
                                f"{_q(name)} is a variable, not a region",
                                e.span,
                                f"compare it with a number, e.g. {format_name(name)} >= 1",
                            )
                        elif name == "else":
                            self.error(
                                "E105",
                                f"'else' inside an expression in {where}",
                                e.span,
                                "'else' must be the whole guard, e.g. 'q -> q on else'",
                            )
                        else:
                            self.error(
                                "E105",
                                f"undeclared region {_q(name)} in {where}",
                                e.span,
                                _did_you_mean(name, region_names)
                                or _operator_word_hint(name)
                                or f"declare it: region {format_name(name)} = ...",
                            )
                case Next() | Eventually() | Always() | Until():
                    if not temporal_ok:
                        ok = False
                        if not reported_temporal:
                            reported_temporal = True
                            self.error(
                                "E308",
                                f"temporal operator in {where}",
                                e.span,
                                "X, F, G and U belong in a 'formula'; guards and regions are "
                                "predicates over one valuation",
                            )
                    bounds = getattr(e, "bounds", None)
                    if bounds is not None:
                        letter = {Eventually: "F", Always: "G", Until: "U"}.get(type(e), "F")
                        ok &= self.bounds_ok(bounds.lo, bounds.hi, bounds.span or e.span, letter)
                case _:
                    pass
        return ok

    def bounds_ok(self, lo: Fraction, hi: Fraction, span: Span | None, op: str = "F") -> bool:
        if not (self.number_ok(lo, span) and self.number_ok(hi, span)):
            return False
        if lo.denominator != 1 or hi.denominator != 1 or lo < 0 or hi < 0:
            self.error(
                "E401",
                f"time bounds [{format_number(lo)},{format_number(hi)}] must be "
                "non-negative integers (steps)",
                span,
                f"write e.g. {op}[0,5]",
            )
            return False
        if lo > hi:
            self.error(
                "E402",
                f"time bounds [{format_number(lo)},{format_number(hi)}] are empty",
                span,
                f"write the smaller bound first: [{format_number(hi)},{format_number(lo)}]",
            )
            return False
        return True

    def constants(self, expr: Expr, space: Space) -> None:
        """Warnings for comparisons that are constant or surprising within the domain."""
        for e in iter_subexprs(expr):
            if not isinstance(e, Compare):
                continue
            try:
                dom = space.variables[space.index(e.var)]
            except KeyError:
                continue
            text = format_expr(e)
            dom_text = f"[{format_number(Fraction(dom.lo))}, {format_number(Fraction(dom.hi))}]"
            if dom.kind == "int" and e.value.denominator != 1 and var_op(e) in ("==", "!="):
                always = "false" if var_op(e) == "==" else "true"
                self.warn(
                    "W202",
                    f"{text} is always {always}: {_q(e.var)} is an int variable",
                    e.span,
                    "compare with an integer, or declare the variable 'real'",
                )
                continue
            parts = atom_intervals(dom, var_op(e), e.value)
            if not parts:
                self.warn(
                    "W201",
                    f"{text} is never true: {_q(e.var)} ranges over {dom_text}",
                    e.span,
                    "check the constant against the variable's domain",
                )
            elif parts == [dom.interval] and (e.value < dom.lo or e.value > dom.hi):
                self.warn(
                    "W201",
                    f"{text} is always true: {_q(e.var)} ranges over {dom_text}",
                    e.span,
                    "check the constant against the variable's domain",
                )

    # -- regions --------------------------------------------------------------------------
    def regions(self, space: Space) -> dict[str, Region]:
        """Regions of the usable declarations; bad ones are reported and left out."""
        seen: dict[str, Span | None] = {}
        var_names = {v.name for v in self.spec.variables}
        exprs: dict[str, Expr] = {}
        direct_ok: dict[str, bool] = {}
        for r in self.spec.regions:
            if r.name in seen:
                self.declared_twice("E102", "region", r.name, r.span, seen[r.name])
                continue
            seen[r.name] = r.span
            good = self.expression(r.expr, f"region {_q(r.name)}", temporal_ok=False)
            if r.name in var_names:
                self.error(
                    "E110",
                    f"{_q(r.name)} is both a variable and a region",
                    r.span,
                    "give the region another name",
                )
                good = False
            exprs[r.name] = r.expr
            direct_ok[r.name] = good
        order, cyclic = self.region_order(exprs)
        bad = set(cyclic)
        env: dict[str, Region] = {}
        for name in order:
            expr = exprs[name]
            refs = {e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef)}
            if name in bad or not direct_ok[name] or refs & bad:
                bad.add(name)
                continue
            self.constants(expr, space)
            try:
                env[name] = region_of(expr, space, env)
            except RegionTooComplex as err:
                self.error(
                    err.code,
                    f"region {_q(name)} is too complex: {err}",
                    expr.span,
                    "split it into simpler regions or use fewer '!=' constraints",
                )
                bad.add(name)
                continue
            if env[name].empty:
                self.warn(
                    "W203",
                    f"region {_q(name)} is empty within the declared domain",
                    seen.get(name),
                    "no valuation satisfies it; check its constants",
                )
        self.bad_regions = bad
        return env

    def region_order(self, exprs: dict[str, Expr]) -> tuple[list[str], set[str]]:
        """Regions in dependency order (post-order), and the regions on reference cycles."""
        deps = {
            name: [
                e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef) and e.name in exprs
            ]
            for name, expr in exprs.items()
        }
        spans = {r.name: r.span for r in self.spec.regions}
        order: list[str] = []
        cyclic: set[str] = set()
        state: dict[str, int] = {}  # 1 on the DFS path, 2 finished
        for root in exprs:
            if root in state:
                continue
            path: list[str] = [root]
            state[root] = 1
            stack: list[tuple[str, int]] = [(root, 0)]
            while stack:
                name, i = stack.pop()
                if i < len(deps[name]):
                    stack.append((name, i + 1))
                    dep = deps[name][i]
                    if state.get(dep) == 1:
                        cycle = path[path.index(dep) :]
                        if not cyclic.intersection(cycle):
                            self.error(
                                "E107",
                                "regions refer to each other in a cycle: "
                                + " -> ".join(format_name(c) for c in [*cycle, dep]),
                                spans.get(dep),
                                "a region may only use regions that do not use it back",
                            )
                        cyclic.update(cycle)
                    elif dep not in state:
                        state[dep] = 1
                        path.append(dep)
                        stack.append((dep, 0))
                else:
                    state[name] = 2
                    path.pop()
                    order.append(name)
        return order, cyclic

    def unused_regions(self) -> None:
        used: set[str] = set()
        exprs: list[Expr] = [r.expr for r in self.spec.regions]
        body = self.spec.body
        if isinstance(body, Automaton):
            exprs.extend(e.guard for e in body.edges if not isinstance(e.guard, Else))
        elif isinstance(body, Formula):
            exprs.append(body.expr)
        elif isinstance(body, AutomatonImport):
            exprs.extend(b.expr for b in body.bindings)
        for expr in exprs:
            for e in iter_subexprs(expr):
                if isinstance(e, RegionRef):
                    used.add(e.name)
                elif isinstance(e, Compare):
                    used.add(e.var)  # a region compared with a number is reported (E109)
        reported: set[str] = set()
        for r in self.spec.regions:
            if r.name not in used and r.name not in reported:
                reported.add(r.name)
                self.warn(
                    "W204",
                    f"region {_q(r.name)} is never used",
                    r.span,
                    "use it in a guard or formula, or remove it",
                )
