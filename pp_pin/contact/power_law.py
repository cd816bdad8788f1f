"""Power-law (Hertz-type) contact: f = k χⁿ."""

from __future__ import annotations

from dataclasses import dataclass

from .._compiled import native
from ..exceptions import InfeasibleSpecificationError
from .normal_force_law import NormalForceLaw


@dataclass(frozen=True)
class PowerLaw(NormalForceLaw):
    """f = k χⁿ for χ > 0: Hertz (n = 3/2), quadratic (n = 2) or linear (n = 1).

    Attributes:
        stiffness_coefficient: k [N/mⁿ].
        exponent: n ≥ 1 (n = 1 is a linear spring; n > 1 is C¹ at χ = 0).
    """

    stiffness_coefficient: float
    exponent: float = 1.5

    def __post_init__(self) -> None:
        if not self.stiffness_coefficient > 0:
            raise InfeasibleSpecificationError(
                f"contact stiffness k must be > 0, got {self.stiffness_coefficient}"
            )
        if not self.exponent >= 1:
            raise InfeasibleSpecificationError(
                f"power-law exponent n must be >= 1, got {self.exponent}"
            )

    def _compile(self) -> native.NormalForceLaw:
        """The compiled law (with its derivatives: src/native/contact.cpp)."""
        return native.PowerLaw(self.stiffness_coefficient, self.exponent)

    def force(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.force`."""
        return self.native.force(chi, chi_dot)

    def stiffness(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.stiffness`."""
        return self.native.stiffness(chi, chi_dot)

    def damping(self, chi: float, chi_dot: float = 0.0) -> float:
        """See `NormalForceLaw.damping`."""
        return self.native.damping(chi, chi_dot)

    def penetration(self, force: float) -> float:
        """See `NormalForceLaw.penetration`."""
        if not force > 0:
            raise InfeasibleSpecificationError(f"a contact force must be > 0 N, got {force}")
        return (force / self.stiffness_coefficient) ** (1.0 / self.exponent)
