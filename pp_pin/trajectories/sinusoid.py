"""A sinusoidal reference."""

from __future__ import annotations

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

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """See `Trajectory.evaluate`."""
        angle = self.frequency * t + self.phase
        c, s, w = np.cos(angle), np.sin(angle), self.frequency
        a = self.amplitude
        return self.offset + a * c, -a * w * s, -a * w * w * c

    def __repr__(self) -> str:
        return (f"Sinusoid(offset={self.offset.tolist()}, amplitude={self.amplitude.tolist()}, "
                f"frequency={self.frequency}, phase={self.phase})")
