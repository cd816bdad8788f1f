"""``[plant.mujoco]``: MuJoCo's integrator and contact impedance."""

from __future__ import annotations

from dataclasses import dataclass

INTEGRATORS = ("implicitfast", "euler", "rk4")
"""MuJoCo's integrators the plant offers (``plant.mujoco.integrator``)."""
DEFAULT_IMPEDANCE = 0.9
"""MuJoCo's own default impedance (its ``solimp`` d_min)."""


@dataclass(frozen=True)
class MujocoSettings:
    """How MuJoCo integrates and how soft its contact is.

    Attributes:
        integrator: MuJoCo's integrator, one of `INTEGRATORS`.
        impedance: MuJoCo's constant contact impedance d (``solimp``), in [0.0001, 0.9999]
            (MuJoCo's clamp).
    """

    integrator: str = "implicitfast"
    impedance: float = DEFAULT_IMPEDANCE

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}")
        if not 0.0001 <= self.impedance <= 0.9999:
            raise ValueError(f"impedance must be in [0.0001, 0.9999], got {self.impedance!r}")
