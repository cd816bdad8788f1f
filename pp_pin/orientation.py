"""Orientation errors whose rate is exactly a known Jacobian times q̇ (for 6-D tasks).

For a constant desired orientation R_d the error is e_o = log3(R_dᵀ R). With the tip's
body angular velocity ω_b = Rᵀ ω, Ṙ_e = R_e [ω_b]× for R_e = R_dᵀ R, so

    ė_o = Jlog3(R_e) ω_b = J_o q̇,  J_o = Jlog3(R_e) Rᵀ J_ω,
    J̇_o = (Hlog3(R_e, ω_b) − Jlog3(R_e) [ω_b]×) Rᵀ J_ω + Jlog3(R_e) Rᵀ J̇_ω,

with Pinocchio's log3, Jlog3 and Hlog3 (the derivative of Jlog3). Theorem 1 holds on
these coordinates. They are defined for rotation errors below π.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import InfeasibleSpecificationError
from .performance import Envelope

AXES = ("x", "y", "z")


@dataclass(frozen=True)
class OrientationTarget:
    """A constant desired tip orientation and the components of its error that are controlled.

    Attributes:
        rotation: R_d (3 × 3, world).
        components: Which components of log3(R_dᵀ R) (axes of the desired frame) are
            controlled: ``("x", "y")`` keeps only the tool z axis aligned.
        envelopes: One `Envelope` per component [rad].
    """

    rotation: np.ndarray
    components: tuple[str, ...]
    envelopes: tuple[Envelope, ...]

    def __post_init__(self) -> None:
        rotation = np.asarray(self.rotation, dtype=float)
        if (
            rotation.shape != (3, 3)
            or not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
            or np.linalg.det(rotation) < 0
        ):
            raise InfeasibleSpecificationError(
                f"orientation rotation must be a 3 x 3 rotation matrix, got {rotation.tolist()}"
            )
        components = tuple(self.components)
        if (
            not components
            or any(c not in AXES for c in components)
            or len(set(components)) != len(components)
        ):
            raise InfeasibleSpecificationError(
                f"orientation components must be distinct axes among x, y, z, got {components}"
            )
        if len(self.envelopes) != len(components):
            raise InfeasibleSpecificationError(
                f"{len(components)} orientation components need as many envelopes, got "
                f"{len(self.envelopes)}"
            )
        rotation = rotation.copy()
        rotation.setflags(write=False)
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "components", components)
        object.__setattr__(self, "envelopes", tuple(self.envelopes))

    @property
    def indices(self) -> list[int]:
        """The controlled components as indices into log3's vector."""
        return [AXES.index(c) for c in self.components]

    def error(self, rotation: np.ndarray) -> np.ndarray:
        """e_o = log3(R_dᵀ R), the controlled components [rad]."""
        return pin.log3(self.rotation.T @ rotation)[self.indices]

    def jacobians(
        self,
        rotation: np.ndarray,
        jacobian_omega: np.ndarray,
        jacobian_omega_dot: np.ndarray,
        dq: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """e_o, J_o and J̇_o (controlled rows) at tip orientation R and joint velocities q̇.

        Args:
            rotation: Tip orientation R (world).
            jacobian_omega: J_ω (3 × nv), world-aligned.
            jacobian_omega_dot: J̇_ω.
            dq: Joint velocities [rad/s].
        """
        error_rotation = self.rotation.T @ rotation
        jlog = pin.Jlog3(error_rotation)
        body_omega = rotation.T @ (jacobian_omega @ dq)
        to_body = rotation.T @ jacobian_omega
        J_o = jlog @ to_body
        dJ_o = (
            pin.Hlog3(error_rotation, body_omega) - jlog @ pin.skew(body_omega)
        ) @ to_body + jlog @ (rotation.T @ jacobian_omega_dot)
        rows = self.indices
        return (
            pin.log3(error_rotation)[rows],
            np.ascontiguousarray(J_o[rows]),
            np.ascontiguousarray(dJ_o[rows]),
        )
