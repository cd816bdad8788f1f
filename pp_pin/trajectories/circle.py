"""A circle traced at constant angular speed, optionally after a smooth start."""

from __future__ import annotations

import math

import numpy as np

from .._compiled import native
from .trajectory import Trajectory


class Circle(Trajectory):
    """p(t) = centre + radius (cos θ(t) u + sin θ(t) v), θ = ω t + φ.

    The paper's path is ``Circle([0.8, 0.8, 0], 0.2, 2π, π/4)`` with u = x, v = y. With a
    ``ramp_time`` T the angular speed rises from 0 to ω over [0, T] with the minimum-jerk
    law s: θ = φ + ω ∫₀ᵗ s, so the path starts at rest (then θ = φ + ω (t − T/2)).

    Args:
        centre: Centre [m] (world frame).
        radius: Radius [m].
        frequency: Angular frequency ω [rad/s].
        phase: Phase φ [rad].
        u: First in-plane axis (unit vector). Default: world x.
        v: Second in-plane axis (unit vector, orthogonal to u). Default: world y.
        ramp_time: T ≥ 0 [s], the time to reach the angular speed ω (0: from the start).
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
        ramp_time: float = 0.0,
    ):
        if not (math.isfinite(ramp_time) and ramp_time >= 0):
            raise ValueError(f"circle ramp_time must be finite and >= 0 s, got {ramp_time!r}")
        self.ramp_time = float(ramp_time)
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

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.Circle(
            self.centre, self.radius, self.frequency, self.phase, self.u, self.v, self.ramp_time
        )

    def __repr__(self) -> str:
        return (
            f"Circle(centre={self.centre.tolist()}, radius={self.radius}, "
            f"frequency={self.frequency}, phase={self.phase}, ramp_time={self.ramp_time})"
        )
