"""The sampled-data closed loop: sensors, a zero-order hold, the drives, the plant's physics."""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from .._compiled import native
from ..actuators import Actuators
from ..control import Controller
from ..dynamics import GroundTruthDynamics
from ..exceptions import SingularJacobianError
from ..sensors import Sensors
from ..task import ForcePositionTask
from . import smoothness
from .options import SamplingOptions, SimulationOptions, check_physics_steps
from .result import SimulationResult
from .run_record import RunRecord
from .simulator import ClosedLoopRun, compiled_compensation, compiled_controller
from .step_size import StepSizeAdvice, advise_step

logger = logging.getLogger(__name__)

# T_s λ_max(M⁻¹ K) above which the discrete velocity loop diverges (explicit Euler)
LOOP_GAIN_LIMIT = 2.0
LOOP_GAIN_WARNING = 1.0  # warn at half the limit
LOOP_GAIN_EVERY = 10  # it is evaluated every this many samples


class SampledSimulator(ClosedLoopRun):
    """The controller every T_s on sensor readings, its torque held through the drives.

    Per sample t_k = k T_s: the true state is read through the sensors; the controller's
    command u_k (or, on a force dropout, the policy of `ForceSensor`) plus the drives'
    compensation c(θ_m, θ̇_m) at the encoders' reading passes the drives' rate and torque
    limits, and that motor torque is held while the plant is integrated over [t_k, t_k+1]
    with fixed-step RK4 (all compiled: `pp_pin._native.simulate_sampled`). The true errors
    and the joint limits are checked at every physics step, the torque u_k + c against the
    effort limits at every sample. Output samples are the control samples.

    Args:
        dynamics: The ground-truth plant.
        controller: Any `Controller` (for the ``saturate`` policy a controller built with a
            ``saturation_margin``; `build` in `pp_pin.scenario` does that).
        task: The task to monitor, or None.
        options: Horizon, divergence speed and condition warning (its integrator settings
            are not used).
        sampling: Control period, physics step and envelope policy.
        sensors: The measurement models (default: exact).
        actuators: The drives: compensation and limits (default: no compensation, the
            URDF's effort limits).
        drive_model: The drives' model of the arm (default: the plant's own).
    """

    def __init__(
        self,
        dynamics: GroundTruthDynamics,
        controller: Controller,
        task: ForcePositionTask | None = None,
        options: SimulationOptions | None = None,
        sampling: SamplingOptions | None = None,
        sensors: Sensors | None = None,
        actuators: Actuators | None = None,
        drive_model: pin.Model | None = None,
    ):
        self.sampling = sampling or SamplingOptions()
        self.sensors = sensors or Sensors.ideal()
        super().__init__(dynamics, controller, task, options, actuators, drive_model, self.sampling)
        self.physics_dt = math.nan
        self.advice: StepSizeAdvice | None = None
        # the plant's physics engine: None for pp_pin's (RK4 of `dynamics`), or an engine
        # with `physics(dt, q0, dq0)` and `describe()` (`pp_pin.mujoco_plant.MujocoPlant`)
        self.engine = None

    @property
    def engine_name(self) -> str:
        """``"pinocchio"`` or the engine's name (``"mujoco"``)."""
        return "pinocchio" if self.engine is None else self.engine.describe()["engine"]

    def solver_description(self) -> dict:
        """The loop's settings, for the metrics."""
        s = self.sampling
        if self.engine is None:
            method = "sampled (zero-order hold, RK4 plant)"
            engine = {"engine": "pinocchio", "integrator": "rk4", "timestep": self.physics_dt}
        else:
            engine = self.engine.describe()
            method = f"sampled (zero-order hold, MuJoCo {engine['integrator']} plant)"
        return {
            "method": method,
            "engine": engine,
            "control_period": s.control_period,
            "physics_dt": self.physics_dt,
            "envelope_policy": s.envelope_policy,
            "step_advice": None if self.advice is None else self.advice._asdict(),
            "sensors": dataclasses.asdict(self.sensors),
            "actuators": dataclasses.asdict(self.actuators),
        }

    def step_advice(self, q0: np.ndarray, f0: float) -> StepSizeAdvice:
        """The step-size advice at q0 [rad] and the larger of f(0) and the peak f_d [N].

        The peak f_d is taken over the horizon.
        """
        peak = f0
        if self.task is not None:
            times = np.linspace(0.0, self.options.horizon, 201)
            peak = max(f0, float(self.task.force.sample(times)[:, 0].max()))
        return advise_step(self.dynamics, q0, peak)

    def _physics_step(self, q0: np.ndarray, f0: float) -> float:
        """The longest RK4 step [s]: `physics_dt` or the advice, at most T_s.

        The compiled loop rounds it down to T_s / n (`native.SampledOptions.physics_dt`).
        """
        ts = self.sampling.control_period
        h = self.sampling.physics_dt
        self.advice = self.step_advice(q0, f0)
        if h is None:
            h = self.advice.step
        elif h > self.advice.stable_step and self.engine is None:  # RK4's, not MuJoCo's
            logger.warning(
                "physics_dt = %g s exceeds RK4's stable step: %s", h, self.advice.describe()
            )
        h = min(h, ts)
        key = (
            "simulation.physics_dt"
            if self.sampling.physics_dt is not None
            else ("the physics step advised at q0 (set simulation.physics_dt)")
        )
        check_physics_steps(self.options.horizon, h, key)
        return h

    def run(
        self,
        q0: np.ndarray,
        dq0: np.ndarray | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> SimulationResult:
        """Simulate from (q0, q̇0) at t = 0 over the horizon (a whole number of periods).

        Returns:
            The result; ``metrics["status"]`` is the verdict (`pp_pin.simulation.verdict`),
            which adds ``"sensor_dropout"`` and ``"singular_jacobian"`` to the continuous
            simulator's; ``metrics["event"]`` says when and why a run ended early.

        Raises:
            InfeasibleSpecificationError: Before the run, as `Simulator.run`.
        """
        dyn, opts, sampling = self.dynamics, self.options, self.sampling
        nv = dyn.robot.nv
        q0, dq0, f0, monitor = self._start(q0, dq0)
        ts = sampling.control_period
        settings = native.SampledOptions()
        settings.horizon, settings.control_period = opts.horizon, ts
        settings.max_physics_dt = self._physics_step(q0, f0)
        self.physics_dt = settings.physics_dt
        settings.max_speed, settings.condition_warning = opts.max_speed, opts.condition_warning
        settings.stop_at_envelope = sampling.envelope_policy == "stop"
        settings.stop_at_limits = opts.limits == "stop"
        drive = self.actuators.drive(self.drives, ts)
        settings.effort, settings.rate_step = drive.effort, drive.step
        settings.loop_gain_warning, settings.loop_gain_limit = LOOP_GAIN_WARNING, LOOP_GAIN_LIMIT
        settings.loop_gain_every = LOOP_GAIN_EVERY
        reads = settings.n_samples + 1  # a whole number of periods (`check_sizes`)
        force = self.sensors.force.sampled_draws(ts, reads)
        encoders = self.sensors.encoders.sampled_draws(reads, nv, nv)

        def reset(q_m: np.ndarray, dq_m: np.ndarray, f_m: float) -> None:
            self.controller.reset(q_m, dq_m, f_m, opts.horizon)

        # a Python controller's inadmissible-state error that ended the run is raised here
        out = native.simulate_sampled(
            dyn.native,
            compiled_controller(self.controller),
            None if monitor is None else monitor.native,
            settings,
            force,
            encoders,
            np.concatenate([q0, dq0]),
            reset,
            progress,
            compiled_compensation(self.compensation),
            self.limits.native,
            None if self.engine is None else self.engine.physics(settings.physics_dt, q0, dq0),
        )
        summary = out.summary
        self.n_rhs = summary.n_rhs
        message = summary.message
        if summary.status == "singular_jacobian" and not message:
            message = str(SingularJacobianError(summary.event.t, summary.event.q))
        record = _SampledRecord(self, monitor, out, message)
        event = _event(summary.event)
        if summary.stopped_at is not None:
            c = self.limits.crossings[summary.stopped_at]
            event = {"kind": c.status, "t": c.t, "joint": c.joint, "value": c.value}
            event["limit"] = c.limit
        for warning in record.warnings:
            if warning["kind"] == "loop_gain":
                logger.warning(
                    "at t = %.6g s T_s lambda_max(M^-1 K) = %.3g for the velocity gain K: above "
                    "about %g the sampled velocity loop can diverge; shorten the control period "
                    "or lower D / zeta_r",
                    warning["t"],
                    warning["ratio"],
                    LOOP_GAIN_LIMIT,
                )
        result = record.result()
        counts = summary.counts
        result.metrics.update(
            mode="sampled",
            engine=self.engine_name,
            event=event,
            n_samples=len(result.arrays["t"]),
            n_force_dropouts=counts.dropouts,
            n_controller_skipped=counts.skipped,
            n_effort_limited=counts.effort_limited,
            n_rate_limited=counts.rate_limited,
            n_xi_saturated=counts.saturated,
            max_loop_gain_ratio=summary.max_loop_gain_ratio,
            max_loop_gain_ratio_t=summary.max_loop_gain_ratio_t,
        )
        return result


def _event(event: native.LoopEvent | None) -> dict | None:
    """The metrics' ``event``: when and why a sampled run ended early (None: it did not)."""
    if event is None:
        return None
    out = {"kind": event.kind, "t": event.t}
    if event.signal is not None:
        out.update(
            signal=event.signal,
            xi=event.xi,
            effort_limited=event.effort_limited,
            rate_limited=event.rate_limited,
        )
    return out


class _SampledRecord(RunRecord):
    """The motor torque is known exactly: the held torque after the drives' limits."""

    COMMAND = "u_command"  # the controller's command at the samples

    def torques(self, arrays: dict) -> dict:
        """The motor torque and the compensation at the samples (constant over each period)."""
        return {
            "consistent_t": arrays["t"],
            "consistent_u": arrays["u"],
            "consistent_drive": arrays["u_drive"],
        }

    def smoothness(self, arrays: dict) -> tuple[dict, list]:
        """The command's and the joints' smoothness against the drives (`smoothness`)."""
        names = self.sim.dynamics.robot.joint_names
        delivered = arrays["u"] - arrays["u_drive"]  # after the drives' limits
        window = self.sim.options.startup_window
        return smoothness.assess(
            arrays["t"],
            arrays["u_command"],
            arrays["dq"],
            names,
            self.sim.drives,
            window,
            delivered,
        )

    def requested_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """The command plus the compensation, before the drives' limits."""
        return arrays["t"], arrays["u_command"] + arrays["u_drive"]

    def command_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """The controller's command at the samples."""
        return arrays["t"], arrays["u_command"]
