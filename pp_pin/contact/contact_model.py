"""The contact between the spherical fingertip and the plane: penetration and wrench."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._compiled import CompiledObject, native
from ..exceptions import InfeasibleSpecificationError
from ..plane import Plane
from .friction_law import FrictionLaw
from .normal_force_law import NormalForceLaw


class ContactState(NamedTuple):
    """The contact at one instant (world frame).

    Attributes:
        penetration: χ = n_sᵀ(p_t − p_s) + r [m]; contact iff χ > 0.
        penetration_rate: χ̇ = n_sᵀ ṗ_t [m/s], Eq. (8).
        normal_force: f(χ, χ̇) ≥ 0 [N].
        force: Total force on the robot, −n_s f + F_t [N], acting at ``point``.
        point: Contact point: the sphere centre projected on the plane [m].
    """

    penetration: float
    penetration_rate: float
    normal_force: float
    force: np.ndarray
    point: np.ndarray


@dataclass(frozen=True)
class ContactModel(CompiledObject):
    """A spherical fingertip centred at the tip frame origin touching a compliant plane.

    Attributes:
        plane: The surface.
        normal_law: Normal force law f(χ, χ̇).
        friction: Tangential law, or None for a frictionless contact.
        tip_radius: Radius r of the fingertip [m].
    """

    plane: Plane
    normal_law: NormalForceLaw
    friction: FrictionLaw | None = None
    tip_radius: float = 0.0

    def __post_init__(self) -> None:
        if not self.tip_radius >= 0:
            raise InfeasibleSpecificationError(f"tip radius must be >= 0 m, got {self.tip_radius}")

    def penetration(self, position: np.ndarray) -> float:
        """χ at tip position ``position`` [m]."""
        return self.native.penetration(np.asarray(position, dtype=float))

    def _compile(self) -> native.ContactModel:
        """The compiled contact the plant evaluates."""
        friction = None if self.friction is None else self.friction.native
        return native.ContactModel(
            self.plane.point, self.plane.normal, self.tip_radius, self.normal_law.native, friction
        )

    def evaluate(
        self, position: np.ndarray, velocity: np.ndarray, angular_velocity: np.ndarray
    ) -> ContactState:
        """The contact at tip position [m], velocity [m/s] and angular velocity [rad/s]."""
        chi, chi_dot, f, force, point = self.native.evaluate(position, velocity, angular_velocity)
        return ContactState(chi, chi_dot, f, force, point)


def plane_under_tip(
    tip_position: np.ndarray,
    normal: np.ndarray,
    tip_radius: float,
    law: NormalForceLaw,
    initial_force: float,
) -> Plane:
    """The plane under the tip on which it presses with ``initial_force`` [N] at rest.

    This is the paper's "initially established compliant contact"; ``normal`` points into
    the surface and the tip is the sphere of radius ``tip_radius`` [m] at ``tip_position``.
    """
    n = np.asarray(normal, dtype=float)
    length = float(np.linalg.norm(n)) if n.shape == (3,) else 0.0
    if not (np.isfinite(length) and length > 1e-12):
        raise InfeasibleSpecificationError(
            f"plane normal must be 3 finite numbers, not zero, got {np.asarray(normal).tolist()}"
        )
    n = n / length
    chi = law.penetration(initial_force)
    tip = np.asarray(tip_position, dtype=float)
    point = tip + (tip_radius - chi) * n
    placed = tip_radius - float(np.dot(point - tip, n))  # the penetration floats can hold
    if not abs(placed - chi) <= 0.01 * chi:
        raise InfeasibleSpecificationError(
            f"initial_force = {initial_force:g} N needs a penetration chi(0) = {chi:.3g} m, "
            f"which a plane at {float(np.linalg.norm(point)):.3g} m from the origin cannot "
            f"hold in floating point (tip_radius {tip_radius:g} m; placed: {placed:.3g} m): "
            "soften contact.normal_force, raise initial_force or use a real tip_radius"
        )
    return Plane(point, n)
