"""Coulomb friction, regularised by a hyperbolic tangent."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._compiled import native
from ..exceptions import InfeasibleSpecificationError
from .friction_law import FrictionLaw


@dataclass(frozen=True)
class CoulombFriction(FrictionLaw):
    """F_t = −μ f tanh(‖v‖/v_s) v/‖v‖.

    The tanh makes the law smooth through v = 0 (it behaves like a viscous law of slope
    μ f / v_s below the slip velocity v_s and like Coulomb friction of magnitude μ f above
    it), which an error-controlled integrator needs. It has no stiction.

    Attributes:
        mu: Friction coefficient μ ≥ 0.
        slip_velocity: Regularisation velocity v_s > 0 [m/s].
    """

    mu: float
    slip_velocity: float = 1e-3

    def __post_init__(self) -> None:
        if not self.mu >= 0:
            raise InfeasibleSpecificationError(
                f"friction coefficient mu must be >= 0, got {self.mu}"
            )
        if not self.slip_velocity > 0:
            raise InfeasibleSpecificationError(
                f"friction slip_velocity must be > 0 m/s, got {self.slip_velocity}"
            )

    def _compile(self) -> native.FrictionLaw:
        """See `FrictionLaw._compile`."""
        return native.CoulombFriction(self.mu, self.slip_velocity)

    def force(self, normal_force: float, slip_velocity: np.ndarray) -> np.ndarray:
        """See `FrictionLaw.force`."""
        return self.native.force(normal_force, np.asarray(slip_velocity, dtype=float))

    def slope(self, normal_force: float) -> float:
        """See `FrictionLaw.slope`: μ f / v_s."""
        return self.mu * normal_force / self.slip_velocity
