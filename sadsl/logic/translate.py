"""Temporal formula -> minimal explicit symbolic automaton (the IR ``Automaton``).

The pipeline of :func:`translate_formula`:

1. :func:`~sadsl.logic.alphabet.make_alphabet`: atoms and letters (satisfiable minterms);
2. breadth-first exploration of the residuals, from ``WNow(φ)``, by progression over
   every letter (:class:`~sadsl.logic.residual.Residuals`), stopping with E404 as soon as
   more than ``max_locations`` residuals are found;
3. exact acceptance and minimisation (:mod:`sadsl.logic.minimize`);
4. naming (``q0`` the initial location, ``q1..qN`` the other live ones in breadth-first
   order, ``qF`` the accepting sink, ``qR`` the rejecting sink) and one guard per edge
   (:mod:`sadsl.logic.guards`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from ..errors import Diagnostic, FormulaTooLargeError, SpecError
from ..ir import (
    Always,
    Automaton,
    BoolConst,
    Edge,
    Eventually,
    Expr,
    Formula,
    LocName,
    Next,
    RegionRef,
    Spec,
    Until,
    iter_subexprs,
)
from ..regions import Region, Space, region_of
from ..syntax.printer import format_number
from .alphabet import MAX_LETTERS, AlphabetTooLarge, make_alphabet
from .guards import guard_maker
from .limits import DEFAULT_MAX_LOCATIONS, check_max_locations, current_max_locations
from .minimize import classify, minimize
from .residual import DNF, Residuals, ResidualTooLarge

__all__ = ["DEFAULT_MAX_LOCATIONS", "expand_spec", "translate_formula"]

ACCEPT, REJECT = "qF", "qR"


def _operator_text(e: Eventually | Always | Until) -> str:
    letter = {Eventually: "F", Always: "G", Until: "U"}[type(e)]
    assert e.bounds is not None
    return f"{letter}[{format_number(e.bounds.lo)},{format_number(e.bounds.hi)}]"


def _too_large(formula: Formula, what: str, limit: int) -> FormulaTooLargeError:
    """E404, blaming the bounded operator with the furthest reach (or the first temporal one)."""
    bounded = [
        e
        for e in iter_subexprs(formula.expr)
        if isinstance(e, Eventually | Always | Until) and e.bounds is not None
    ]
    if bounded:
        worst = max(bounded, key=lambda e: e.bounds.hi if e.bounds else 0)
        text = _operator_text(worst)
        msg = f"{what}; the largest time window is {text}"
        hint = f"shorten the window of {text}, or raise the limit: {_raise(limit)}"
        span = worst.span or formula.expr.span or formula.span
    else:
        temporal = [
            e
            for e in iter_subexprs(formula.expr)
            if isinstance(e, Next | Eventually | Always | Until)
        ]
        msg = f"{what}; the formula nests {len(temporal)} temporal operators"
        hint = f"simplify the formula (fewer operators), or raise the limit: {_raise(limit)}"
        span = (temporal[0].span if temporal else None) or formula.expr.span or formula.span
    return FormulaTooLargeError([Diagnostic("error", "E404", msg, span, hint)])


def _raise(limit: int) -> str:
    return f"--max-locations N (now {limit:,}; in Python: sadsl.logic.location_limit(N))"


def _explore(
    res: Residuals, letters: tuple[int, ...], formula: Formula, max_locations: int
) -> tuple[list[list[int]], list[bool]]:
    """Breadth-first residual graph: successor rows and ``emp`` flags; state 0 is initial."""
    index: dict[DNF, int] = {}
    order: list[DNF] = []
    delta: list[list[int]] = []

    def add(d: DNF) -> int:
        got = index.get(d)
        if got is None:
            if len(order) >= max_locations:
                raise _too_large(
                    formula,
                    f"the formula's automaton needs more than {max_locations:,} locations "
                    "(the size limit)",
                    max_locations,
                )
            got = index[d] = len(order)
            order.append(d)
        return got

    try:
        add(res.initial())
        s = 0
        while s < len(order):
            d = order[s]
            delta.append([add(res.progress(d, m)) for m in letters])
            s += 1
    except ResidualTooLarge as err:
        raise _too_large(
            formula,
            f"a residual obligation of the formula needs more than {res.max_terms:,} "
            f"alternatives ({err.args[0]:,})",
            max_locations,
        ) from None
    return delta, [res.emp(d) for d in order]


def translate_formula(
    formula: Formula,
    space: Space,
    env: Mapping[str, Region],
    *,
    max_locations: int | None = None,
) -> Automaton:
    """The minimal deterministic, complete, terminally accepting automaton of ``formula``.

    It accepts a prefix ``w`` exactly when every finite trace that extends ``w`` satisfies
    the formula at position 0 (docs/formulas.md).  Guards are predicates over the formula's
    atoms; there is exactly one edge per (source, target).  Raises
    :class:`~sadsl.errors.FormulaTooLargeError` (E404) beyond ``max_locations`` (None:
    the limit of :func:`~sadsl.logic.limits.location_limit`, by default
    ``DEFAULT_MAX_LOCATIONS``).
    """
    if max_locations is None:
        max_locations = current_max_locations()
    check_max_locations(max_locations)
    try:
        alpha = make_alphabet(formula.expr, space, env)
    except AlphabetTooLarge as exc:
        raise FormulaTooLargeError(
            [
                Diagnostic(
                    "error",
                    "E405",
                    f"the formula's {exc.atoms} atomic predicates have more than {MAX_LETTERS} "
                    "satisfiable combinations (the automaton's alphabet)",
                    formula.expr.span or formula.span,
                    "combine predicates into fewer named regions, or split the task",
                )
            ]
        ) from None
    res = Residuals(formula.expr, alpha.atoms, alpha.letters)
    delta, emp = _explore(res, alpha.letters, formula, max_locations)
    valid, dead = classify(delta, emp)
    block = minimize(delta, [2 if v else 1 if d else 0 for v, d in zip(valid, dead, strict=True)])
    n_blocks = max(block) + 1
    rows: list[list[int]] = [[] for _ in range(n_blocks)]
    kind = [""] * n_blocks
    for s, b in enumerate(block):
        if not rows[b]:
            rows[b] = [block[t] for t in delta[s]]
            kind[b] = ACCEPT if valid[s] else REJECT if dead[s] else ""
    # Breadth-first naming from the initial block; the sinks keep their fixed names.
    names: dict[int, LocName] = {}
    order = [block[0]]
    seen = {block[0]}
    live = 0
    for b in order:
        if kind[b]:
            names[b] = kind[b]
        else:
            names[b] = f"q{live}"
            live += 1
        for t in rows[b]:
            if t not in seen:
                seen.add(t)
                order.append(t)
    live_blocks = [b for b in order if not kind[b]]
    sinks = [b for k in (ACCEPT, REJECT) for b in order if kind[b] == k]
    located = live_blocks + sinks
    make_guard = guard_maker(alpha.atoms, alpha.letters)
    rank = {b: i for i, b in enumerate(located)}
    edges: list[Edge] = []
    for b in located:
        targets: dict[int, list[int]] = {}
        for k, t in enumerate(rows[b]):
            targets.setdefault(t, []).append(k)
        for t in sorted(targets, key=rank.__getitem__):
            edges.append(Edge(names[b], names[t], make_guard(targets[t])))
    locations = [names[b] for b in located]
    if ACCEPT not in locations:  # never accepted: keep qF so that the checks report E403
        locations.insert(len(live_blocks), ACCEPT)
        edges.append(Edge(ACCEPT, ACCEPT, BoolConst(True)))
    return Automaton(
        initial=(names[block[0]],),
        accepting=(ACCEPT,),
        edges=tuple(edges),
        locations=tuple(locations),
    )


def _space_and_env(spec: Spec) -> tuple[Space, dict[str, Region]]:
    """The domain and the regions of a checked spec (regions in dependency order)."""
    space = Space.of([(v.name, v.kind, v.lo, v.hi) for v in spec.variables])
    exprs: dict[str, Expr] = {r.name: r.expr for r in spec.regions}
    deps = {
        name: [e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef)]
        for name, expr in exprs.items()
    }
    env: dict[str, Region] = {}
    for root in exprs:  # depth-first, dependencies first, without recursion
        stack = [root]
        on_path: set[str] = set()
        while stack:
            name = stack[-1]
            if name in env:
                stack.pop()
                continue
            on_path.add(name)
            todo = [d for d in deps[name] if d not in env]
            if any(d in on_path or d not in exprs for d in todo):
                raise SpecError.single(
                    "E107",
                    f"region {name} cannot be resolved (a cycle or an undeclared region)",
                    spec.span,
                    "run 'sadsl check' on the spec first",
                )
            if todo:
                stack.extend(todo)
                continue
            env[name] = region_of(exprs[name], space, env)
            on_path.discard(name)
            stack.pop()
    return space, env


def expand_spec(spec: Spec, *, max_locations: int | None = None) -> Spec:
    """``spec`` with a formula body replaced by its explicit automaton (regions kept).

    An automaton spec is returned unchanged.  The spec must pass the checks.
    """
    if not isinstance(spec.body, Formula):
        return spec
    space, env = _space_and_env(spec)
    auto = translate_formula(spec.body, space, env, max_locations=max_locations)
    # Placed where the formula was (the formatter keeps its comments there).
    return dataclasses.replace(spec, body=dataclasses.replace(auto, span=spec.body.span))
