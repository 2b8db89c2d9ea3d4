"""Layer-by-layer optimisation settings (SPEC §8): one stage per layer (MF, GC, PC, DCN)."""

from __future__ import annotations

from .schema import Strict


class OptimiseConfig(Strict):
    """Stages of the layer-by-layer optimisation, in order MF, GC, PC, DCN."""
