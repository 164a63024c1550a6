"""``symbolic``: the paper's shaping with the symbolic potential Phi(s, q) (paper eq. 5)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import Method, Potentials, Settings

if TYPE_CHECKING:
    from ...compile import CompiledSpec

__all__ = ["METHOD"]


def potentials(compiled: CompiledSpec, settings: Settings) -> Potentials:
    """P = Phi(s, q) (paper eq. true-potential), P_acc = Phi(q_F) = 0, largest Phi_rej;
    with ``potential = "authors"`` the code's Phi (SEMANTICS.md D3.5, P4), which is d_max
    at the accepting and the rejecting sinks."""
    import numpy as np

    zeros = np.zeros(compiled.n_locations)
    if settings.potential == "authors":
        cap = float(settings.d_max)
        return Potentials(zeros, 1.0, cap, cap, authors_cap=cap)
    return Potentials(zeros, 1.0, 0.0, float(compiled.phi_rej))


#: name, label (tables, plots), summary (--help, docs), display rank
METHOD = Method(
    "symbolic",
    "symbolic (ours)",
    "the paper's symbolic potential Phi(s, q) (eta, Phi_sym, vpd)",
    0,
    potentials=potentials,
)
