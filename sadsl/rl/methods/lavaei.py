"""``lavaei``: the automaton potential of Lavaei et al. 2020 (paper eq. lavaei-pot, D4.3)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import Method, Potentials

if TYPE_CHECKING:
    from ...compile import CompiledSpec
    from ..tasks import TrainConfig

__all__ = ["METHOD"]


def potentials(compiled: CompiledSpec, train: TrainConfig) -> Potentials:
    """P = -Phi_kappa(q) (progress orientation flipped to a distance), P_acc = -1; the
    largest value is the dead locations' -Phi_kappa (eta capped at eta_max)."""
    import numpy as np

    from ...compile import lavaei_potential

    per_loc = -lavaei_potential(compiled.eta, compiled.initial, train.kappa)
    dead = -lavaei_potential(np.append(compiled.eta, np.inf), compiled.initial, train.kappa)
    per_loc = np.ascontiguousarray(per_loc, dtype=np.float64)
    return Potentials(per_loc, 0.0, float(per_loc[compiled.accepting]), float(dead[-1]))


METHOD = Method(
    name="lavaei",
    label="Lavaei et al. 2020",
    summary="the automaton potential of Lavaei et al. 2020 (eta levels, kappa)",
    rank=2,
    potentials=potentials,
)
