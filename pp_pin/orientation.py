"""Orientation errors whose rate is exactly a known Jacobian times q̇ (for 6-D tasks).

For a constant desired orientation R_d the error is e_o = log3(R_dᵀ R). With the tip's
body angular velocity ω_b = Rᵀ ω, Ṙ_e = R_e [ω_b]× for R_e = R_dᵀ R, so

    ė_o = Jlog3(R_e) ω_b = J_o q̇,  J_o = Jlog3(R_e) Rᵀ J_ω,
    J̇_o = (Hlog3(R_e, ω_b) − Jlog3(R_e) [ω_b]×) Rᵀ J_ω + Jlog3(R_e) Rᵀ J̇_ω,

with Pinocchio's log3, Jlog3 and Hlog3 (the derivative of Jlog3; its small-angle limit is
added, see `jlog3_derivative`), evaluated by the compiled core. Theorem 1 holds on
these coordinates. They are defined for rotation errors below π.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._compiled import native
from .exceptions import InfeasibleSpecificationError
from .performance import Envelope

AXES = ("x", "y", "z")
# [rad] below it Jlog3 and its derivative come from their series: Pinocchio 4.1's Hlog3 is
# NaN below ~1e-5 rad and off by ~1e-6 at 1e-4 rad, its Jlog3 jumps by ~1e-9 near 1.5e-4 rad;
# the series' truncation errors (O(θ⁴)) stay below 1e-12 up to here (the compiled core's
# kSmallAngle, src/native/task.hpp, which decides it)
SMALL_ANGLE = native.SMALL_ANGLE


def jlog3(rotation: np.ndarray, r: np.ndarray | None = None) -> np.ndarray:
    """Jlog3(R): Pinocchio's, or below `SMALL_ANGLE` I + ½[r]× + (1/12 + θ²/720)[r]×²."""
    r = native.log3(rotation) if r is None else r
    return native.jlog3(rotation, r)


def jlog3_derivative(
    rotation: np.ndarray, v: np.ndarray, r: np.ndarray | None = None, jlog: np.ndarray | None = None
) -> np.ndarray:
    """d/dε Jlog3(R Exp(ε v)) at ε = 0: Pinocchio's Hlog3, with its small-angle limit.

    With r = log3(R), θ = ‖r‖ and Jlog3 = I + ½[r]× + β(θ)[r]×², the derivative is
    ½[ṙ]× + (β′/θ)(rᵀṙ)[r]×² + β([ṙ]×[r]× + [r]×[ṙ]×) with ṙ = Jlog3 v; below
    `SMALL_ANGLE` the series β = 1/12 + θ²/720 and β′/θ = 1/360 + θ²/7560 are used
    (truncation O(θ⁴)). ``r`` = log3(R) and ``jlog`` = Jlog3(R) may be passed if known.
    """
    r = native.log3(rotation) if r is None else r
    jlog = jlog3(rotation, r) if jlog is None else jlog
    return native.jlog3_derivative(rotation, v, r, jlog)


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
        object.__setattr__(self, "_rows", np.array([AXES.index(c) for c in components]))

    def error(self, rotation: np.ndarray) -> np.ndarray:
        """e_o = log3(R_dᵀ R), the controlled components [rad]."""
        return native.log3(self.rotation.T @ rotation)[self._rows]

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
        return native.orientation_jacobians(
            self.rotation, self._rows.tolist(), rotation, jacobian_omega, jacobian_omega_dot, dq
        )
