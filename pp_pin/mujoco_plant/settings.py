"""``[plant.mujoco]``: MuJoCo's integrator and contact impedance."""

from __future__ import annotations

from dataclasses import dataclass

INTEGRATORS = ("implicitfast", "euler", "rk4")
"""MuJoCo's integrators the plant offers (``plant.mujoco.integrator``)."""
MIN_IMPEDANCE, MAX_IMPEDANCE = 0.0001, 0.9999
"""MuJoCo's clamp of the impedance d (mjMINIMP, mjMAXIMP)."""
DEFAULT_IMPEDANCE = MIN_IMPEDANCE
"""The contact closest to pp_pin's: a force that follows the penetration, not the loads
(`pp_pin.mujoco_plant.contact_mapping`). MuJoCo's own default, 0.9, is a near-rigid contact."""


@dataclass(frozen=True)
class MujocoSettings:
    """How MuJoCo integrates and how soft its contact is.

    Attributes:
        integrator: MuJoCo's integrator, one of `INTEGRATORS`.
        impedance: MuJoCo's constant contact impedance d (``solimp``), in [0.0001, 0.9999]
            (MuJoCo's clamp): the share of a change of the applied forces that the contact
            force takes up at once.
    """

    integrator: str = "implicitfast"
    impedance: float = DEFAULT_IMPEDANCE

    def __post_init__(self) -> None:
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}")
        if not MIN_IMPEDANCE <= self.impedance <= MAX_IMPEDANCE:
            raise ValueError(
                f"impedance must be in [{MIN_IMPEDANCE}, {MAX_IMPEDANCE}], got {self.impedance!r}"
            )
