"""The symbolic potential Phi(s, q) (paper eq. (true-potential); SEMANTICS.md D3.4).

    Phi(s,q) = 0                                               q accepting
    Phi(s,q) = Phi_rej                                         eta(q) = inf
    Phi(s,q) = min_{(q,q') in K(s,q)} vpd(v(s), psi(q,q')) + Phi_sym(q,q')
    K(s,q)   = {(q,q') : eta(q) != eta(q')  or  v(s) does not satisfy psi(q,q')}

Satisfaction in the filter is exact (never inferred from vpd == 0).  Phi_rej is the
largest live value (by enumeration on finite int domains; otherwise the bound
``max finite Phi_sym + diam(Dom)``), so entering a dead location is never rewarded.

Dense tables over finite int domains are built with numpy, one box slice at a time.

>>> import sadsl
>>> c = sadsl.compile_spec(sadsl.load("specs/sequential.sa"))
>>> float(c.potential[c.location_index("q0"), 10, 10])   # vpd((10,10), A) + Phi_sym(q0,q1)
84.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..regions import Metric, Point, Space, contains, vpd
from ..symbolic import SymbolicAutomaton
from .grid import box_slices, grid_shape, vpd_grid

__all__ = ["authors_potential_at", "dense_tables", "diameter", "potential_at", "successor_at"]


def diameter(space: Space, metric: Metric) -> float:
    """The largest distance between two points of the domain."""
    spans = [float(v.hi - v.lo) for v in space.variables]
    if not spans:
        return 0.0
    return sum(spans) if metric == "l1" else max(spans)


def _index_dtype(n: int) -> type[np.signedinteger[Any]]:
    return np.int16 if n < 2**15 else np.int32


def dense_tables(
    auto: SymbolicAutomaton,
    eta: Sequence[float],
    phi_sym: Sequence[float],
    metric: Metric,
) -> tuple[NDArray[np.integer[Any]], NDArray[np.float64], float]:
    """``next[q, v...]``, ``potential[q, v...]`` and Phi_rej for a finite int domain."""
    space = auto.space
    shape = grid_shape(space)
    n = auto.n_locations
    nxt = np.full((n, *shape), -1, dtype=_index_dtype(n))
    for e in auto.edges:
        for box in e.region.boxes:
            where: tuple[int | slice, ...] = (e.src, *box_slices(space, box))
            nxt[where] = e.dst
    if (nxt < 0).any():  # pragma: no cover - checks guarantee completeness
        raise AssertionError("the automaton is not complete")
    pot = np.full((n, *shape), np.inf)
    # A translated formula shares a few region objects among thousands of edges.
    distances: dict[int, NDArray[np.float64]] = {}
    for i, e in enumerate(auto.edges):
        q = e.src
        if q in auto.accepting or eta[q] == math.inf or phi_sym[i] == math.inf:
            continue
        if id(e.region) not in distances:
            distances[id(e.region)] = vpd_grid(e.region, metric)
        cand = distances[id(e.region)].copy()  # updated in place below
        cand += phi_sym[i]
        if eta[q] == eta[e.dst]:
            cand[nxt[q] == e.dst] = np.inf  # the paper's filter K(s,q), exact satisfaction
        pot[q] = np.minimum(pot[q], cand)
    live = [q for q in range(n) if q not in auto.accepting and eta[q] != math.inf]
    phi_rej = float(max((pot[q].max() for q in live), default=0.0))
    for q in range(n):
        if q in auto.accepting:
            pot[q] = 0.0
        elif eta[q] == math.inf:
            pot[q] = phi_rej
    return nxt, pot, phi_rej


def successor_at(auto: SymbolicAutomaton, q: int, point: Point) -> int:
    """delta(q, v) by exact evaluation of the guards (any variable types)."""
    return auto.step(q, point)


def potential_at(
    auto: SymbolicAutomaton,
    eta: Sequence[float],
    phi_sym: Sequence[float],
    phi_rej: float,
    q: int,
    point: Point,
    metric: Metric,
) -> float:
    """Phi(s, q) at one valuation, exactly (works for real variables)."""
    if q in auto.accepting:
        return 0.0
    if eta[q] == math.inf:
        return phi_rej
    best = math.inf
    for i, e in enumerate(auto.edges):
        if e.src != q or phi_sym[i] == math.inf:
            continue
        if eta[q] == eta[e.dst] and contains(e.region, point):
            continue
        best = min(best, float(vpd(point, e.region, metric)) + phi_sym[i])
    return best


def authors_potential_at(
    auto: SymbolicAutomaton,
    eta: Sequence[float],
    phi_sym: Sequence[float],
    q: int,
    point: Point,
    metric: Metric,
    cap: float,
) -> float:
    """The potential the authors' code computes (SEMANTICS.md D3.3, D3.5, pitfall P4), at
    one valuation, with the exact vpd of D1.6 (their own vpd, D1.9, reads the syntax of the
    z3-minimised guards of their SPOT automata, which sadsl's automata do not have):

    * an edge is skipped iff ``vpd == 0`` and ``eta_bar(q) == eta_bar(q')`` (eta capped at
      eta_max), the code's filter;
    * an infinite Phi_sym counts as ``cap`` (their d_max);
    * with every edge skipped (the accepting and the rejecting sinks) Phi is ``cap``.

    >>> import sadsl
    >>> c = sadsl.compile_spec(sadsl.load("specs/reach.sa"))
    >>> [authors_potential_at(c.automaton, c.eta, c.phi_sym, q, (0, 0), "l1", 12.0)
    ...  for q in (c.initial, c.accepting, c.rejecting)]
    [8.0, 12.0, 12.0]
    """
    return float(authors_potentials(auto, eta, phi_sym, [point], metric, cap)[q, 0])


def authors_potentials(
    auto: SymbolicAutomaton,
    eta: Sequence[float],
    phi_sym: Sequence[float],
    points: Sequence[Point],
    metric: Metric,
    cap: float,
) -> NDArray[np.float64]:
    """:func:`authors_potential_at` of every location (rows) at every point (columns)."""
    eta_max = 1 + max((e for e in eta if math.isfinite(e)), default=0.0)
    bar = [min(e, eta_max) for e in eta]
    out = np.full((auto.n_locations, len(points)), np.inf)
    for i, e in enumerate(auto.edges):
        ps = phi_sym[i] if math.isfinite(phi_sym[i]) else cap
        same = bar[e.src] == bar[e.dst]
        row = out[e.src]
        for j, point in enumerate(points):
            d = float(vpd(point, e.region, metric))
            if d == 0 and same:
                continue
            if d + ps < row[j]:
                row[j] = d + ps
    out[np.isinf(out)] = cap
    return out
