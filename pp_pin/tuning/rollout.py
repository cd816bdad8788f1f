"""The joint path a task asks for: the screen's kinematic rollout, with no dynamic model."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import PPPinError, SingularJacobianError

if TYPE_CHECKING:
    from .screen import Screen

ROLLOUT_STEPS = 1000  # midpoint steps of the kinematic rollout (at most one per period)
PATH_POINTS = 200  # points of the task's joint path kept (for M along it)


def task_path(screen: Screen) -> tuple[list[tuple[float, np.ndarray]], str]:
    """The joint path the task asks for, [(t, θ, θ̇)]: θ̇ = θ̇_r(t, θ), the velocity loop exact.

    The scenario's own controller gives θ̇_r (kinematics only, Eq. (24)); the force is
    taken at the middle of its envelope; the path is integrated with the midpoint rule
    (`ROLLOUT_STEPS`, at most one step per period), where it stays inside the
    envelopes. Returns the path
    [(t, θ)] and what makes it infeasible ("": nothing): a joint position or velocity
    limit, or a singular task Jacobian.
    """
    setup = screen.setup
    controller, task, robot = setup.controller, setup.task, setup.robot
    controller.reset(screen.q0, screen.dq0, screen.f0, screen.period)
    bound = controller.envelopes
    centre = 0.5 * (bound.lower[-1] + bound.upper[-1])  # ξ_f at the middle of its bounds
    lower, upper = robot.position_limits
    speed = robot.velocity_limit
    q, dq = screen.q0.copy(), screen.dq0.copy()
    steps = max(PATH_POINTS, min(ROLLOUT_STEPS, screen.samples))
    dt = screen.horizon / steps
    every = max(1, steps // PATH_POINTS)
    path = [(0.0, q.copy(), dq.copy())]

    def rate(t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        force = float(task.force.evaluate(t)[0][0]) + centre * bound.rho(t)[0][-1]
        return controller.signals(t, q, dq, force).dq_r

    for k in range(steps):
        t = k * dt
        try:  # the midpoint rule
            half = rate(t, q, dq)
            dq = rate(t + 0.5 * dt, q + 0.5 * dt * half, half)
        except SingularJacobianError as exc:
            return path, f"the task's path meets a singular task Jacobian: {exc}"
        except PPPinError:
            break  # the rollout's own integration error left an envelope: keep the path
        fast = np.flatnonzero((speed > 0) & (np.abs(dq) > speed))
        if fast.size:
            j = fast[0]
            return path, (
                f"the task's path needs joint {robot.joint_names[j]!r} at {abs(dq[j]):.3g} "
                f"rad/s > its velocity limit {speed[j]:.3g} rad/s at t = {t:.3g} s"
            )
        q = q + dt * dq
        outside = np.flatnonzero((q < lower) | (q > upper))
        if outside.size:
            j = outside[0]
            return path, (
                f"the task's path takes joint {robot.joint_names[j]!r} to {q[j]:.4g} rad, "
                f"outside its limits [{lower[j]:.4g}, {upper[j]:.4g}], at t = {t + dt:.3g} s"
            )
        if (k + 1) % every == 0:
            path.append((t + dt, q.copy(), dq.copy()))
    return path, ""
