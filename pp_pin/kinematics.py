"""The kinematics-only view of a robot: the controller's whole world.

`KinematicModel` holds a copy of the Pinocchio model whose inertias, gravity, armature,
damping and friction are all zeroed when it is built, so a controller that holds it
cannot use the dynamics even by mistake: the numbers are not there. Its compiled
counterpart (`pp_pin._native.Kinematics`, built from that copy and refusing any model with
dynamic parameters) evaluates it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ._compiled import CompiledObject, describe, native
from .exceptions import FrameNotFoundError


class TipKinematics(NamedTuple):
    """Kinematics of the tip frame at one (q, q̇), all world-aligned.

    Attributes:
        position: Tip position p_t [m].
        rotation: Tip orientation R_t (3 × 3).
        jacobian: Frame Jacobian J = [J_v; J_ω] (6 × nv), ṗ = J q̇ (5).
        jacobian_dot: Its time derivative J̇ (6 × nv) along q̇.
    """

    position: np.ndarray
    rotation: np.ndarray
    jacobian: np.ndarray
    jacobian_dot: np.ndarray


def strip_dynamics(model: pin.Model) -> pin.Model:
    """A copy of ``model`` with the same kinematic tree and no dynamic parameters.

    Zeroed: the body inertias, the inertias that frames keep of links merged through fixed
    joints, gravity, armature, rotor parameters, damping and friction.
    """
    kinematic = pin.Model(model)
    for i in range(len(kinematic.inertias)):
        kinematic.inertias[i] = pin.Inertia.Zero()
    for frame in kinematic.frames:
        frame.inertia = pin.Inertia.Zero()
    kinematic.gravity = pin.Motion.Zero()
    zeros = np.zeros(kinematic.nv)
    kinematic.armature = zeros
    kinematic.rotorInertia = zeros
    kinematic.rotorGearRatio = zeros
    kinematic.damping = zeros
    kinematic.friction = zeros
    return kinematic


class KinematicModel(CompiledObject):
    """Forward kinematics, Jacobian and J̇ of one tip frame, and nothing else.

    Every method takes the joint coordinates θ (nv numbers, see `pp_pin.joint_coordinates`):
    for an arm with continuous joints the compiled kinematics converts them to Pinocchio's q.

    Args:
        model: A Pinocchio model; only its kinematic tree is kept.
        tip_frame: Name of the tip frame.
    """

    def __init__(self, model: pin.Model, tip_frame: str):
        if not model.existFrame(tip_frame):
            raise FrameNotFoundError(tip_frame, [f.name for f in model.frames])
        self._model = strip_dynamics(model)
        self.tip_frame = tip_frame
        self.nv = self._model.nv
        self.joint_names = tuple(self._model.names[1:])

    def evaluate(self, q: np.ndarray, dq: np.ndarray) -> TipKinematics:
        """Tip position, orientation, J and J̇ at (q [rad], q̇ [rad/s])."""
        return TipKinematics(*self.native.evaluate(q, dq))

    def bias_acceleration(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """J̇q̇: the tip's classical acceleration at q̈ = 0 [m/s², rad/s²], world-aligned."""
        return self.native.bias_acceleration(q, dq)

    def tip_position(self, q: np.ndarray) -> np.ndarray:
        """Tip position p_t(q) [m]."""
        return self.native.tip_position(q)

    def _compile(self) -> native.Kinematics:
        """The compiled kinematics of the stripped model (no dynamic parameters)."""
        return native.Kinematics(describe(self._model, self._model.getFrameId(self.tip_frame)))
