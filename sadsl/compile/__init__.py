"""The compiler: normalisation, eta, Phi_sym, Phi and the dense tables (SEMANTICS.md D3)."""

from .build import DENSE_LIMIT, compile_automaton, compile_spec
from .distances import RegionDistance, hausdorff
from .files import TABLE_FORMATS  # binds CompiledSpec.save/load/from_dict/from_json
from .lavaei import lavaei_potential
from .normalize import Normalized, eta_levels, normalize
from .phi_sym import phi_sym
from .tables import FORMAT, CompiledSpec

__all__ = [
    "DENSE_LIMIT",
    "FORMAT",
    "TABLE_FORMATS",
    "CompiledSpec",
    "Normalized",
    "RegionDistance",
    "compile_automaton",
    "compile_spec",
    "eta_levels",
    "hausdorff",
    "lavaei_potential",
    "normalize",
    "phi_sym",
]
