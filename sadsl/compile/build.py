"""compile_spec: checked automaton -> normalised automaton -> eta, Phi_sym, Phi tables.

The size of the dense tables is bounded before anything is allocated (limits.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import checked_automaton
from ..errors import CompileError
from ..ir import Spec
from ..regions import Metric
from ..support.arguments import arg, check_choice, check_instance, check_number
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_expr
from .distances import RegionDistance, region_distance_fn
from .grid import grid_shape
from .limits import DENSE_LIMIT, check_table_memory
from .normalize import normalize
from .phi_sym import phi_sym
from .potential import dense_tables, diameter
from .tables import CompiledSpec

__all__ = ["DENSE_LIMIT", "compile_automaton", "compile_spec", "frozen"]

METRICS = ("l1", "linf")
REGION_DISTANCES = ("set", "hausdorff")


def _options(
    where: str, metric: object, region_distance: object, dense: object, max_table_bytes: object
) -> None:
    """Validate the compiler's keyword arguments (ArgumentTypeError / ArgumentValueError)."""
    check_choice(arg(where, "metric"), metric, METRICS)
    check_choice(arg(where, "region_distance"), region_distance, REGION_DISTANCES)
    if dense is not None:
        check_instance(arg(where, "dense"), dense, bool, "True, False or None")
    if max_table_bytes is not None:
        check_number(arg(where, "max_table_bytes"), max_table_bytes, lo=0, integer=True)


def _enumerable(auto: SymbolicAutomaton, dense: bool | None, max_table_bytes: int | None) -> bool:
    """Whether to enumerate the domain (dense tables, and Phi_rej as the exact maximum).

    ``dense=True``, or (otherwise) at most DENSE_LIMIT locations x cells; the memory
    estimate is checked against the limit first (E604).
    """
    if not auto.space.finite_int:
        if dense:
            raise CompileError.single(
                "E602",
                "dense tables need every variable to be an int",
                None,
                "drop --dense, or declare the variables int",
            )
        return False
    shape = grid_shape(auto.space)
    enumerate_it = bool(dense) or auto.n_locations * math.prod(shape) <= DENSE_LIMIT
    if enumerate_it:
        check_table_memory(auto.n_locations, shape, max_table_bytes)
    return enumerate_it


def compile_automaton(
    auto: SymbolicAutomaton,
    name: str | None = None,
    *,
    metric: Metric = "l1",
    region_distance: RegionDistance = "set",
    dense: bool | None = None,
    max_table_bytes: int | None = None,
) -> CompiledSpec:
    """Normalise ``auto`` and compute everything the rewards need (see :func:`compile_spec`)."""
    where = "sadsl.compile.compile_automaton"
    check_instance(arg(where, "auto"), auto, SymbolicAutomaton, "a SymbolicAutomaton")
    _options(where, metric, region_distance, dense, max_table_bytes)
    norm = normalize(auto)
    normal = norm.automaton
    dist = region_distance_fn(region_distance, metric)
    phis = phi_sym(normal, dist)
    nxt = pot = None
    if _enumerable(normal, dense, max_table_bytes):
        # Phi_rej is the enumerated maximum whenever the domain can be enumerated, so it
        # does not depend on whether the tables are kept.
        nxt, pot, phi_rej = dense_tables(normal, norm.eta, phis, metric)
        if dense is False:
            nxt = pot = None
    else:
        finite = [p for p in phis if math.isfinite(p)]
        phi_rej = max(finite, default=0.0) + diameter(normal.space, metric)
    return frozen(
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


def frozen(c: CompiledSpec) -> CompiledSpec:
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
    max_table_bytes: int | None = None,
) -> CompiledSpec:
    """Check and compile a spec (SEMANTICS.md D3.1-D3.4).

    ``metric``: ``"l1"`` (default, paper eq. 1) or ``"linf"``.  ``region_distance``:
    ``"set"`` (default) or ``"hausdorff"``.  ``dense``: build the ``next``/``potential``
    tables (default None: when every variable is an int and locations x cells is at most
    :data:`~sadsl.compile.limits.DENSE_LIMIT`).  ``max_table_bytes``: refuse (E604) to
    enumerate a domain whose tables would need more memory (default
    :data:`~sadsl.compile.limits.TABLE_MEMORY_LIMIT`, 2 GiB).
    Raises :class:`~sadsl.errors.SpecError` listing every error of the spec, and
    ArgumentTypeError / ArgumentValueError (C090 / C091) for bad arguments.
    """
    where = "sadsl.compile_spec"
    check_instance(
        arg(where, "spec"),
        spec,
        Spec,
        "a Spec",
        "parse one first: sadsl.load(path) or sadsl.parse(text)",
    )
    _options(where, metric, region_distance, dense, max_table_bytes)
    return compile_automaton(
        checked_automaton(spec),
        spec.name,
        metric=metric,
        region_distance=region_distance,
        dense=dense,
        max_table_bytes=max_table_bytes,
    )
