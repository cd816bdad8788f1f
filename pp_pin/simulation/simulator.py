"""The continuous-time closed loop, integrated with an error-controlled stiff solver."""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._compiled import native
from ..actuators import Actuators, Compensation, DriveLimits
from ..control import Controller
from ..dynamics import GroundTruthDynamics
from ..exceptions import InfeasibleSpecificationError
from ..task import ForcePositionTask
from .monitor import EnvelopeMonitor
from .options import MAX_STEPS, SamplingOptions, SimulationOptions, check_sizes
from .result import SimulationResult
from .run_record import RunRecord
from .verdict import JointLimits

logger = logging.getLogger(__name__)

CONSISTENT_SPACING = 1e-5  # [s] finest spacing of the accepted steps for the motor torque


def initial_state(nv: int, q0, dq0) -> tuple[np.ndarray, np.ndarray]:
    """Copies of (q0, q̇0) as float arrays of ``nv`` entries (q̇0 = 0 if None), checked."""
    q0 = np.asarray(q0, dtype=float).copy()
    dq0 = np.zeros(nv) if dq0 is None else np.asarray(dq0, dtype=float).copy()
    if q0.shape != (nv,) or dq0.shape != (nv,):
        raise ValueError(f"q0 and dq0 must have shape ({nv},), got {q0.shape}, {dq0.shape}")
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(dq0))):
        raise InfeasibleSpecificationError(
            f"q0 and dq0 must be finite, got {q0.tolist()}, {dq0.tolist()}"
        )
    return q0, dq0


def drive_of(
    dynamics: GroundTruthDynamics, actuators: Actuators, drive_model: pin.Model | None
) -> Compensation | None:
    """The drives' compensation, from ``drive_model`` (default: the plant's own model)."""
    model = dynamics.model if drive_model is None else drive_model
    return actuators.compensation(model, dynamics.friction_velocity)


def joint_limits(
    dynamics: GroundTruthDynamics, drives: DriveLimits, options: SimulationOptions
) -> JointLimits:
    """The URDF's position limits and the drives' speed and torque limits of a run."""
    robot = dynamics.robot
    lower, upper = robot.position_limits
    return JointLimits(
        robot.joint_names, lower, upper, drives.velocity, drives.effort, options.startup_window
    )


def compiled_compensation(compensation: Compensation | None):
    """What the compiled loops evaluate for the drives' compensation (None: none)."""
    return None if compensation is None else compensation.native


def initial_checks(
    dyn: GroundTruthDynamics,
    task: ForcePositionTask | None,
    q0: np.ndarray,
    dq0: np.ndarray,
    horizon: float,
) -> tuple[float, EnvelopeMonitor | None]:
    """f(0) [N] and the envelope monitor; raises before a run that cannot start.

    Raises:
        InfeasibleSpecificationError: The tip is not in contact or is deeper than its
            radius at t = 0, or the task's envelopes cannot hold.
    """
    state0 = dyn.contact_state(q0, dq0)
    f0 = state0.normal_force if state0 is not None else 0.0
    p0, rotation0 = dyn.tip_position(), dyn.tip_rotation()
    radius = dyn.contact.tip_radius if dyn.contact is not None else 0.0
    if task is not None and state0 is not None and 0 < radius < state0.penetration:
        raise InfeasibleSpecificationError(
            f"the tip starts inside the surface: penetration chi(0) = "
            f"{state0.penetration:.6g} m exceeds the tip radius {radius:g} m "
            f"(f(0) = {state0.normal_force:.6g} N): move the plane or q0"
        )
    if task is not None and state0 is not None and state0.penetration <= 0:
        raise InfeasibleSpecificationError(
            f"the tip is not in contact at t = 0: penetration chi(0) = "
            f"{state0.penetration:.6g} m <= 0; the controller needs an established "
            "compliant contact (paper Sec. III): move the plane or q0"
        )
    if task is None:
        return f0, None
    return f0, EnvelopeMonitor(task, task.bind(p0, f0, horizon, rotation0))


class ClosedLoopRun:
    """What both simulators hold, and the checks of a run's start, made once per run.

    A caller that needs the checks (`initial_checks`) before the run (the scenario builder,
    which names the scenario key of a failure) calls `check_start`; the next `run` from the
    same state uses what it found instead of checking again.

    Args:
        dynamics: The ground-truth plant.
        controller: Any `Controller`.
        task: The task to monitor, or None.
        options: The run's settings (default: `SimulationOptions`).
        actuators: The drives (default: none, the URDF's effort limits).
        drive_model: The drives' model of the arm (default: the plant's own).
        sampling: A sampled loop's settings, or None (continuous time).
    """

    def __init__(
        self,
        dynamics: GroundTruthDynamics,
        controller: Controller,
        task: ForcePositionTask | None,
        options: SimulationOptions | None,
        actuators: Actuators | None,
        drive_model: pin.Model | None,
        sampling: SamplingOptions | None = None,
    ):
        self.dynamics, self.controller, self.task = dynamics, controller, task
        self.options = options or SimulationOptions()
        check_sizes(self.options, sampling)
        self.actuators = actuators or Actuators()
        self.compensation = drive_of(dynamics, self.actuators, drive_model)
        robot = dynamics.robot
        self.drives = self.actuators.limits(robot.name, robot.effort_limit, robot.velocity_limit)
        self.limits = joint_limits(dynamics, self.drives, self.options)
        self.scenario_data: dict | None = None  # written with the result (`pp_pin.scenario`)
        self.n_rhs = 0
        self.n_rejected = 0
        self._checked: tuple | None = None

    def check_start(self, q0: np.ndarray, dq0: np.ndarray | None = None) -> float:
        """Check a run from (q0 [rad], q̇0 [rad/s], default rest); f(0) [N].

        Raises:
            InfeasibleSpecificationError: As `initial_checks`.
        """
        q0, dq0 = initial_state(self.dynamics.robot.nv, q0, dq0)
        horizon = self.options.horizon
        f0, monitor = initial_checks(self.dynamics, self.task, q0, dq0, horizon)
        self._checked = (q0, dq0, horizon, f0, monitor)
        return f0

    def _start(
        self, q0: np.ndarray, dq0: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, float, EnvelopeMonitor | None]:
        """(q0, q̇0, f(0), a new envelope monitor) of a run: `check_start`'s, or checked now."""
        q0, dq0 = initial_state(self.dynamics.robot.nv, q0, dq0)
        checked, self._checked = self._checked, None  # a monitor serves one run
        same = checked is not None and checked[2] == self.options.horizon
        if not (same and np.array_equal(checked[0], q0) and np.array_equal(checked[1], dq0)):
            self.check_start(q0, dq0)
            checked, self._checked = self._checked, None
        return q0, dq0, checked[3], checked[4]


def compiled_controller(controller: Controller):
    """What the compiled loops call.

    The compiled law of a controller that has one, else the controller itself (the loop
    calls it back).
    """
    law = getattr(controller, "native", None)
    return law if isinstance(law, native.PrescribedPerformance) else controller


class Simulator(ClosedLoopRun):
    """Integrates M q̈ + C q̇ + B q̇ + F_c tanh(q̇/v) + g = τ + J_cᵀ F_c from rest or any state.

    The motor torque is τ = u(t, q, q̇, f) + c(q, q̇): the controller's command plus the
    drives' compensation (`pp_pin.actuators.Compensation`) evaluated at the true state,
    continuously; nothing clips it, the verdict checks it against the drives' effort limits.
    Joint position and velocity limits are checked at every accepted step, the motor torque
    (the inverse dynamics of the recorded motion) at the steps as it becomes known.

    The compiled loop (`pp_pin._native.simulate_continuous`) integrates it with Radau IIA
    of order 5 (scipy's algorithm, see src/native/radau.hpp) and a difference-quotient
    Jacobian. A right-hand-side evaluation at which the controller's ξ leaves the domain of
    T returns NaN, which makes the solver reject the trial step and retry it smaller; an
    accepted step that is outside (possible only through the last Newton correction) is
    undone and retried with a quarter of its length. ξ is never clipped. A step-size
    underflow restarts the solver from the last accepted state up to
    ``options.max_retries`` times in a run (a fresh Jacobian, LU and step history); each
    restart is a warning (``kind = "step_size_retry"``) and is listed in
    ``metrics["solver"]["retries"]`` [s].

    Args:
        dynamics: The ground-truth plant.
        controller: Any `Controller`.
        task: The task to monitor (envelopes, contact), or None for no monitoring.
        options: Integration settings.
        actuators: The drives: compensation and effort limits (default: none, the URDF's).
        drive_model: The drives' model of the arm (default: the plant's own).
    """

    def __init__(
        self,
        dynamics: GroundTruthDynamics,
        controller: Controller,
        task: ForcePositionTask | None = None,
        options: SimulationOptions | None = None,
        actuators: Actuators | None = None,
        drive_model: pin.Model | None = None,
    ):
        super().__init__(dynamics, controller, task, options, actuators, drive_model)
        self._loop = None

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """The closed loop's right-hand side [q̇; q̈] at state x = [q; q̇].

        NaN where the controller rejects the state; call the controller's `reset` first.
        """
        if self._loop is None:
            self._loop = native.ClosedLoop(
                self.dynamics.native,
                compiled_controller(self.controller),
                compiled_compensation(self.compensation),
                self.options.atol,
            )
        return self._loop.rhs(float(t), np.asarray(x, dtype=float))

    def solver_description(self) -> dict:
        """The integration settings, for the metrics."""
        o = self.options
        return {
            "method": o.method,
            "rtol": o.rtol,
            "atol": o.atol,
            "output_dt": o.output_dt,
            "max_retries": o.max_retries,
        }

    def run(
        self,
        q0: np.ndarray,
        dq0: np.ndarray | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> SimulationResult:
        """Simulate from (q0, q̇0) at t = 0 over the horizon.

        Args:
            q0: Initial joint positions [rad].
            dq0: Initial joint velocities [rad/s] (default: rest).
            progress: Called with the reached time [s] after every accepted step.

        Returns:
            The result; ``metrics["status"]`` is the verdict (`pp_pin.simulation.verdict`):
            ``"finished"``, or why not (``"envelope_violated"``, ``"contact_lost"``, a limit
            crossing, ``"step_size_underflow"``, ``"solver_failed"``, ``"diverged"``).

        Raises:
            InfeasibleSpecificationError: Before integrating, if the task's envelopes
                cannot hold (see `ForcePositionTask.bind`).
        """
        opts, dyn = self.options, self.dynamics
        q0, dq0, f0, monitor = self._start(q0, dq0)
        self.controller.reset(q0, dq0, f0, opts.horizon)
        out = native.simulate_continuous(
            dyn.native,
            compiled_controller(self.controller),
            None if monitor is None else monitor.native,
            self.compiled_options(),
            np.concatenate([q0, dq0]),
            progress,
            compiled_compensation(self.compensation),
            self.limits.native,
        )
        self.n_rhs, self.n_rejected = out.summary.n_rhs, out.summary.n_rejected
        return RunRecord(self, monitor, out).result()

    def compiled_options(self) -> native.ContinuousOptions:
        """The integration settings the compiled loop takes."""
        opts = self.options
        compiled = native.ContinuousOptions()
        for name in (
            "horizon",
            "rtol",
            "atol",
            "output_dt",
            "max_step",
            "max_speed",
            "max_rollbacks",
            "max_retries",
            "condition_warning",
        ):
            setattr(compiled, name, getattr(opts, name))
        compiled.stop_at_limits = opts.limits == "stop"
        compiled.torque_spacing = CONSISTENT_SPACING
        compiled.max_steps = MAX_STEPS
        return compiled
