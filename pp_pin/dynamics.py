"""The ground-truth plant, Eq. (9): Pinocchio ABA with gravity, joint damping and friction, contact.

Nothing in `pp_pin.control` may import this module.
"""

from __future__ import annotations

import numpy as np

from ._compiled import CompiledObject, describe, native
from .contact import ContactModel, ContactState
from .exceptions import InfeasibleSpecificationError
from .joint_coordinates import JointCoordinates
from .robot import Robot

FRICTION_VELOCITY = 1e-2
MAX_FRICTION_VELOCITY = 10.0
"""The largest v [rad/s]: above the joints' speeds tanh(q̇/v) is linear (no Coulomb friction)."""
"""Default regularisation velocity v of the joint Coulomb friction F_c tanh(q̇/v) [rad/s]."""


def _per_joint(name: str, unit: str, value, nv: int) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, float), (nv,)).copy()
    if not (np.all(np.isfinite(array)) and np.all(array >= 0)):
        raise InfeasibleSpecificationError(
            f"{name} must be finite and >= 0 {unit}, got {array.tolist()}"
        )
    return array


class GroundTruthDynamics(CompiledObject):
    """M(q) q̈ + C(q, q̇) q̇ + B q̇ + F_c tanh(q̇/v) + g(q) = u + J_cᵀ F_c.

    The contact wrench acts at the contact point and enters ABA as an external force on
    the tip frame's parent joint, expressed in that joint's local frame. Joint friction is
    Coulomb's, regularised by tanh over the velocity v (below v it acts as a viscous
    damping of slope F_c/v). States are joint coordinates θ, θ̇ (`pp_pin.joint_coordinates`).
    The compiled plant (`native`: Pinocchio's C++ ABA and RNEA on this model, the compiled
    contact laws and joint losses) evaluates it; the simulators call it directly.

    Args:
        robot: The arm (its full Pinocchio model is the ground truth).
        contact: The contact model, or None for free motion.
        joint_damping: B [N m s/rad], a scalar or one entry per joint. Default: the URDF's
            ``<dynamics damping>``.
        joint_friction: F_c [N m], a scalar or one entry per joint. Default: the URDF's
            ``<dynamics friction>`` (Pinocchio's ``model.friction``).
        friction_velocity: v [rad/s] of the regularisation, in (0, `MAX_FRICTION_VELOCITY`].
    """

    def __init__(
        self,
        robot: Robot,
        contact: ContactModel | None = None,
        joint_damping: float | np.ndarray | None = None,
        joint_friction: float | np.ndarray | None = None,
        friction_velocity: float = FRICTION_VELOCITY,
    ):
        self.robot, self.contact = robot, contact
        self.model = robot.model
        self.data = self.model.createData()
        self.coordinates = JointCoordinates(self.model)
        damping = robot.joint_damping if joint_damping is None else joint_damping
        self.joint_damping = _per_joint("joint damping B", "N m s/rad", damping, robot.nv)
        friction = robot.model.friction if joint_friction is None else joint_friction
        self.joint_friction = _per_joint("joint friction F_c", "N m", friction, robot.nv)
        if not 0 < friction_velocity <= MAX_FRICTION_VELOCITY:
            raise InfeasibleSpecificationError(
                f"joint friction velocity v must be > 0 and <= {MAX_FRICTION_VELOCITY:g} rad/s, "
                f"got {friction_velocity!r}"
            )
        self.friction_velocity = float(friction_velocity)
        self._tip = (np.zeros(3), np.eye(3))

    def _compile(self) -> native.Plant:
        """The compiled plant (its own Pinocchio model and data, the contact)."""
        return native.Plant(
            native.Dynamics(describe(self.model, self.robot.tip_frame_id)),
            None if self.contact is None else self.contact.native,
            self.joint_damping,
            self.joint_friction,
            self.friction_velocity,
        )

    def clone(self) -> GroundTruthDynamics:
        """The same plant with its own Pinocchio data (its evaluations do not disturb these)."""
        return GroundTruthDynamics(
            self.robot,
            self.contact,
            self.joint_damping,
            self.joint_friction,
            self.friction_velocity,
        )

    def contact_state(self, q: np.ndarray, dq: np.ndarray) -> ContactState | None:
        """The contact at (q, q̇), or None without a contact model.

        It also keeps the kinematics of (q, q̇), which `tip_position`, `tip_rotation` and
        `acceleration` use: call it first, at the same state.
        """
        chi, chi_dot, f, force, point, p, rotation = self.native.contact_state(q, dq)
        self._tip = (p, rotation)
        if self.contact is None:
            return None
        return ContactState(chi, chi_dot, f, force, point)

    def tip_position(self) -> np.ndarray:
        """Tip position [m] at the state of the last `contact_state` call."""
        return self._tip[0].copy()

    def tip_rotation(self) -> np.ndarray:
        """Tip orientation (world) at the state of the last `contact_state` call."""
        return self._tip[1].copy()

    def acceleration(
        self, q: np.ndarray, dq: np.ndarray, u: np.ndarray, state: ContactState | None
    ) -> np.ndarray:
        """q̈ [rad/s²] under torque ``u`` [N m]; ``state`` from `contact_state` at (q, q̇)."""
        if state is None:
            return self.native.acceleration(q, dq, u, 0.0, np.zeros(3), np.zeros(3))
        return self.native.acceleration(q, dq, u, state.normal_force, state.force, state.point)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """The torque u [N m] that produces ``ddq`` at (q, q̇) with the contact at (q, q̇).

        Rows of arrays give one torque per row.
        """
        q, dq, ddq = (np.asarray(a, dtype=float) for a in (q, dq, ddq))
        torques = self.native.inverse_dynamics(
            np.atleast_2d(q), np.atleast_2d(dq), np.atleast_2d(ddq)
        )
        return torques if q.ndim == 2 else torques[0]

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """The joint-space inertia matrix M(q) [kg m², kg m, kg], symmetric."""
        return self.native.mass_matrix(np.asarray(q, dtype=float))

    def friction_slope(self) -> np.ndarray:
        """The largest slope of the joint friction law, F_c/v [N m s/rad] (at q̇ = 0)."""
        return self.joint_friction / self.friction_velocity
