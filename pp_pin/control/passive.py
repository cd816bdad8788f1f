"""A controller that applies no torque (for tests and free-fall checks)."""

from __future__ import annotations

import numpy as np

from .controller import Controller


class PassiveController(Controller):
    """u = 0.

    Args:
        nv: Number of joints.
    """

    def __init__(self, nv: int):
        self._zero = np.zeros(nv)

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """See `Controller.torque`."""
        return self._zero.copy()
