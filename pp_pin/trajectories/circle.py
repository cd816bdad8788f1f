"""A circle traced at constant speed."""

from __future__ import annotations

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

    def __init__(self, centre, radius: float, frequency: float, phase: float = 0.0,
                 u=(1.0, 0.0, 0.0), v=(0.0, 1.0, 0.0)):
        self.centre = np.asarray(centre, dtype=float).reshape(3).copy()
        self.radius, self.frequency, self.phase = float(radius), float(frequency), float(phase)
        self.u = np.asarray(u, dtype=float).reshape(3).copy()
        self.v = np.asarray(v, dtype=float).reshape(3).copy()
        if abs(self.u @ self.v) > 1e-9 or abs(self.u @ self.u - 1) > 1e-9 \
                or abs(self.v @ self.v - 1) > 1e-9:
            raise ValueError(f"circle axes u = {self.u.tolist()}, v = {self.v.tolist()} "
                             "must be orthonormal")

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """See `Trajectory.evaluate`."""
        angle = self.frequency * t + self.phase
        c, s = np.cos(angle), np.sin(angle)
        r, w = self.radius, self.frequency
        radial = c * self.u + s * self.v
        return (self.centre + r * radial, r * w * (-s * self.u + c * self.v),
                -r * w * w * radial)

    def __repr__(self) -> str:
        return (f"Circle(centre={self.centre.tolist()}, radius={self.radius}, "
                f"frequency={self.frequency}, phase={self.phase})")
