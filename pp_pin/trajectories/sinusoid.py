"""A sinusoidal reference."""

from __future__ import annotations

import numpy as np

from .._compiled import native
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

    def compiled(self):
        """See `Trajectory.compiled`."""
        return native.Sinusoid(self.offset, self.amplitude, self.frequency, self.phase)

    def __repr__(self) -> str:
        return (
            f"Sinusoid(offset={self.offset.tolist()}, amplitude={self.amplitude.tolist()}, "
            f"frequency={self.frequency}, phase={self.phase})"
        )
