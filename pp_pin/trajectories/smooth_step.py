"""A step from one value to another, smoothed by a minimum-jerk ramp."""

from __future__ import annotations

import numpy as np

from ._quintic import endpoints, minimum_jerk, timing
from .trajectory import Trajectory


class SmoothStep(Trajectory):
    """r(t) = before + s(τ) (after − before), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t₀)/T ∈ [0, 1].

    A step a prescribed-performance controller can follow: the force loop needs ḟ_d and
    f̈_d, so the step is a C² ramp over [t₀, t₀ + T] rather than a jump.

    Args:
        before: Value before the step [unit of the reference]; a scalar or a vector.
        after: Value after the step, the same shape as ``before``.
        time: Time t₀ [s] at which the ramp starts.
        duration: Ramp duration T [s], > 0.
    """

    def __init__(self, before, after, time: float, duration: float):
        self.before, self.after = endpoints(before, after, ("before", "after"), "SmoothStep")
        self.time, self.duration = timing(time, duration, ("time", "duration"), "SmoothStep")
        self.dim = self.before.size
        self._delta = self.after - self.before
        self._offsets = np.zeros((3, self.dim))
        self._offsets[0] = self.before

    def evaluate(self, t: float) -> np.ndarray:
        """See `Trajectory.evaluate`."""
        s, ds, dds = minimum_jerk(t, self.time, self.duration)
        return np.array(((s,), (ds,), (dds,))) * self._delta + self._offsets

    def __repr__(self) -> str:
        return (
            f"SmoothStep(before={self.before.tolist()}, after={self.after.tolist()}, "
            f"time={self.time}, duration={self.duration})"
        )
