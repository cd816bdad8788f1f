"""The ground-truth plant, Eq. (9): Pinocchio ABA with gravity, joint damping and contact.

Nothing in `pp_pin.control` may import this module.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .contact import ContactModel, ContactState
from .exceptions import InfeasibleSpecificationError
from .robot import Robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class GroundTruthDynamics:
    """M(q) q̈ + C(q, q̇) q̇ + B q̇ + g(q) = u + J_cᵀ F_c.

    The contact wrench acts at the contact point and enters ABA as an external force on
    the tip frame's parent joint, expressed in that joint's local frame.

    Args:
        robot: The arm (its full Pinocchio model is the ground truth).
        contact: The contact model, or None for free motion.
        joint_damping: B [N m s/rad], a scalar or one entry per joint. Default: the URDF's
            ``<dynamics damping>``.
    """

    def __init__(
        self,
        robot: Robot,
        contact: ContactModel | None = None,
        joint_damping: float | np.ndarray | None = None,
    ):
        self.robot, self.contact = robot, contact
        self.model = robot.model
        self.data = self.model.createData()
        damping = robot.joint_damping if joint_damping is None else joint_damping
        self.joint_damping = np.broadcast_to(np.asarray(damping, float), (robot.nv,)).copy()
        if not (np.all(np.isfinite(self.joint_damping)) and np.all(self.joint_damping >= 0)):
            raise InfeasibleSpecificationError(
                f"joint damping B must be finite and >= 0 N m s/rad, got "
                f"{self.joint_damping.tolist()}"
            )
        self._damped = bool(np.any(self.joint_damping))
        self._frame_id = robot.tip_frame_id
        self._parent = self.model.frames[self._frame_id].parentJoint
        self._zero_force = pin.Force.Zero()
        # one entry per joint, universe included: pin.aba does not check len(fext)
        self._fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            self._fext.append(pin.Force.Zero())

    def contact_state(self, q: np.ndarray, dq: np.ndarray) -> ContactState | None:
        """The contact at (q, q̇), or None without a contact model.

        It also leaves the kinematics of (q, q̇) in ``self.data``, which `tip_position`,
        `external_forces` and `acceleration` use: call it first, at the same state.
        """
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, dq)
        if self.contact is None:
            return None
        placement = pin.updateFramePlacement(model, data, self._frame_id)
        twist = pin.getFrameVelocity(model, data, self._frame_id, _LWA)
        return self.contact.evaluate(placement.translation, twist.linear, twist.angular)

    def tip_position(self) -> np.ndarray:
        """Tip position [m] at the state of the last `contact_state` call."""
        return pin.updateFramePlacement(self.model, self.data, self._frame_id).translation.copy()

    def tip_placement(self) -> pin.SE3:
        """Tip placement (world) at the state of the last `contact_state` call."""
        return pin.updateFramePlacement(self.model, self.data, self._frame_id)

    def external_forces(self, state: ContactState | None) -> pin.StdVec_Force:
        """The ``fext`` list of ABA/RNEA for ``state`` (from the last `contact_state` call).

        The contact force F at point c is the wrench (F, c × F) about the world origin;
        ``actInv`` of the parent joint's placement expresses it in that joint's frame.
        """
        fext = self._fext
        if state is None or state.normal_force <= 0:
            fext[self._parent] = self._zero_force
            return fext
        fx, fy, fz = state.force.tolist()
        cx, cy, cz = state.point.tolist()
        world = pin.Force(
            state.force, np.array((cy * fz - cz * fy, cz * fx - cx * fz, cx * fy - cy * fx))
        )
        fext[self._parent] = self.data.oMi[self._parent].actInv(world)
        return fext

    def acceleration(
        self, q: np.ndarray, dq: np.ndarray, u: np.ndarray, state: ContactState | None
    ) -> np.ndarray:
        """q̈ [rad/s²] under torque ``u`` [N m]; ``state`` from `contact_state` at (q, q̇)."""
        fext = self.external_forces(state)
        tau = u - self.joint_damping * dq if self._damped else u
        return pin.aba(self.model, self.data, q, dq, tau, fext)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """The torque u [N m] that produces ``ddq`` at (q, q̇) with the contact at (q, q̇)."""
        state = self.contact_state(q, dq)
        fext = self.external_forces(state)
        return pin.rnea(self.model, self.data, q, dq, ddq, fext) + self.joint_damping * dq
