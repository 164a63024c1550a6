"""The automaton potential of Lavaei et al. 2020 (paper eq. (lavaei-pot); SEMANTICS.md D4.3).

    Phi_k(q) = 1                                            if eta(q) = 0
    Phi_k(q) = kappa * (etab(q) - eta(q_init)) / (1 - eta_max)   if eta(q) > 0

with ``etab = min(eta, eta_max)`` so dead locations get a finite value.  The orientation
is "progress": the shaped reward is ``R + Phi_k(q') - Phi_k(q)``.  kappa's default (0.5)
belongs to the method, :data:`sadsl.rl.methods.lavaei.KAPPA`.

>>> import numpy as np
>>> [round(float(v), 4) + 0.0 for v in lavaei_potential(np.array([3.0, 2.0, 1.0, 0.0]), 0, 0.5)]
[0.0, 0.1667, 0.3333, 1.0]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["lavaei_potential"]


def lavaei_potential(eta: NDArray[np.float64], initial: int, kappa: float) -> NDArray[np.float64]:
    """Phi_kappa per location, from the eta levels (inf for dead locations)."""
    finite = eta[np.isfinite(eta)]
    eta_max = 1.0 + (float(finite.max()) if finite.size else 0.0)
    capped = np.minimum(eta, eta_max)
    out = np.zeros_like(eta, dtype=np.float64)
    if eta_max != 1.0:
        out = kappa * (capped - eta[initial]) / (1.0 - eta_max)
    out[eta == 0] = 1.0
    return out
