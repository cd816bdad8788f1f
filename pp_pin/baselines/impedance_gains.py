"""Gains of the Cartesian impedance controller with force feed-forward."""

from __future__ import annotations

from dataclasses import dataclass

from ._validate import check_gain


@dataclass(frozen=True)
class ImpedanceGains:
    """Gains of `ImpedanceController`.

    Attributes:
        stiffness: K > 0 along both tangent axes of the plane [N/m].
        damping: D > 0 along both tangent axes [N s/m].
        normal_damping: D_n ≥ 0 on the tip's velocity along the normal [N s/m].
        joint_damping: D_q ≥ 0 on every joint velocity (damps the null space) [N m s/rad].
    """

    stiffness: float
    damping: float
    normal_damping: float = 0.0
    joint_damping: float = 0.0

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping"):
            check_gain("impedance", name, getattr(self, name), positive=True)
        for name in ("normal_damping", "joint_damping"):
            check_gain("impedance", name, getattr(self, name))

    @classmethod
    def paper_arm(cls) -> ImpedanceGains:
        """Gains tuned by hand once for the paper's 3-DOF arm and its circle (see README)."""
        return cls(stiffness=3000.0, damping=110.0, normal_damping=300.0)
