"""A sinusoidal reference."""

from __future__ import annotations

import math

import numpy as np

from .trajectory import Trajectory


class Sinusoid(Trajectory):
    """r(t) = offset + amplitude cos(ω t + φ), element-wise.

    The paper's force reference is ``Sinusoid(offset=3, amplitude=-2, frequency=1)``.

    Args:
        offset: Mean value [unit of the reference].
        amplitude: Amplitude [unit of the reference].
        frequency: Angular frequency ω [rad/s].
        phase: Phase φ [rad].
    """

    def __init__(self, offset, amplitude, frequency: float, phase: float = 0.0):
        self.offset = np.atleast_1d(np.asarray(offset, dtype=float)).copy()
        self.amplitude = np.broadcast_to(np.asarray(amplitude, float), self.offset.shape).copy()
        self.frequency = float(frequency)
        self.phase = float(phase)
        self.dim = self.offset.size
        self._offsets = np.zeros((3, self.dim))
        self._offsets[0] = self.offset

    def evaluate(self, t: float) -> np.ndarray:
        """See `Trajectory.evaluate`."""
        angle = self.frequency * t + self.phase
        c, s, w = math.cos(angle), math.sin(angle), self.frequency
        return np.array(((c,), (-w * s,), (-w * w * c,))) * self.amplitude + self._offsets

    def __repr__(self) -> str:
        return (
            f"Sinusoid(offset={self.offset.tolist()}, amplitude={self.amplitude.tolist()}, "
            f"frequency={self.frequency}, phase={self.phase})"
        )
