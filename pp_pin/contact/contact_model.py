"""The contact between the spherical fingertip and the plane: penetration and wrench."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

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
        force: Total force on the robot, −n_s f + F_t [N].
        moment: Its moment about the tip frame origin [N m].
        point: Contact point: the sphere centre projected on the plane [m].
    """

    penetration: float
    penetration_rate: float
    normal_force: float
    force: np.ndarray
    moment: np.ndarray
    point: np.ndarray


@dataclass(frozen=True)
class ContactModel:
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
            raise InfeasibleSpecificationError(
                f"tip radius must be >= 0 m, got {self.tip_radius}")

    def penetration(self, position: np.ndarray) -> float:
        """χ at tip position ``position`` [m]."""
        return self.plane.signed_distance(position) + self.tip_radius

    def evaluate(self, position: np.ndarray, velocity: np.ndarray,
                 angular_velocity: np.ndarray) -> ContactState:
        """The contact at tip position [m], velocity [m/s] and angular velocity [rad/s]."""
        n = self.plane.normal
        chi = self.penetration(position)
        chi_dot = float(n @ velocity)
        f = self.normal_law.force(chi, chi_dot)
        lever = (self.tip_radius - chi) * n
        force = -f * n
        if f > 0 and self.friction is not None:
            point_velocity = velocity + np.cross(angular_velocity, lever)
            slip = point_velocity - n * (n @ point_velocity)
            force = force + self.friction.force(f, slip)
        return ContactState(chi, chi_dot, f, force, np.cross(lever, force), position + lever)


def plane_under_tip(tip_position: np.ndarray, normal: np.ndarray, tip_radius: float,
                    law: NormalForceLaw, initial_force: float) -> Plane:
    """The plane under the tip on which it presses with ``initial_force`` [N] at rest.

    This is the paper's "initially established compliant contact"; ``normal`` points into
    the surface and the tip is the sphere of radius ``tip_radius`` [m] at ``tip_position``.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    chi = law.penetration(initial_force)
    return Plane(np.asarray(tip_position, dtype=float) + (tip_radius - chi) * n, n)
