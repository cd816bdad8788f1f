"""A constant reference."""

from __future__ import annotations

import numpy as np

from .trajectory import Trajectory


class Constant(Trajectory):
    """r(t) = value.

    Args:
        value: The constant [unit of the reference]; a scalar or a vector.
    """

    def __init__(self, value):
        self.value = np.atleast_1d(np.asarray(value, dtype=float)).copy()
        self.dim = self.value.size

    def evaluate(self, t: float) -> np.ndarray:
        """See `Trajectory.evaluate`."""
        out = np.zeros((3, self.dim))
        out[0] = self.value
        return out

    def __repr__(self) -> str:
        return f"Constant({self.value.tolist()})"
