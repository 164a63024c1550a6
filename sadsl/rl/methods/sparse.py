"""``sparse``: only the task reward, d_max on entering acceptance (paper eq. sparse-reward)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .base import Method, Potentials, Settings

if TYPE_CHECKING:
    from ...compile import CompiledSpec

__all__ = ["METHOD"]


def potentials(compiled: CompiledSpec, settings: Settings) -> Potentials:
    """P = 0 everywhere."""
    import numpy as np

    return Potentials(np.zeros(compiled.n_locations), 0.0, 0.0, 0.0)


#: name, label (tables, plots), summary (--help, docs), display rank
METHOD = Method(
    "sparse",
    "sparse",
    "the task reward alone: d_max on entering acceptance",
    1,
    potentials=potentials,
)
