"""The base class of friction laws."""

from __future__ import annotations

import weakref
from abc import ABC, abstractmethod

import numpy as np

from .._compiled import CompiledObject, native


class FrictionLaw(CompiledObject, ABC):
    """Tangential force on the tip from the normal force and the slip velocity.

    The bundled laws are evaluated by compiled code (`native`); a law of one's own
    implements `force`, which the compiled plant then calls back.
    """

    def _compile(self) -> native.FrictionLaw:
        """The compiled law the plant evaluates: this one's `force`, called back."""
        return native.CallbackFrictionLaw(weakref.proxy(self))  # no cycle through `native`

    @abstractmethod
    def force(self, normal_force: float, slip_velocity: np.ndarray) -> np.ndarray:
        """Friction force F_t [N] (world, tangent to the plane) on the robot.

        Args:
            normal_force: f ≥ 0 [N].
            slip_velocity: Tangential velocity of the contact point [m/s] (world).
        """

    @abstractmethod
    def slope(self, normal_force: float) -> float:
        """‖∂F_t/∂v‖ at zero slip [N s/m]: the friction's damping of slow sliding."""
