"""The task-space quantities both baselines need: tangent errors, normal velocity, Jacobian."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..exceptions import InfeasibleSpecificationError
from ..kinematics import KinematicModel
from ..task import ForcePositionTask


class TaskSpaceState(NamedTuple):
    """The tip relative to the task at one instant.

    Attributes:
        jacobian: Linear tip Jacobian J_v (3 × nv), world-aligned.
        position_error: e_p = Eᵀ(p − p_d) along the plane's tangent axes [m].
        velocity_error: ė_p = Eᵀ(J_v q̇ − ṗ_d) [m/s].
        normal_velocity: nᵀ J_v q̇, the tip's speed into the surface [m/s].
        desired_force: f_d(t) [N].
    """

    jacobian: np.ndarray
    position_error: np.ndarray
    velocity_error: np.ndarray
    normal_velocity: float
    desired_force: float


def check_task(task: ForcePositionTask, kinematics: KinematicModel, gravity) -> None:
    """Refuse orientation rows (the baselines do not track them) and another arm's gravity."""
    if task.orientation is not None:
        raise InfeasibleSpecificationError(
            "the baseline controllers track the tangent position and the normal force only; "
            f"this task also has orientation components {list(task.orientation.components)}"
        )
    if not isinstance(kinematics, KinematicModel):
        raise TypeError(f"kinematics must be a KinematicModel, got {type(kinematics).__name__}")
    if gravity.nv != kinematics.nv:
        raise ValueError(
            f"the gravity model has {gravity.nv} joints, the kinematics {kinematics.nv}"
        )


def task_space_state(
    kinematics: KinematicModel,
    task: ForcePositionTask,
    t: float,
    q: np.ndarray,
    dq: np.ndarray,
) -> TaskSpaceState:
    """Errors and Jacobian at (t [s], q [rad], q̇ [rad/s])."""
    tip = kinematics.evaluate(q, dq)
    jacobian = tip.jacobian[:3]
    position_error, velocity_error = task.tangent_errors(t, tip.position, jacobian @ dq)
    return TaskSpaceState(
        jacobian,
        position_error,
        velocity_error,
        float(task.force_row(jacobian) @ dq),
        float(task.force.evaluate(t)[0][0]),
    )
