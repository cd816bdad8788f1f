"""Joint position encoders and the velocity the controller receives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._compiled import CompiledObject, native
from ..exceptions import InfeasibleSpecificationError
from ._checks import check_number

VELOCITY_SOURCES = ("measured", "difference")


@dataclass(frozen=True)
class JointEncoders:
    """Quantised, noisy joint positions and velocities.

    q_m = resolution · round((q + noise) / resolution). The velocity is either ``"measured"``
    (q̇ + white noise, a velocity sensor or the drive's own estimate) or ``"difference"``
    ((q_m,k − q_m,k−1) / T_s, from the quantised positions; the first sample is q̇(0)).

    Attributes:
        resolution: Quantisation step [rad] (0: none). 2π/2¹⁸ ≈ 2.4e-5 rad by default.
        noise_std: Position noise [rad].
        velocity_noise_std: Velocity noise [rad/s] (``"measured"`` only).
        velocity: ``"measured"`` or ``"difference"``.
        seed: Seed of the noise draws.
    """

    resolution: float = 2 * np.pi / 2**18
    noise_std: float = 0.0
    velocity_noise_std: float = 1e-3
    velocity: str = "measured"
    seed: int = 1

    def __post_init__(self) -> None:
        for name in ("resolution", "noise_std", "velocity_noise_std"):
            check_number("joint encoders", name, getattr(self, name))
        if self.velocity not in VELOCITY_SOURCES:
            raise InfeasibleSpecificationError(
                f"joint encoders velocity must be one of {', '.join(VELOCITY_SOURCES)}, "
                f"got {self.velocity!r}"
            )

    @classmethod
    def ideal(cls) -> JointEncoders:
        """Exact positions and velocities."""
        return cls(resolution=0.0, velocity_noise_std=0.0)

    def settings(self) -> native.EncoderSettings:
        """The compiled channel's settings."""
        return native.EncoderSettings(
            resolution=float(self.resolution),
            noise_std=float(self.noise_std),
            velocity_noise_std=float(self.velocity_noise_std),
            difference=self.velocity == "difference",
        )

    def sampled_draws(self, reads: int, nq: int, nv: int) -> native.EncoderDraws:
        """The settings and the draws of a run of ``reads`` samples."""
        return native.EncoderDraws(self.settings(), self.draws(reads, nq, nv))

    def draws(
        self, reads: int, nq: int, nv: int, rng: np.random.Generator | None = None
    ) -> np.ndarray:
        """The noise draws of ``reads`` samples, one row each.

        A row holds nq position draws (with position noise), then nv velocity draws (with
        velocity noise on measured velocities), in the order of the encoders' random stream
        (seeded by `seed`, or ``rng``).
        """
        rng = np.random.default_rng(self.seed) if rng is None else rng
        width = self.settings().draws(nq, nv)
        return rng.standard_normal((reads, width)) if width else np.zeros((reads, 0))

    def channel(self, period: float) -> EncoderChannel:
        """A reader for one run sampled every ``period`` [s]."""
        return EncoderChannel(self, period)


class EncoderChannel(CompiledObject):
    """The state of `JointEncoders` during one run."""

    def __init__(self, encoders: JointEncoders, period: float):
        self.encoders, self.period = encoders, period
        self._rng = np.random.default_rng(encoders.seed)

    def _compile(self) -> native.EncoderChannel:
        """The compiled channel (it holds the last position, for differences)."""
        return native.EncoderChannel(self.encoders.settings(), self.period)

    def read(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The measured (q [rad], q̇ [rad/s]) of the true state."""
        noise = self.encoders.draws(1, q.size, dq.size, self._rng)[0]
        return self.native.read(q, dq, noise)
