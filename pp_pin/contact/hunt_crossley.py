"""Hunt–Crossley contact: a power law with penetration-proportional damping."""

from __future__ import annotations

from dataclasses import dataclass

from ..exceptions import InfeasibleSpecificationError
from .normal_force_law import NormalForceLaw


@dataclass(frozen=True)
class HuntCrossley(NormalForceLaw):
    """f = max(0, k χⁿ (1 + d χ̇)) for χ > 0 (Hunt & Crossley, 1975).

    The damping vanishes with the penetration, so the force is continuous at impact; the
    clamp at 0 keeps the surface from pulling on a fast-retracting tip.

    Attributes:
        stiffness_coefficient: k [N/mⁿ].
        exponent: n ≥ 1.
        damping_coefficient: d ≥ 0 [s/m].
    """

    stiffness_coefficient: float
    exponent: float = 1.5
    damping_coefficient: float = 0.0

    def __post_init__(self) -> None:
        if not self.stiffness_coefficient > 0:
            raise InfeasibleSpecificationError(
                f"contact stiffness k must be > 0, got {self.stiffness_coefficient}"
            )
        if not self.exponent >= 1:
            raise InfeasibleSpecificationError(
                f"Hunt-Crossley exponent n must be >= 1, got {self.exponent}"
            )
        if not self.damping_coefficient >= 0:
            raise InfeasibleSpecificationError(
                f"Hunt-Crossley damping d must be >= 0, got {self.damping_coefficient}"
            )

    def _active(self, chi: float, chi_dot: float) -> bool:
        return chi > 0 and 1.0 + self.damping_coefficient * chi_dot > 0

    def force(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.force`."""
        if not self._active(chi, chi_dot):
            return 0.0
        k, n, d = self.stiffness_coefficient, self.exponent, self.damping_coefficient
        return k * chi**n * (1.0 + d * chi_dot)

    def stiffness(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.stiffness`."""
        if not self._active(chi, chi_dot):
            return 0.0
        k, n, d = self.stiffness_coefficient, self.exponent, self.damping_coefficient
        return k * n * chi ** (n - 1) * (1.0 + d * chi_dot)

    def damping(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.damping`."""
        if not self._active(chi, chi_dot):
            return 0.0
        return self.stiffness_coefficient * chi**self.exponent * self.damping_coefficient

    def penetration(self, force: float) -> float:
        """See `NormalForceLaw.penetration`."""
        if not force > 0:
            raise InfeasibleSpecificationError(f"a contact force must be > 0 N, got {force}")
        return (force / self.stiffness_coefficient) ** (1.0 / self.exponent)
