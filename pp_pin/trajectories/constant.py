"""A constant reference."""

from __future__ import annotations

import numpy as np

from .._compiled import native
from .trajectory import Trajectory


class Constant(Trajectory):
    """r(t) = value.

    Args:
        value: The constant [unit of the reference]; a scalar or a vector.
    """

    def __init__(self, value):
        self.value = np.atleast_1d(np.asarray(value, dtype=float)).copy()
        self.dim = self.value.size

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.Constant(self.value)

    def __repr__(self) -> str:
        return f"Constant({self.value.tolist()})"
