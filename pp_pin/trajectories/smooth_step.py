"""A step from one value to another, smoothed by a minimum-jerk ramp."""

from __future__ import annotations

from .._compiled import native
from ._quintic import endpoints, timing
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

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.MinimumJerkRamp(self.before, self.after, self.time, self.duration)

    def __repr__(self) -> str:
        return (
            f"SmoothStep(before={self.before.tolist()}, after={self.after.tolist()}, "
            f"time={self.time}, duration={self.duration})"
        )
