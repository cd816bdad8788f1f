"""The kinematics-only view of a robot: the controller's whole world.

`KinematicModel` holds a copy of the Pinocchio model whose inertias, gravity, armature,
damping and friction are all zeroed when it is built, so a controller that holds it
cannot use the dynamics even by mistake: the numbers are not there.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .exceptions import FrameNotFoundError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class TipKinematics(NamedTuple):
    """Kinematics of the tip frame at one (q, q̇), all world-aligned.

    Attributes:
        position: Tip position p_t [m].
        rotation: Tip orientation R_t (3 × 3).
        jacobian: Frame Jacobian J = [J_v; J_ω] (6 × nv), ṗ = J q̇ (5).
        jacobian_dot: Its time derivative J̇ (6 × nv) along q̇.
        bias_acceleration: J̇ q̇, the classical frame acceleration at q̈ = 0 [m/s², rad/s²].
    """

    position: np.ndarray
    rotation: np.ndarray
    jacobian: np.ndarray
    jacobian_dot: np.ndarray
    bias_acceleration: np.ndarray


def strip_dynamics(model: pin.Model) -> pin.Model:
    """A copy of ``model`` with the same kinematic tree and no dynamic parameters."""
    kinematic = pin.Model(model)
    for i in range(len(kinematic.inertias)):
        kinematic.inertias[i] = pin.Inertia.Zero()
    kinematic.gravity = pin.Motion.Zero()
    zeros = np.zeros(kinematic.nv)
    kinematic.armature = zeros
    kinematic.rotorInertia = zeros
    kinematic.rotorGearRatio = zeros
    kinematic.damping = zeros
    kinematic.friction = zeros
    return kinematic


class KinematicModel:
    """Forward kinematics, Jacobian and J̇ of one tip frame, and nothing else.

    Args:
        model: A Pinocchio model; only its kinematic tree is kept.
        tip_frame: Name of the tip frame.
    """

    def __init__(self, model: pin.Model, tip_frame: str):
        if not model.existFrame(tip_frame):
            raise FrameNotFoundError(tip_frame, [f.name for f in model.frames])
        self._model = strip_dynamics(model)
        self._data = self._model.createData()
        self._frame = self._model.getFrameId(tip_frame)
        self.tip_frame = tip_frame
        self.nv = self._model.nv
        self.joint_names = tuple(self._model.names[1:])

    def evaluate(self, q: np.ndarray, dq: np.ndarray) -> TipKinematics:
        """Tip position, orientation, J, J̇ and J̇q̇ at (q [rad], q̇ [rad/s])."""
        model, data, frame = self._model, self._data, self._frame
        pin.computeJointJacobiansTimeVariation(model, data, q, dq)
        placement = pin.updateFramePlacement(model, data, frame)
        jacobian = pin.getFrameJacobian(model, data, frame, _LWA)
        jacobian_dot = pin.getFrameJacobianTimeVariation(model, data, frame, _LWA)
        return TipKinematics(
            placement.translation,
            placement.rotation,
            jacobian,
            jacobian_dot,
            jacobian_dot @ dq,
        )

    def tip_position(self, q: np.ndarray) -> np.ndarray:
        """Tip position p_t(q) [m]."""
        pin.framesForwardKinematics(self._model, self._data, q)
        return self._data.oMf[self._frame].translation.copy()
