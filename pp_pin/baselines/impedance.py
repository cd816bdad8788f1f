"""Cartesian impedance control along the plane with a force feed-forward along its normal."""

from __future__ import annotations

import numpy as np

from ..control.controller import Controller
from ..kinematics import KinematicModel
from ..task import ForcePositionTask
from ._task_space import check_task, task_space_state
from .gravity import GravityModel
from .impedance_gains import ImpedanceGains


class ImpedanceController(Controller):
    """u = J_vᵀ F + g(q) − D_q q̇ with F = E(−K e_p − D ė_p) + n (f_d − D_n nᵀṗ).

    A spring-damper pulls the tip to p_d along the plane's tangent axes E; along the normal
    n (into the surface) the desired force is fed forward and damped, and the measured force
    is not fed back. g(q) is the nominal model's gravity.

    Args:
        kinematics: The kinematic view of the arm (as the PPC's).
        task: The task; its envelopes are not used.
        gains: The gains.
        gravity: The nominal model's gravity.
    """

    model_information = ("gravity",)

    def __init__(
        self,
        kinematics: KinematicModel,
        task: ForcePositionTask,
        gains: ImpedanceGains,
        gravity: GravityModel,
    ):
        check_task(task, kinematics, gravity)
        self.kinematics, self.task, self.gains, self.gravity = kinematics, task, gains, gravity

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """See `Controller.torque` (``f`` is not used: the force is only fed forward)."""
        g = self.gains
        s = task_space_state(self.kinematics, self.task, t, q, dq)
        tangent = -g.stiffness * s.position_error - g.damping * s.velocity_error
        normal = s.desired_force - g.normal_damping * s.normal_velocity
        force = self.task.plane.basis @ tangent + self.task.plane.normal * normal
        return s.jacobian.T @ force + self.gravity.torque(q) - g.joint_damping * dq
