"""Which plane of a spec's dense tables a heatmap shows: two int variables, the rest fixed.

A spec over ``x`` and ``y`` is drawn as it is (``x`` the row when the names are x and y).
A spec over more variables is drawn on the plane of two of them (``axes``, default the
first two) with every other variable held at a value (``at``), e.g. Taxi's potential over
the taxi's position for one passenger and destination.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..compile import CompiledSpec
from ..errors import NotApplicableError
from ..regions import Box
from ..support.arguments import arg

__all__ = ["Plane", "plane", "plane_axes"]

_WHERE = "sadsl.plot_potential"


@dataclass(frozen=True)
class Plane:
    """Variable indices of the rows and columns, and the values of the others."""

    row: int
    col: int
    fixed: Mapping[int, int]
    names: tuple[str, ...]

    def index(self, compiled: CompiledSpec) -> tuple[slice | int, ...]:
        """The index of the plane in a ``[q]`` slice of the dense tables."""
        variables = compiled.space.variables
        return tuple(
            slice(None) if i in (self.row, self.col) else self.fixed[i] - int(v.lo)
            for i, v in enumerate(variables)
        )

    def project(self, box: Box) -> tuple[object, object] | None:
        """(row interval, column interval) of a box that meets the plane, else None."""
        for i, value in self.fixed.items():
            iv = box[i]
            if not iv.lo <= value <= iv.hi:
                return None
        return box[self.row], box[self.col]

    @property
    def caption(self) -> str:
        """``"at passenger = 0, destination = 1"`` (empty for a two-variable spec)."""
        parts = [f"{self.names[i]} = {v}" for i, v in sorted(self.fixed.items())]
        return ("at " + ", ".join(parts)) if parts else ""


def plane(
    compiled: CompiledSpec, axes: Sequence[str] | None = None, at: Mapping[str, int] | None = None
) -> Plane:
    """The plane to draw; raises NotApplicableError (E701, E704) or a C09x argument error."""
    variables = compiled.space.variables
    names = tuple(v.name for v in variables)
    kinds = ", ".join(f"{v.name} : {v.kind}" for v in variables) or "no variables"
    if len(variables) < 2 or not compiled.space.finite_int:
        raise NotApplicableError.single(
            "E701",
            f"a potential heatmap needs two or more int variables; the spec has {kinds}",
            None,
            "draw the automaton instead (sadsl viz SPEC -o OUT.svg, without --potential)",
        )
    if compiled.potential is None:
        raise NotApplicableError.single(
            "E704",
            "the spec was compiled without its dense potential table",
            None,
            "compile with dense tables (compile_spec(spec, dense=True))",
        )
    pair = plane_axes(compiled, axes)
    given = dict(at or {})
    b = arg(_WHERE, "at")
    fixed: dict[int, int] = {}
    for i, v in enumerate(variables):
        if i in pair:
            continue
        if v.name not in given:
            raise b.value_problem(
                f"gives no value for {v.name!r}: the heatmap shows the plane of "
                f"{names[pair[0]]} and {names[pair[1]]} at fixed values of the others"
            )
        value = given.pop(v.name)
        if isinstance(value, bool) or not isinstance(value, int) or not v.lo <= value <= v.hi:
            raise b.value_problem(
                f"gives {v.name} = {value!r}, which is not an integer in [{v.lo}, {v.hi}]"
            )
        fixed[i] = value
    if given:
        raise b.value_problem(f"names {sorted(given)[0]!r}, which is not a variable off the plane")
    return Plane(pair[0], pair[1], fixed, names)


def plane_axes(compiled: CompiledSpec, axes: Sequence[str] | None = None) -> tuple[int, int]:
    """(row, column) variable indices: ``axes`` by name, else the first two (``x`` is the
    row when the variables are y and x)."""
    names = [v.name for v in compiled.space.variables]
    if axes is None:
        return (1, 0) if names == ["y", "x"] else (0, 1)
    a = arg(_WHERE, "axes")
    if isinstance(axes, str) or len(axes) != 2 or len(set(axes)) != 2:
        raise a.type_problem("two different variable names (row, column)", axes)
    unknown = [n for n in axes if n not in names]
    if unknown:
        raise a.value_problem(f"names {unknown[0]!r}, which is not a variable of the spec")
    return names.index(axes[0]), names.index(axes[1])
