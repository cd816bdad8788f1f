"""Hunt–Crossley contact: a power law with penetration-proportional damping."""

from __future__ import annotations

from dataclasses import dataclass

from .._compiled import native
from ..exceptions import InfeasibleSpecificationError
from .power_law import PowerLaw


@dataclass(frozen=True)
class HuntCrossley(PowerLaw):
    """f = max(0, k χⁿ (1 + d χ̇)) for χ > 0 (Hunt & Crossley, 1975).

    The damping vanishes with the penetration, so the force is continuous at impact; the
    clamp at 0 keeps the surface from pulling on a fast-retracting tip. The static
    penetration (`penetration`) is the power law's.

    Attributes:
        stiffness_coefficient: k [N/mⁿ].
        exponent: n ≥ 1.
        damping_coefficient: d ≥ 0 [s/m].
    """

    damping_coefficient: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.damping_coefficient >= 0:
            raise InfeasibleSpecificationError(
                f"Hunt-Crossley damping d must be >= 0, got {self.damping_coefficient}"
            )

    def _compile(self) -> native.NormalForceLaw:
        """The compiled law (with its derivatives: src/native/contact.cpp)."""
        return native.HuntCrossley(
            self.stiffness_coefficient, self.exponent, self.damping_coefficient
        )
