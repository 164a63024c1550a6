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


METHOD = Method(
    name="sparse",
    label="sparse",
    summary="the task reward alone: d_max on entering acceptance",
    rank=1,
    potentials=potentials,
)
