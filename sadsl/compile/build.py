"""compile_spec: checked automaton -> normalised automaton -> eta, Phi_sym, Phi tables."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..checks import checked_automaton
from ..errors import CompileError
from ..ir import Spec
from ..regions import Metric
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_expr, format_name
from .distances import RegionDistance, region_distance_fn
from .grid import grid_shape
from .normalize import normalize
from .phi_sym import phi_sym
from .potential import dense_tables, diameter
from .tables import FORMAT, CompiledSpec

__all__ = ["DENSE_LIMIT", "compile_automaton", "compile_spec", "rebuild"]

DENSE_LIMIT = 10_000_000  # locations x cells; beyond this, dense tables need dense=True


def _enumerable(auto: SymbolicAutomaton, dense: bool | None) -> bool:
    """Whether to enumerate the domain (dense tables, and Phi_rej as the exact maximum)."""
    if not auto.space.finite_int:
        if dense:
            raise CompileError.single(
                "E602",
                "dense tables need every variable to be an int",
                None,
                "drop --dense, or declare the variables int",
            )
        return False
    cells = auto.n_locations * math.prod(grid_shape(auto.space))
    return bool(dense) or cells <= DENSE_LIMIT


def compile_automaton(
    auto: SymbolicAutomaton,
    name: str | None = None,
    *,
    metric: Metric = "l1",
    region_distance: RegionDistance = "set",
    dense: bool | None = None,
) -> CompiledSpec:
    """Normalise ``auto`` and compute everything the rewards need."""
    if metric not in ("l1", "linf"):
        raise ValueError(f"unknown metric {metric!r} (use 'l1' or 'linf')")
    norm = normalize(auto)
    normal = norm.automaton
    dist = region_distance_fn(region_distance, metric)
    phis = phi_sym(normal, dist)
    nxt = pot = None
    if _enumerable(normal, dense):
        # Phi_rej is the enumerated maximum whenever the domain can be enumerated, so it
        # does not depend on whether the tables are kept.
        nxt, pot, phi_rej = dense_tables(normal, norm.eta, phis, metric)
        if dense is False:
            nxt = pot = None
    else:
        finite = [p for p in phis if math.isfinite(p)]
        phi_rej = max(finite, default=0.0) + diameter(normal.space, metric)
    return _frozen(
        CompiledSpec(
            name=name,
            automaton=normal,
            metric=metric,
            region_distance=region_distance,
            eta=np.array(norm.eta, dtype=np.float64),
            edge_src=np.array([e.src for e in normal.edges], dtype=np.int32),
            edge_dst=np.array([e.dst for e in normal.edges], dtype=np.int32),
            edge_guard=tuple(format_expr(e.guard) for e in normal.edges),
            phi_sym=np.array(phis, dtype=np.float64),
            accepting=norm.accepting,
            rejecting=norm.rejecting,
            phi_rej=float(phi_rej),
            merged=norm.merged,
            next_table=nxt,
            potential=pot,
        )
    )


def _frozen(c: CompiledSpec) -> CompiledSpec:
    """Make every array of a compiled spec read-only: it is a value, like the IR."""
    for arr in (c.eta, c.edge_src, c.edge_dst, c.phi_sym, c.next_table, c.potential):
        if arr is not None:
            arr.flags.writeable = False
    return c


def compile_spec(
    spec: Spec,
    *,
    metric: Metric = "l1",
    region_distance: RegionDistance = "set",
    dense: bool | None = None,
) -> CompiledSpec:
    """Check and compile a spec (SEMANTICS.md D3.1-D3.4).

    ``metric``: ``"l1"`` (default, paper eq. 1) or ``"linf"``.  ``region_distance``:
    ``"set"`` (default) or ``"hausdorff"``.  ``dense``: build the ``next``/``potential``
    tables (default: when every variable is an int and the tables are not huge).
    Raises :class:`~sadsl.errors.SpecError` listing every error of the spec.
    """
    return compile_automaton(
        checked_automaton(spec),
        spec.name,
        metric=metric,
        region_distance=region_distance,
        dense=dense,
    )


def _value(x: Any) -> float:
    return math.inf if x is None else float(x)


def rebuild(data: Mapping[str, Any]) -> CompiledSpec:
    """Inverse of :meth:`CompiledSpec.to_dict`: re-parse the guards, keep the numbers."""
    from ..syntax import parse

    if data.get("format") != FORMAT:
        raise ValueError(f"not a {FORMAT} document (format = {data.get('format')!r})")
    lines = []
    for v in data["variables"]:
        lines.append(f"var {format_name(v['name'])} : {v['kind']} [{v['lo']}, {v['hi']}]")
    for rname, text in data["regions"].items():
        lines.append(f"region {format_name(rname)} = {text}")
    names = data["locations"]
    lines.append("automaton {")
    lines.append("  locations " + ", ".join(format_name(n) for n in names))
    lines.append(f"  initial {format_name(data['initial'])}")
    lines.append(f"  accepting {format_name(data['accepting'])}")
    for e in data["edges"]:
        lines.append(f"  {format_name(e['src'])} -> {format_name(e['dst'])} on ({e['guard']})")
    lines.append("}")
    spec = parse("\n".join(lines) + "\n", "<compiled>")
    auto = checked_automaton(spec)
    index = {n: i for i, n in enumerate(names)}
    nxt: NDArray[np.integer[Any]] | None = None
    pot: NDArray[np.float64] | None = None
    if "next" in data:
        n = len(names)
        dtype = np.int16 if n < 2**15 else np.int32
        nxt = np.array(data["next"], dtype=dtype)
        pot = np.array(data["potential"], dtype=np.float64)
    return _frozen(
        CompiledSpec(
            name=data.get("name"),
            automaton=auto,
            metric=data["metric"],
            region_distance=data["region_distance"],
            eta=np.array([_value(data["eta"][n]) for n in names], dtype=np.float64),
            edge_src=np.array([index[e["src"]] for e in data["edges"]], dtype=np.int32),
            edge_dst=np.array([index[e["dst"]] for e in data["edges"]], dtype=np.int32),
            edge_guard=tuple(e["guard"] for e in data["edges"]),
            phi_sym=np.array([_value(e["phi_sym"]) for e in data["edges"]], dtype=np.float64),
            accepting=index[data["accepting"]],
            rejecting=None if data["rejecting"] is None else index[data["rejecting"]],
            phi_rej=_value(data["phi_rej"]),
            merged=dict(data["merged"]),
            next_table=nxt,
            potential=pot,
        )
    )
