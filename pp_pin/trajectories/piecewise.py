"""A reference through breakpoints, each interval a minimum-jerk ramp."""

from __future__ import annotations

import math

import numpy as np

from .._compiled import native
from .trajectory import Trajectory


class Piecewise(Trajectory):
    """r(t) = r_k + s(τ) (r_{k+1} − r_k) on [t_k, t_{k+1}], s(τ) = 10τ³ − 15τ⁴ + 6τ⁵.

    The reference rests at every breakpoint (ṙ = r̈ = 0 there), so it is C² everywhere,
    as the controller needs (p̈_d and ḟ_d enter its law), and between two breakpoints it
    stays between their values: a profile of positive forces stays positive. Before the
    first breakpoint it holds the first value, after the last the last value. A hold is
    two breakpoints with the same value.

    Args:
        times: Breakpoint times t_k [s], at least 2, strictly increasing, finite.
        values: The reference r_k at each breakpoint [unit of the reference]: one number
            per breakpoint (a scalar reference) or one vector each, all of the same size.
    """

    def __init__(self, times, values):
        times = [float(t) for t in times]
        if len(times) < 2:
            raise ValueError(f"piecewise needs at least 2 breakpoint times, got {len(times)}")
        if not all(math.isfinite(t) for t in times):
            raise ValueError(f"piecewise times must be finite [s], got {times}")
        steps = [b - a for a, b in zip(times, times[1:])]
        if not all(step > 0 for step in steps):
            k = next(i for i, step in enumerate(steps) if not step > 0)
            raise ValueError(
                f"piecewise times must be strictly increasing, got times[{k}] = {times[k]} s "
                f"and times[{k + 1}] = {times[k + 1]} s"
            )
        try:
            points = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(
                f"piecewise values must be numbers or vectors of the same size, got {values!r}"
            ) from None
        if points.ndim == 1:
            points = points[:, None]
        if points.ndim != 2 or points.shape[0] != len(times):
            raise ValueError(
                f"piecewise needs one value per breakpoint time ({len(times)}), "
                f"got {points.shape[0] if points.ndim else 0}"
            )
        if not np.all(np.isfinite(points)):
            raise ValueError(f"piecewise values must be finite, got {points.tolist()}")
        self.times = np.array(times)
        self.values = points.copy()
        self.dim = points.shape[1]

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.Piecewise(self.times.tolist(), self.values)

    def __repr__(self) -> str:
        values = self.values.ravel() if self.dim == 1 else self.values
        return f"Piecewise(times={self.times.tolist()}, values={values.tolist()})"
