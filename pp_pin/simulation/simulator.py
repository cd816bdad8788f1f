"""The continuous-time closed loop, integrated with an error-controlled stiff solver."""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._compiled import native
from ..actuators import Actuators, Compensation
from ..control import Controller
from ..dynamics import GroundTruthDynamics
from ..exceptions import InfeasibleSpecificationError
from ..task import ForcePositionTask
from .monitor import EnvelopeMonitor, Violation
from .options import MAX_STEPS, SamplingOptions, SimulationOptions, check_sizes
from .result import SimulationResult
from .verdict import JointLimits, decide

logger = logging.getLogger(__name__)

TORQUE_SETTLING_TIME = 0.05  # [s] peak torques are also reported after this time
CONSISTENT_SPACING = 1e-5  # [s] finest spacing of the accepted steps for the motor torque
# the recorded arrays with one column per joint, coordinate or error (the others are scalars)
_VECTORS = {"q", "dq", "u", "u_raw", "u_command", "u_drive", "p", "p_d", "e", "rho", "xi"}
_VECTORS |= {"lower", "upper", "q_measured", "dq_measured", "step_q", "step_dq", "step_xi"}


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
    dynamics: GroundTruthDynamics, actuators: Actuators, options: SimulationOptions
) -> JointLimits:
    """The URDF's position and velocity limits and the drives' torque limits of a run."""
    robot = dynamics.robot
    lower, upper = robot.position_limits
    effort = actuators.effort(robot.effort_limit)
    return JointLimits(
        robot.joint_names, lower, upper, robot.velocity_limit, effort, options.startup_window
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
        self.limits = joint_limits(dynamics, self.actuators, self.options)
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
    undone and retried with a quarter of its length. ξ is never clipped.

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
        return {"method": o.method, "rtol": o.rtol, "atol": o.atol, "output_dt": o.output_dt}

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
            "condition_warning",
        ):
            setattr(compiled, name, getattr(opts, name))
        compiled.stop_at_limits = opts.limits == "stop"
        compiled.torque_spacing = CONSISTENT_SPACING
        compiled.max_steps = MAX_STEPS
        return compiled


def _peaks(times: np.ndarray, torque: np.ndarray) -> dict:
    """Per-joint peak |τ| [N m] over the run and after `TORQUE_SETTLING_TIME` (None: none)."""

    def peak(rows: np.ndarray):
        rows = rows[np.isfinite(rows).all(axis=1)]
        return np.abs(rows).max(axis=0).tolist() if rows.size else None

    late = times >= TORQUE_SETTLING_TIME
    return {"all": peak(torque), f"after_{TORQUE_SETTLING_TIME:g}s": peak(torque[late])}


class RunRecord:
    """What a compiled continuous-time run recorded, turned into a `SimulationResult`.

    Args:
        sim: The simulator that ran.
        monitor: Its envelope monitor, or None.
        out: What `pp_pin._native.simulate_continuous` (or ``simulate_sampled``) returned.
        message: The message of how the run ended (default: the compiled loop's).
    """

    COMMAND = "u_raw"  # the name of the controller's output on the output grid

    def __init__(
        self,
        sim,
        monitor: EnvelopeMonitor | None,
        out: native.RunResult,
        message: str | None = None,
    ):
        self.sim, self.monitor, self.out = sim, monitor, out
        self.summary = out.summary
        self.message = self.summary.message if message is None else message
        self.warnings = [
            {"t": w.t, "kind": w.kind, w.field: w.value, "limit": w.limit} for w in out.warnings
        ]
        self.min_force = out.min_force
        self.contact_lost_at = out.contact_lost_at
        self.violation = Violation.of(out.first_violation)
        for warning in out.warnings:
            if warning.kind == "ill_conditioned":
                logger.warning(
                    "task Jacobian ill-conditioned at t = %.6g s: condition number %.3g > %.3g",
                    warning.t,
                    warning.value,
                    warning.limit,
                )

    def ended(self) -> tuple[str, str] | None:
        """(status, message) of what ended the run before its horizon, or None."""
        summary = self.summary
        if summary.stopped_at is not None:
            crossing = self.sim.limits.crossings[summary.stopped_at]
            return crossing.status, crossing.describe()
        return None if summary.status == "finished" else (summary.status, self.message)

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded arrays: one row per output sample (or accepted step)."""
        arrays = {}
        for name in self.out.series_names:
            rows = self.out.series(name)
            arrays[name] = rows if name in _VECTORS and rows.shape[1] else rows.reshape(-1)
        return arrays

    def result(self) -> SimulationResult:
        """The arrays and metrics of the run, its verdict decided (`verdict.decide`)."""
        arrays = self.arrays()
        arrays.update(self.torques(arrays))
        crossings = list(self.sim.limits.crossings.values())
        status, message = decide(self.ended(), self.violation, self.contact_lost_at, crossings)
        summary = self.summary
        metrics = self.metrics(arrays, status, message, summary.t_end, summary.wall_time)
        result = SimulationResult(arrays, metrics)
        result.scenario = self.sim.scenario_data
        return result

    def _grid_torque(self, t: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Inverse dynamics of the recorded motion, q̈ from differentiating q̇ over ``t``."""
        if t.size < 2:  # no derivative from a single sample: undefined, one row per time
            return np.full((t.size, self.sim.dynamics.robot.nv), np.nan)
        ddq = np.gradient(dq, t, axis=0, edge_order=2 if t.size > 2 else 1)
        return self.sim.dynamics.inverse_dynamics(q, dq, ddq)

    def torques(self, arrays: dict) -> dict:
        """``u`` (motor torque) and ``u_command`` on the grid, ``consistent_*`` at the steps."""
        motor = self._grid_torque(arrays["t"], arrays["q"], arrays["dq"])
        out = self.out
        return {
            "u": motor,
            "u_command": motor - arrays["u_drive"],
            "consistent_t": out.torque_t,
            "consistent_u": out.torque_u,
            "consistent_drive": out.torque_drive,
        }

    def requested_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] and the torque [N m] the effort verdict checks: the motor torque here."""
        return arrays["consistent_t"], arrays["consistent_u"]

    def command_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] and the controller's command [N m]: motor torque − compensation here."""
        return arrays["consistent_t"], arrays["consistent_u"] - arrays["consistent_drive"]

    def metrics(self, arrays: dict, status: str, message: str, t_end: float, wall: float) -> dict:
        """The metrics of a run from its arrays."""
        sim, monitor = self.sim, self.monitor
        t = arrays["t"]
        steps_t = arrays["consistent_t"]
        motor, drive = arrays["consistent_u"], arrays["consistent_drive"]
        limits = sim.limits
        metrics = {
            "status": status,
            "message": message,
            "t_end": float(t_end),
            "horizon": sim.options.horizon,
            "inside_envelope": None,
            "first_violation": None,
            "errors": [],
            "min_normal_force": None if sim.dynamics.contact is None else float(self.min_force),
            "contact_lost": self.contact_lost_at is not None,
            "contact_lost_at": self.contact_lost_at,
            "peak_torque": _peaks(steps_t, motor),
            "peak_command": _peaks(*self.command_torque(arrays)),
            "peak_drive": _peaks(steps_t, drive),
            "effort_limit": limits.effort.tolist(),
            "over_effort_limit": limits.over_effort(*self.requested_torque(arrays)),
            "limit_policy": sim.options.limits,
            **limits.metrics(),
            "gravity_compensation": sim.actuators.gravity_compensation,
            "friction_compensation": sim.actuators.friction_compensation,
            "steady_state_error": None,
            "wall_time_s": wall,
            "n_rhs": sim.n_rhs,
            "n_steps": len(arrays["step_t"]) - 1,
            "n_rhs_rejected": sim.n_rejected,
            "n_samples_outside_domain": int(np.isnan(arrays[self.COMMAND]).any(axis=1).sum()),
            "max_condition_number": float(np.nanmax(arrays["condition_number"]))
            if np.isfinite(arrays.get("condition_number", [np.nan])).any()
            else None,
            "warnings": self.warnings,
            "solver": sim.solver_description(),
        }
        if "u_raw" in arrays:
            metrics["peak_torque_raw"] = _peaks(t, arrays["u_raw"])
        if monitor is not None:
            names = list(monitor.envelopes.names)
            final = t >= t[-1] - 1.0
            violation, out = self.violation, self.out
            metrics.update(
                errors=names,
                inside_envelope=violation is None,
                first_violation=None if violation is None else violation._asdict(),
                xi_max=dict(zip(names, out.max_xi.tolist())),
                xi_min=dict(zip(names, out.min_xi.tolist())),
                min_margin=dict(zip(names, out.min_margin.tolist())),
                steady_state_error=dict(zip(names, np.abs(arrays["e"][final]).max(0).tolist())),
                steady_state_window=[float(t[final][0]), float(t[-1])],
            )
        return metrics
