"""Viscous tangential friction."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._compiled import native
from ..exceptions import InfeasibleSpecificationError
from .friction_law import FrictionLaw


@dataclass(frozen=True)
class ViscousFriction(FrictionLaw):
    """F_t = −b v, independent of the normal force.

    Attributes:
        coefficient: b ≥ 0 [N s/m].
    """

    coefficient: float

    def __post_init__(self) -> None:
        if not self.coefficient >= 0:
            raise InfeasibleSpecificationError(
                f"viscous friction coefficient must be >= 0 N s/m, got {self.coefficient}"
            )

    def _compile(self) -> native.FrictionLaw:
        """See `FrictionLaw._compile`."""
        return native.ViscousFriction(self.coefficient)

    def force(self, normal_force: float, slip_velocity: np.ndarray) -> np.ndarray:
        """See `FrictionLaw.force`."""
        return self.native.force(normal_force, np.asarray(slip_velocity, dtype=float))

    def slope(self, normal_force: float) -> float:
        """See `FrictionLaw.slope`: b."""
        return self.coefficient
