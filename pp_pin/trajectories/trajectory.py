"""The base class of desired trajectories."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Trajectory(ABC):
    """A smooth reference r(t) ∈ Rᵈ with analytic ṙ(t) and r̈(t)."""

    dim: int

    @abstractmethod
    def evaluate(self, t: float) -> np.ndarray:
        """Value, first and second time derivative at ``t`` [s], the rows of a (3, dim) array.

        ``r, dr, ddr = trajectory.evaluate(t)`` unpacks them.
        """

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Values at several times, shape (len(times), dim)."""
        return np.array([self.evaluate(float(t))[0] for t in times])
