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
        self._zero = np.zeros(self.dim)

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """See `Trajectory.evaluate`."""
        return self.value, self._zero, self._zero

    def __repr__(self) -> str:
        return f"Constant({self.value.tolist()})"
