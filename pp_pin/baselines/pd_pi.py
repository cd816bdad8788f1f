"""Parallel force/position control: PD on the tangent position, PI on the normal force."""

from __future__ import annotations

import math

import numpy as np

from ..control.controller import Controller
from ..kinematics import KinematicModel
from ..task import ForcePositionTask
from ._task_space import check_task, task_space_state
from .gravity import GravityModel
from .pd_pi_gains import PDPIGains


class ParallelForcePositionController(Controller):
    """u = J_vᵀ F + g(q) − D_q q̇ with a PD position law along the plane, a PI force law along n.

    F = E(−K_p e_p − K_d ė_p) + n (f_d − k_P e_f − k_I I − D_n nᵀṗ), where E is the plane's
    tangent basis, n its normal (into the surface), e_f = f − f_d and g(q) the nominal
    model's gravity. The integral I integrates a sampled e_f exactly: e_f is sampled at
    t_k = k h (h = ``integral_period``), by the first evaluation at or past t_k, and held
    until t_(k+1), so I(t) = I_k + (t − t_k) e_f(t_k) is continuous in t (an implicit
    solver keeps its error control), does not depend on the order in which trial states
    are evaluated once sampled, and equals the rectangle rule of a loop sampled at h.
    |k_I I| is clamped to ``integral_limit``.

    Args:
        kinematics: The kinematic view of the arm (as the PPC's).
        task: The task; its position envelopes are not used.
        gains: The gains.
        gravity: The nominal model's gravity.
    """

    model_information = ("gravity",)

    def __init__(
        self,
        kinematics: KinematicModel,
        task: ForcePositionTask,
        gains: PDPIGains,
        gravity: GravityModel,
    ):
        check_task(task, kinematics, gravity)
        self.kinematics, self.task, self.gains, self.gravity = kinematics, task, gains, gravity
        self._knots: list[float] = []  # I_k [N s]
        self._samples: list[float] = []  # e_f(t_k) [N]
        self._last: dict[str, float] = {}

    def reset(self, q: np.ndarray, dq: np.ndarray, f: float, horizon: float) -> None:
        """Clear the force integrator and sample e_f(0); see `Controller.reset`."""
        self._knots = [0.0]
        self._samples = [f - float(self.task.force.evaluate(0.0)[0][0])]
        self._last = {}

    def _integral_at(self, t: float, force_error: float) -> float:
        """I(t) [N s]; the samples of knots not reached before take ``force_error``."""
        if not self._knots:
            raise RuntimeError("call reset() before torque(): the force integrator is unset")
        gains = self.gains
        h = gains.integral_period
        k = max(0, math.floor(t / h + 1e-9))
        bound = (
            gains.integral_limit / gains.force_integral_gain
            if gains.force_integral_gain > 0
            else math.inf
        )
        while len(self._knots) <= k:
            grown = self._knots[-1] + h * self._samples[-1]
            self._knots.append(min(max(grown, -bound), bound))
            self._samples.append(force_error)
        value = self._knots[k] + (t - k * h) * self._samples[k]
        return min(max(value, -bound), bound)

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray, f: float) -> np.ndarray:
        """See `Controller.torque`."""
        g = self.gains
        s = task_space_state(self.kinematics, self.task, t, q, dq)
        force_error = f - s.desired_force
        integral = g.force_integral_gain * self._integral_at(t, force_error)
        normal = (
            s.desired_force
            - g.force_gain * force_error
            - integral
            - g.normal_damping * s.normal_velocity
        )
        tangent = -g.position_stiffness * s.position_error - g.position_damping * s.velocity_error
        force = self.task.plane.basis @ tangent + self.task.plane.normal * normal
        self._last = {"force_integral": integral, "normal_force_command": normal}
        return s.jacobian.T @ force + self.gravity.torque(q) - g.joint_damping * dq

    def diagnostics(self) -> dict[str, float]:
        """k_I I [N] and the commanded normal force [N] of the last evaluation."""
        return dict(self._last)
