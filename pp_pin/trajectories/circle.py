"""A circle traced at constant speed."""

from __future__ import annotations

import math

import numpy as np

from .trajectory import Trajectory


class Circle(Trajectory):
    """p(t) = centre + radius (cos(ω t + φ) u + sin(ω t + φ) v).

    The paper's path is ``Circle([0.8, 0.8, 0], 0.2, 2π, π/4)`` with u = x, v = y.

    Args:
        centre: Centre [m] (world frame).
        radius: Radius [m].
        frequency: Angular frequency ω [rad/s].
        phase: Phase φ [rad].
        u: First in-plane axis (unit vector). Default: world x.
        v: Second in-plane axis (unit vector, orthogonal to u). Default: world y.
    """

    dim = 3

    def __init__(
        self,
        centre,
        radius: float,
        frequency: float,
        phase: float = 0.0,
        u=(1.0, 0.0, 0.0),
        v=(0.0, 1.0, 0.0),
    ):
        self.centre = np.asarray(centre, dtype=float).reshape(3).copy()
        self.radius, self.frequency, self.phase = float(radius), float(frequency), float(phase)
        self.u = np.asarray(u, dtype=float).reshape(3).copy()
        self.v = np.asarray(v, dtype=float).reshape(3).copy()
        if (
            abs(self.u @ self.v) > 1e-9
            or abs(self.u @ self.u - 1) > 1e-9
            or abs(self.v @ self.v - 1) > 1e-9
        ):
            raise ValueError(
                f"circle axes u = {self.u.tolist()}, v = {self.v.tolist()} must be orthonormal"
            )
        self._axes = np.vstack([self.u, self.v])
        self._offsets = np.zeros((3, 3))
        self._offsets[0] = self.centre

    def evaluate(self, t: float) -> np.ndarray:
        """See `Trajectory.evaluate`."""
        angle = self.frequency * t + self.phase
        r, w = self.radius, self.frequency
        c, s = r * math.cos(angle), r * math.sin(angle)
        coefficients = np.array(((c, s), (-w * s, w * c), (-w * w * c, -w * w * s)))
        return self._offsets + coefficients @ self._axes

    def __repr__(self) -> str:
        return (
            f"Circle(centre={self.centre.tolist()}, radius={self.radius}, "
            f"frequency={self.frequency}, phase={self.phase})"
        )
