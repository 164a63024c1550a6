"""``lavaei``: the automaton potential of Lavaei et al. 2020 (paper eq. lavaei-pot, D4.3)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...support.values import MAGNITUDE
from .base import Constant, Method, Potentials, Settings

if TYPE_CHECKING:
    from ...compile import CompiledSpec

__all__ = ["KAPPA", "METHOD"]

#: kappa of Phi_kappa(q) (paper eq. lavaei-pot)
KAPPA = Constant("kappa", 0.5, MAGNITUDE, "the Lavaei potential's constant")


def potentials(compiled: CompiledSpec, settings: Settings) -> Potentials:
    """P = -Phi_kappa(q) (progress orientation flipped to a distance), P_acc = -1; the
    largest value is the dead locations' -Phi_kappa (eta capped at eta_max)."""
    import numpy as np

    from ...compile import lavaei_potential

    kappa = KAPPA.of(settings)
    per_loc = -lavaei_potential(compiled.eta, compiled.initial, kappa)
    dead = -lavaei_potential(np.append(compiled.eta, np.inf), compiled.initial, kappa)
    per_loc = np.ascontiguousarray(per_loc, dtype=np.float64)
    return Potentials(per_loc, 0.0, float(per_loc[compiled.accepting]), float(dead[-1]))


#: name, label (tables, plots), summary (--help, docs), display rank
METHOD = Method(
    "lavaei",
    "Lavaei et al. 2020",
    "the automaton potential of Lavaei et al. 2020 (eta levels, kappa)",
    2,
    potentials=potentials,
    constants=(KAPPA,),
)
