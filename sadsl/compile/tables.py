"""CompiledSpec: the numbers the paper's rewards are made of, as plain integer-indexed data.

Exported as JSON with ``"format": "sadsl-compiled/1"`` (docs/compiled-format.md; JSON Schema:
``sadsl schema compiled``).  ``CompiledSpec.from_dict(c.to_dict()) == c``; reading checks
everything and recomputes every number (validate.py), writing is atomic (files.py).

>>> import sadsl
>>> c = sadsl.compile_spec(sadsl.load("specs/branching.sa"))
>>> d = c.to_dict()
>>> d["format"], d["eta"], d["potential"][0][0][0]
('sadsl-compiled/1', {'q0': 2, 'q1': 2, 'q2': 1, 'qF': 0}, 24)
>>> CompiledSpec.from_dict(d) == c
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..regions import Metric, Num, Point, Space
from ..support.arguments import Arg, arg, check_index, check_number, describe
from ..support.display import show
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_expr, format_number
from .distances import RegionDistance
from .layout import dumps
from .potential import potential_at

__all__ = ["FORMAT", "CompiledSpec", "Valuation"]

#: A valuation: variable name -> value, or the values in declaration order.
Valuation = Mapping[str, float | int | Fraction] | Sequence[float | int | Fraction]

FORMAT = "sadsl-compiled/1"


def _json_number(x: float) -> int | float | None:
    if math.isinf(x):
        return None
    return int(x) if float(x).is_integer() else float(x)


def _nested(arr: NDArray[Any]) -> Any:
    if arr.dtype.kind == "f":
        if np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
            return arr.astype(np.int64).tolist()
        return arr.tolist()
    return arr.tolist()


def _domain_value(v: int | Fraction) -> int | str:
    f = Fraction(v)
    return int(f) if f.denominator == 1 else format_number(f)


@dataclass(frozen=True, eq=False)
class CompiledSpec:
    """A compiled, normalised automaton with eta, Phi_sym and (finite int domains) dense tables.

    Locations are indexed ``0..n-1``; the accepting sink is ``accepting``; the rejecting
    sink ``rejecting`` (None when no location is dead).  Edge arrays share one index.
    ``next_table[q, v1 - lo1, v2 - lo2, ...]`` is the successor location and
    ``potential[q, ...]`` is Phi(s, q), in variable declaration order.
    """

    name: str | None
    automaton: SymbolicAutomaton = field(repr=False)
    metric: Metric
    region_distance: RegionDistance
    eta: NDArray[np.float64]
    edge_src: NDArray[np.int32]
    edge_dst: NDArray[np.int32]
    edge_guard: tuple[str, ...]
    phi_sym: NDArray[np.float64]
    accepting: int
    rejecting: int | None
    phi_rej: float
    merged: Mapping[str, str]
    next_table: NDArray[np.integer[Any]] | None = field(default=None, repr=False)
    potential: NDArray[np.float64] | None = field(default=None, repr=False)

    # -- shape ------------------------------------------------------------------------------
    @property
    def space(self) -> Space:
        return self.automaton.space

    @property
    def locations(self) -> tuple[str, ...]:
        return self.automaton.locations

    @property
    def n_locations(self) -> int:
        return self.automaton.n_locations

    @property
    def initial(self) -> int:
        return self.automaton.initial

    @property
    def variables(self) -> tuple[str, ...]:
        return self.space.names

    @property
    def dense(self) -> bool:
        return self.next_table is not None

    @property
    def eta_max(self) -> int:
        """1 + the largest finite eta (SEMANTICS.md D3.1)."""
        finite = [int(e) for e in self.eta if math.isfinite(e)]
        return 1 + max(finite, default=0)

    def location_index(self, name: str) -> int:
        return self.locations.index(name)

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, str]:
        """Jupyter shows the automaton as SVG, or a text listing without ``dot``
        (sadsl.render.notebook)."""
        shown = show("compiled", self)
        return shown if isinstance(shown, dict) else {"text/plain": repr(self)}

    # -- evaluation on valuations -------------------------------------------------------------
    def _point(self, where: str, valuation: object) -> Point:
        """The valuation as an exact point of the domain (ArgumentTypeError/ValueError).

        Plain ints (and finite floats for real variables) take a fast path: this runs on
        every step of a Gymnasium episode."""
        names = self.variables
        if isinstance(valuation, Mapping):
            if len(valuation) != len(names) or any(n not in valuation for n in names):
                missing = [n for n in names if n not in valuation]
                extra = sorted(str(k) for k in valuation if k not in names)
                parts = [f"lacks {', '.join(missing)}"] if missing else []
                parts += [f"has unknown {', '.join(extra)}"] if extra else []
                raise arg(where, "valuation").value_problem(
                    f"{' and '.join(parts)} (the variables are {', '.join(names) or 'none'})"
                )
            values = [valuation[n] for n in names]
        elif isinstance(valuation, Sequence) and not isinstance(valuation, str | bytes):
            values = list(valuation)
            if len(values) != len(names):
                raise arg(where, "valuation").value_problem(
                    f"has {len(values)} values, the spec has {len(names)}"
                )
        else:
            raise arg(where, "valuation").type_problem(
                "a mapping (variable -> value) or a sequence", valuation
            )
        pt: list[Num] = []
        for n, v, var in zip(names, values, self.space.variables, strict=True):
            kind = type(v)
            if kind is int:
                pt.append(v)
            elif kind is float and var.kind == "real" and math.isfinite(v):
                pt.append(Fraction(v))
            else:
                x = check_number(Arg(f"{where}: valuation[{n!r}]"), v, integer=var.kind == "int")
                pt.append(x if isinstance(x, int | Fraction) else Fraction(x))
        if not self.space.in_domain(tuple(pt)):
            shown = ", ".join(f"{n} = {describe(v)}" for n, v in zip(names, values, strict=True))
            raise arg(where, "valuation").value_problem(f"{shown} is outside the domain")
        return tuple(pt)

    def _location(self, where: str, q: object) -> int:
        if type(q) is int and 0 <= q < self.n_locations:
            return q
        return check_index(arg(where, "q"), q, self.n_locations, "location index")

    def step(self, q: int, valuation: Valuation) -> int:
        """delta(q, v): the successor location on reading ``valuation``."""
        where = "CompiledSpec.step"
        return self.automaton.step(self._location(where, q), self._point(where, valuation))

    def potential_at(self, q: int, valuation: Valuation) -> float:
        """Phi(s, q) at one valuation, computed exactly from the guards."""
        where = "CompiledSpec.potential_at"
        q = self._location(where, q)
        return potential_at(
            self.automaton,
            self.eta.tolist(),
            self.phi_sym.tolist(),
            self.phi_rej,
            q,
            self._point(where, valuation),
            self.metric,
        )

    # -- export -------------------------------------------------------------------------------
    def to_dict(self, *, tables: bool = True) -> dict[str, Any]:
        """Plain data in the ``sadsl-compiled/1`` format (JSON-serialisable).

        ``tables=False`` leaves out ``next`` and ``potential`` (not ``shape``): what a file
        with a ``.npz`` sidecar holds, without building the nested lists."""
        names = self.locations
        out: dict[str, Any] = {
            "format": FORMAT,
            "name": self.name,
            "metric": self.metric,
            "region_distance": self.region_distance,
            "variables": [
                {
                    "name": v.name,
                    "kind": v.kind,
                    "lo": _domain_value(v.lo),
                    "hi": _domain_value(v.hi),
                }
                for v in self.space.variables
            ],
            "regions": {name: format_expr(e) for name, e in self.automaton.region_exprs.items()},
            "locations": list(names),
            "initial": names[self.initial],
            "accepting": names[self.accepting],
            "rejecting": None if self.rejecting is None else names[self.rejecting],
            "merged": dict(self.merged),
            "eta": {n: _json_number(float(e)) for n, e in zip(names, self.eta, strict=True)},
            "eta_max": self.eta_max,
            "phi_rej": _json_number(self.phi_rej),
            "edges": [
                {
                    "src": names[int(s)],
                    "dst": names[int(d)],
                    "guard": g,
                    "phi_sym": _json_number(float(p)),
                }
                for s, d, g, p in zip(
                    self.edge_src, self.edge_dst, self.edge_guard, self.phi_sym, strict=True
                )
            ],
        }
        if self.next_table is not None and self.potential is not None:
            out["shape"] = list(self.next_table.shape)
            if tables:
                out["next"] = _nested(self.next_table)
                out["potential"] = _nested(self.potential)
        return out

    def to_json(self, indent: int | None = None) -> str:
        """JSON text: ``indent=1`` is the layout ``sadsl compile`` writes (layout.py: each
        table row on one line), ``None`` one line, another int ``json.dumps``' indentation."""
        if indent == 1:
            return dumps(self.to_dict())
        return json.dumps(self.to_dict(), indent=indent)

    # Reading and writing files (compile/files.py binds these when sadsl.compile is
    # imported: reading recompiles the automaton, which needs the compiler that builds
    # this record).  save(path, *, tables="json"|"npz", compact=False) -> files written;
    # load(path), from_dict(data), from_json(text) -> CompiledSpec, checking everything.
    save: ClassVar[Callable[..., list[Path]]]
    load: ClassVar[Callable[..., CompiledSpec]]
    from_dict: ClassVar[Callable[..., CompiledSpec]]
    from_json: ClassVar[Callable[..., CompiledSpec]]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CompiledSpec):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash((self.name, self.locations, self.edge_guard))
