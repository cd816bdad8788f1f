"""The approach and the retreat: the tip moved along a line at a bounded speed.

A joint reference q_r follows the tip's straight line from where the move starts,
q̇_r = J⁺(q_r) [v d; 0] (J⁺ the damped pseudo-inverse of the tip's 6 × n Jacobian, so the
tip's orientation is held), and a joint PD tracks it: u = K (q_r − q) + D (q̇_r − q̇). The
robot adds its own gravity compensation, so this needs no model of the arm.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import KinematicModel

PSEUDO_INVERSE_DAMPING = 1e-3
"""λ of J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ [m]."""


class GuardedMove:
    """The tip moved along ``direction`` at ``speed`` for at most ``distance``, then held.

    Args:
        kinematics: The arm's kinematics.
        stiffness: K [N m/rad], one per joint.
        damping: D [N m s/rad], one per joint.
        direction: The tip's direction (world frame; normalised).
        speed: The tip's speed along it [m/s].
        distance: The longest travel [m]; the reference holds where it ends.
    """

    def __init__(
        self,
        kinematics: KinematicModel,
        stiffness: np.ndarray,
        damping: np.ndarray,
        direction: np.ndarray,
        speed: float,
        distance: float,
    ):
        self.kinematics = kinematics
        self.stiffness = np.asarray(stiffness, dtype=float)
        self.damping = np.asarray(damping, dtype=float)
        direction = np.asarray(direction, dtype=float)
        self.twist = np.concatenate([speed * direction / np.linalg.norm(direction), np.zeros(3)])
        self.speed, self.distance = float(speed), float(distance)
        self.q_r: np.ndarray | None = None
        self.travel = 0.0
        self._zero = np.zeros(kinematics.nv)

    def start(self, q: np.ndarray) -> None:
        """Start the reference at the measured q [rad]."""
        self.q_r = np.array(q, dtype=float)
        self.travel = 0.0

    @property
    def done(self) -> bool:
        """The reference has travelled ``distance``."""
        return self.travel >= self.distance

    def torque(self, q: np.ndarray, dq: np.ndarray, dt: float) -> np.ndarray:
        """Advance the reference by ``dt`` [s]; the PD torque [N m] at (q [rad], q̇ [rad/s])."""
        dq_r = self._zero
        if not self.done:
            jacobian = self.kinematics.evaluate(self.q_r, self._zero).jacobian
            gram = jacobian @ jacobian.T + PSEUDO_INVERSE_DAMPING**2 * np.eye(6)
            dq_r = jacobian.T @ np.linalg.solve(gram, self.twist)
            step = min(dt, (self.distance - self.travel) / self.speed)
            self.q_r = self.q_r + dq_r * step
            self.travel += self.speed * step
        return self.stiffness * (self.q_r - q) + self.damping * (dq_r - dq)
