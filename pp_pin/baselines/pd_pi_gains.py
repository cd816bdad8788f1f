"""Gains of the parallel force/position controller (PD on position, PI on force)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._validate import check_gain


@dataclass(frozen=True)
class PDPIGains:
    """Gains of `ParallelForcePositionController`.

    Attributes:
        position_stiffness: K_p > 0 along both tangent axes of the plane [N/m].
        position_damping: K_d > 0 along both tangent axes [N s/m].
        force_gain: k_P ≥ 0, proportional gain on the force error [N/N].
        force_integral_gain: k_I ≥ 0, integral gain on the force error [1/s].
        normal_damping: D_n ≥ 0 on the tip's velocity along the normal [N s/m].
        joint_damping: D_q ≥ 0 on every joint velocity (damps the null space) [N m s/rad].
        integral_period: h > 0, the force integrator advances at t = k h [s].
        integral_limit: Bound on |k_I ∫ e_f dt| (anti-windup) [N]; inf for none.
    """

    position_stiffness: float
    position_damping: float
    force_gain: float
    force_integral_gain: float
    normal_damping: float = 0.0
    joint_damping: float = 0.0
    integral_period: float = 1e-3
    integral_limit: float = math.inf

    def __post_init__(self) -> None:
        for name in ("position_stiffness", "position_damping", "integral_period"):
            check_gain("pd_pi", name, getattr(self, name), positive=True)
        for name in ("force_gain", "force_integral_gain", "normal_damping", "joint_damping"):
            check_gain("pd_pi", name, getattr(self, name))
        check_gain("pd_pi", "integral_limit", self.integral_limit, positive=True, infinite=True)

    @classmethod
    def paper_arm(cls) -> PDPIGains:
        """Gains tuned by hand once for the paper's 3-DOF arm and its circle (see README)."""
        return cls(
            position_stiffness=3000.0,
            position_damping=110.0,
            force_gain=10.0,
            force_integral_gain=100.0,
            normal_damping=300.0,
        )
