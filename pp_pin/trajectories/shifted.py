"""A reference moved by a constant offset."""

from __future__ import annotations

import numpy as np

from .._compiled import native
from .trajectory import Trajectory


class Shifted(Trajectory):
    """r(t) = base(t) + offset: e.g. a path given relative to the tip's initial position.

    Args:
        base: The reference to move.
        offset: The constant offset [unit of the reference], shape (base.dim,).
    """

    def __init__(self, base: Trajectory, offset):
        self.base = base
        self.dim = base.dim
        self.offset = np.asarray(offset, dtype=float).reshape(self.dim).copy()

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.Shifted(self.base.native, self.offset)

    def __repr__(self) -> str:
        return f"Shifted({self.base!r}, offset={self.offset.tolist()})"
