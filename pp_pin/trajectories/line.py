"""A straight line travelled with a minimum-jerk time law."""

from __future__ import annotations

from .._compiled import native
from ._quintic import endpoints, timing
from .trajectory import Trajectory


class Line(Trajectory):
    """p(t) = start + s(τ) (end − start), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t₀)/T ∈ [0, 1].

    The point rests at ``start`` until t₀, moves along the segment over [t₀, t₀ + T] with
    zero velocity and acceleration at both ends, and rests at ``end`` afterwards: p is C²
    everywhere.

    Args:
        start: Start point [m]; a vector of any dimension (or a scalar).
        end: End point [m], the same shape as ``start``.
        duration: Travel time T [s], > 0.
        start_time: Time t₀ [s] at which the motion starts.
    """

    def __init__(self, start, end, duration: float, start_time: float = 0.0):
        self.start, self.end = endpoints(start, end, ("start", "end"), "Line")
        self.start_time, self.duration = timing(
            start_time, duration, ("start_time", "duration"), "Line"
        )
        self.dim = self.start.size

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.MinimumJerkRamp(self.start, self.end, self.start_time, self.duration)

    def __repr__(self) -> str:
        return (
            f"Line(start={self.start.tolist()}, end={self.end.tolist()}, "
            f"duration={self.duration}, start_time={self.start_time})"
        )
