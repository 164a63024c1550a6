"""Discrete-time STL robustness (quantitative semantics) of the formula IR on finite traces.

``robustness(φ, w, i)`` is a real number or ±inf with the *sign property* against the Boolean
finite-trace semantics of docs/formulas.md: ρ > 0 implies that ``w`` satisfies φ at ``i``,
ρ < 0 that it does not; ρ = 0 decides nothing.

==================  ===========================================================================
``x >= k, x > k``   ``x_i - k``
``x <= k, x < k``   ``k - x_i``
``x == k``          ``-|x_i - k|``  (never positive: on a grid, ρ = 0 exactly when it holds)
``x != k``          ``|x_i - k|``
``true / false``    ``+inf / -inf``
``!φ``              ``-ρ(φ)``
``φ & ψ, φ | ψ``    ``min``, ``max``; ``φ -> ψ`` is ``!φ | ψ``
``X φ``             ``ρ(φ, i+1)``; ``-inf`` at the last position
``F[a,b] φ``        max over the existing ``j`` in ``[i+a, i+b]``; ``-inf`` if there is none
``G[a,b] φ``        min over ``j`` in ``[i+a, i+b]`` if ``i+b < n``, else ``-inf`` (strong)
``G φ``             min over ``j`` in ``[i, n)`` (weak); ``F φ``, ``φ U ψ``: ``b = n-1``
``φ U[a,b] ψ``      max over existing ``j`` of ``min(ρ(ψ, j), min_{k in [i, j)} ρ(φ, k))``
==================  ===========================================================================

Strict atoms have the robustness of their non-strict forms (the usual STL convention), so
that ``ρ(!(x > k)) = ρ(x <= k)`` as in negation normal form.  They differ from the Boolean
semantics only where ρ = 0: ``x > k`` is false at ``x = k``.  On an ``int`` variable,
``x > k`` is Boolean-equivalent to ``x >= k+1``, but its robustness is larger by 1.  A
comparison written constant-first (``3 <= x``) means ``x >= 3``.  Region names are resolved
through the spec's region definitions.

>>> from fractions import Fraction
>>> from sadsl.ir import Compare, Eventually, Bounds
>>> A = Compare("x", ">=", Fraction(4))
>>> robustness(Eventually(A, Bounds(Fraction(0), Fraction(1))), [(1,), (3,), (6,)], ("x",))
-1.0
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from .. import ir

__all__ = [
    "Signal",
    "horizon",
    "robustness",
    "robustness_bounds",
    "robustness_signal",
    "spec_regions",
]

Signal = NDArray[np.float64]  # [batch, n]: ρ(φ, trace b, position i)
_INF = math.inf
_MIRROR: dict[ir.CmpOp, ir.CmpOp] = {
    "<": ">",
    "<=": ">=",
    ">": "<",
    ">=": "<=",
    "==": "==",
    "!=": "!=",
}


def spec_regions(spec: ir.Spec) -> dict[str, ir.Expr]:
    """The spec's region definitions, name -> expression."""
    return {r.name: r.expr for r in spec.regions}


def horizon(expr: ir.Expr, regions: Mapping[str, ir.Expr] | None = None) -> int | None:
    """hrz(φ): how many positions after ``i`` the value at ``i`` depends on (None: unbounded).

    ``hrz(X φ) = 1 + hrz(φ)``, ``hrz(F[a,b] φ) = hrz(G[a,b] φ) = b + hrz(φ)``,
    ``hrz(φ U[a,b] ψ) = b + max(hrz(φ), hrz(ψ))``; predicates have horizon 0.
    """
    match expr:
        case ir.Not(a):
            return horizon(a, regions)
        case ir.And(a, b) | ir.Or(a, b) | ir.Implies(a, b):
            ha, hb = horizon(a, regions), horizon(b, regions)
            return None if ha is None or hb is None else max(ha, hb)
        case ir.Next(a):
            h = horizon(a, regions)
            return None if h is None else 1 + h
        case ir.Eventually(a, bd) | ir.Always(a, bd):
            h = horizon(a, regions)
            return None if h is None or bd is None else int(bd.hi) + h
        case ir.Until(a, b, bd):
            ha, hb = horizon(a, regions), horizon(b, regions)
            return None if ha is None or hb is None or bd is None else int(bd.hi) + max(ha, hb)
        case ir.RegionRef(name) if regions is not None and name in regions:
            return horizon(regions[name], regions)
    return 0


def robustness(
    expr: ir.Expr,
    trace: Sequence[Sequence[int | float | Fraction]],
    names: Sequence[str],
    regions: Mapping[str, ir.Expr] | None = None,
    at: int = 0,
) -> float:
    """ρ(expr, trace, at); ``trace[i]`` is a valuation in the order of ``names``."""
    if not trace:
        raise ValueError("robustness needs a non-empty trace")
    values = np.array([[float(c) for c in v] for v in trace], dtype=np.float64)
    return float(robustness_signal(expr, values[None], names, regions)[0, at])


def robustness_signal(
    expr: ir.Expr,
    values: NDArray[np.float64],
    names: Sequence[str],
    regions: Mapping[str, ir.Expr] | None = None,
) -> Signal:
    """ρ at every position of a batch of equal-length traces.

    ``values[b, i, v]`` is variable ``names[v]`` at position i of trace b; the result
    ``[b, i]`` is ρ(expr, trace b, i).
    """
    if values.ndim != 3 or values.shape[1] == 0 or values.shape[2] != len(names):
        raise ValueError(f"values must have shape [batch, n >= 1, {len(names)}]")
    return _Evaluator(values, names, regions or {})(expr)


def robustness_bounds(
    expr: ir.Expr,
    points: NDArray[np.float64],
    names: Sequence[str],
    regions: Mapping[str, ir.Expr] | None = None,
) -> tuple[float, float]:
    """A sound interval ``[lo, hi]`` for ρ(expr) on traces whose valuations are rows of
    ``points``, at positions where every window the formula reads exists.

    Temporal-free subformulas get their exact range over ``points``; the temporal and
    Boolean operators above them combine ranges by interval arithmetic.
    """
    ev = _Evaluator(points[None], names, regions or {})

    def rng(e: ir.Expr) -> tuple[float, float]:
        if not ir.is_temporal(e):
            r = ev(e)
            return float(r.min()), float(r.max())
        match e:
            case ir.Not(a):
                lo, hi = rng(a)
                return -hi, -lo
            case ir.And(a, b):
                (la, ha), (lb, hb) = rng(a), rng(b)
                return min(la, lb), min(ha, hb)
            case ir.Or(a, b) | ir.Implies(a, b):
                (la, ha), (lb, hb) = rng(ir.Not(a) if isinstance(e, ir.Implies) else a), rng(b)
                return max(la, lb), max(ha, hb)
            case ir.Next(a) | ir.Eventually(a) | ir.Always(a):
                return rng(a)
            case ir.Until(a, b):
                (la, _), (lb, hb) = rng(a), rng(b)
                return min(la, lb), hb
        raise TypeError(f"not a formula node: {e!r}")

    return rng(expr)


def _window(r: Signal, lo: int, hi: int, reduce: np.ufunc, empty: float) -> Signal:
    """out[:, i] = reduce over r[:, j] for the existing j in [i+lo, i+hi]; ``empty`` if none."""
    n = r.shape[1]
    out = np.full_like(r, empty)
    for d in range(lo, min(hi, n - 1) + 1):
        view = out[:, : n - d]
        reduce(view, r[:, d:], out=view)
    return out


def _until(left: Signal, right: Signal, lo: int, hi: int) -> Signal:
    n = left.shape[1]
    out = np.full_like(left, -_INF)
    run = np.full_like(left, _INF)  # run[:, i] = min of left over [i, i+d)
    for d in range(min(hi, n - 1) + 1):
        m = n - d
        if d >= lo:
            view = out[:, :m]
            np.maximum(view, np.minimum(right[:, d:], run[:, :m]), out=view)
        np.minimum(run[:, :m], left[:, d:], out=run[:, :m])
    return out


class _Evaluator:
    """Bottom-up evaluation of one formula over a batch; region signals are memoised."""

    def __init__(
        self, values: NDArray[np.float64], names: Sequence[str], regions: Mapping[str, ir.Expr]
    ) -> None:
        self.values = values
        self.index = {name: i for i, name in enumerate(names)}
        self.regions = regions
        self.memo: dict[str, Signal] = {}
        self.shape = values.shape[:2]

    def __call__(self, e: ir.Expr) -> Signal:
        n = self.shape[1]
        match e:
            case ir.BoolConst(v):
                return np.full(self.shape, _INF if v else -_INF)
            case ir.Compare(var, op, k, var_first):
                if var not in self.index:
                    raise ValueError(f"unknown variable {var!r} (the trace has {list(self.index)})")
                x = self.values[:, :, self.index[var]]
                return _atom(x, op if var_first else _MIRROR[op], k)
            case ir.RegionRef(name):
                if name not in self.memo:
                    if name not in self.regions:
                        raise ValueError(f"unknown region {name!r}")
                    self.memo[name] = self(self.regions[name])
                return self.memo[name]
            case ir.Not(a):
                return -self(a)
            case ir.And(a, b):
                return np.minimum(self(a), self(b))
            case ir.Or(a, b):
                return np.maximum(self(a), self(b))
            case ir.Implies(a, b):
                return np.maximum(-self(a), self(b))
            case ir.Next(a):
                out = np.full(self.shape, -_INF)
                out[:, :-1] = self(a)[:, 1:]
                return out
            case ir.Eventually(a, bd):
                lo, hi = _range(bd, n)
                return _window(self(a), lo, hi, np.maximum, -_INF)
            case ir.Always(a, None):
                return _window(self(a), 0, n - 1, np.minimum, _INF)
            case ir.Always(a, bd):
                lo, hi = _range(bd, n)
                out = _window(self(a), lo, hi, np.minimum, _INF)
                out[:, max(n - hi, 0) :] = -_INF  # i + hi >= n: the trace is too short
                return out
            case ir.Until(a, b, bd):
                lo, hi = _range(bd, n)
                return _until(self(a), self(b), lo, hi)
        raise TypeError(f"not a formula node: {e!r}")


def _range(bd: ir.Bounds | None, n: int) -> tuple[int, int]:
    return (0, n - 1) if bd is None else (int(bd.lo), int(bd.hi))


def _atom(x: NDArray[np.float64], op: ir.CmpOp, k: Fraction) -> Signal:
    kf = float(k)
    if op in (">=", ">"):
        return x - kf
    if op in ("<=", "<"):
        return kf - x
    if op == "==":
        return -np.abs(x - kf)
    return np.abs(x - kf)
