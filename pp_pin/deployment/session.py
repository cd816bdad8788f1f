"""One deployment: the approach, the task and the retreat in libfranka's 1 kHz torque loop.

Per cycle: ``readOnce`` → the normal force (`pp_pin.deployment.force`) → the phase's torque
(the guarded move's, or the compiled PPC's with its envelopes bound at the contact) →
libfranka's torque-rate limit (`pp_pin.deployment.rate_limit`) → ``writeOnce``. The command is
the controller's torque without gravity: the robot adds its own (the scenario's
``actuators.gravity_compensation = "drive"``).
"""

from __future__ import annotations

import time

import numpy as np

from .._signals import Terminated, deferred, handled, raise_if_stopped, signal_name
from ..contact.contact_model import plane_under_tip
from ..control import PrescribedPerformanceController
from ..exceptions import (
    ContactGuaranteeError,
    EnvelopeError,
    OutsideDomainError,
    SingularJacobianError,
)
from ..plane import Plane
from ..scenario.building import build_task
from ..simulation.monitor import EnvelopeMonitor
from . import franka
from .cycle_log import PHASES, CycleLog
from .force import NormalForce, RobotForceEstimate
from .guarded_move import GuardedMove
from .options import DeployOptions
from .rate_limit import DELTA_T, MAX_TORQUE_RATE, limit_rate

APPROACH, TASK, RETREAT = range(len(PHASES))
CAPACITY_MARGIN = 1.5  # the log holds this much more than the phases' nominal cycles


class Ended(Exception):
    """A phase ended the run: its status and message."""

    def __init__(self, status: str, message: str):
        self.status, self.message = status, message
        super().__init__(message)


class Session:
    """The loop of one deployment (built by `pp_pin.deployment.deploy`).

    Args:
        scenario: The checked scenario (`pp_pin.deployment.scenario_check`).
        setup: What `pp_pin.scenario.build` built of it.
        robot: A connected ``pylibfranka.Robot`` (or an object with its interface).
        module: The pylibfranka module (its exceptions and command types).
        options: The deployment's settings.
        host: The robot's address (for messages).
    """

    def __init__(self, scenario, setup, robot, module, options: DeployOptions, host: str):
        self.scenario, self.setup, self.robot = scenario, setup, robot
        self.module, self.options, self.host = module, options, host
        self.kinematics = setup.kinematics
        self.normal = setup.plane.normal
        self.horizon = scenario.simulation.horizon
        sensor = None if scenario.sensors is None else scenario.sensors.force
        source = options.force_source or RobotForceEstimate()
        self.force = NormalForce(source, self.normal, sensor, DELTA_T)
        # libfranka's limit, or the scenario's drives' where they are stricter
        self.max_rate = np.minimum(setup.simulator.drives.torque_rate, MAX_TORQUE_RATE)
        self.limits = setup.simulator.limits
        self.limits.clear()
        self.contact_spec = scenario.contact
        self.approach = self._move(self.normal, options.approach_reach)
        self.retreat = self._move(-self.normal, options.retreat_distance)
        speed = options.approach_speed
        cycles = (
            options.approach_reach / speed
            + self.horizon
            + options.retreat_distance / speed
            + options.settle_time
        ) / DELTA_T
        errors = len(setup.task.error_names)
        self.log = CycleLog(setup.robot.nv, errors, int(CAPACITY_MARGIN * cycles) + 100)
        self.phase = APPROACH
        self.controller: PrescribedPerformanceController | None = None
        self.monitor: EnvelopeMonitor | None = None
        self.task = None
        self.plane: Plane | None = None
        self.contact_index: int | None = None
        self.t_task = 0.0
        self.violation = None
        self.contact_lost_at: float | None = None
        self.ended: tuple[str, str] | None = None
        self.stop: BaseException | None = None
        self.recovered: bool | None = None
        self.switch_time = float("nan")
        self.settled = 0.0  # [s] the retreat's hold after its travel

    def _move(self, direction: np.ndarray, distance: float) -> GuardedMove:
        o = self.options
        return GuardedMove(
            self.kinematics,
            o.joint_stiffness,
            o.joint_damping,
            direction,
            o.approach_speed,
            distance,
        )

    def run(self) -> None:
        """Run the phases until the motion ends; what ended it is in `ended` and `stop`."""
        module, o = self.module, self.options
        state = self.robot.read_once()
        q = np.asarray(state.q, dtype=float)
        franka.check_robot(self.setup.robot, state, self.host)
        self.robot.set_collision_behavior(
            list(o.lower_torque_thresholds),
            list(o.upper_torque_thresholds),
            list(o.lower_force_thresholds),
            list(o.upper_force_thresholds),
        )
        self.approach.start(q)
        errors = franka.robot_errors(module)
        control = None
        finished = False
        last_sent = np.zeros(7)
        last_command = np.zeros(7)
        robot_t = 0.0
        try:
            control = self.robot.start_torque_control()
            while True:
                raise_if_stopped()  # a signal's exception that some code swallowed
                state, period = control.readOnce()
                started = time.perf_counter()
                dt = period.to_sec()
                step = dt if dt > 0 else DELTA_T
                robot_t += step
                q = np.asarray(state.q, dtype=float)
                dq = np.asarray(state.dq, dtype=float)
                f_raw, f = self.force.read(state)
                self.log.record(robot_t=robot_t, q=q, dq=dq, f=f, f_raw=f_raw, period=dt)
                try:
                    u_law = self._torque(q, dq, f, step)
                except Ended as end:
                    self.ended = (end.status, end.message)
                    u_law = None
                command = last_command if u_law is None else u_law
                limited = limit_rate(self.max_rate, command, last_command)
                rate_limited = bool(np.any(limited != command))
                last_command = limited
                sent = np.zeros(7) if o.dry_run else limited
                crossing = None if u_law is None else self._check_torque(limited)
                if crossing is not None:
                    self.ended = (crossing.status, crossing.describe())
                if self.log.last_row and self.ended is None:  # the phases took longer than planned
                    self.ended = ("stopped", f"the log is full ({self.log.capacity} cycles)")
                done = self.ended is not None
                self.log.record(
                    u=sent,
                    u_command=command,
                    u_limited=limited,
                    rate_limited=float(rate_limited),
                    phase=self.phase,
                    cycle_time=time.perf_counter() - started,
                )
                self.log.commit()
                finished = self._write(control, sent, done)
                last_sent = sent
                if done:
                    return
        except (KeyboardInterrupt, Terminated) as stop:
            handled(stop)  # the log is written, then the stop raised again
            self.stop = stop
            self._forget_unrecorded_contact()
            self.ended = (
                "stopped",
                f"stopped by {signal_name(stop)} during the {PHASES[self.phase]}",
            )
            if control is not None and not finished:
                with deferred():
                    self._finish_quietly(control, last_sent, errors)
        except tuple(kind for kind, _ in errors) as exc:
            status = next(s for kind, s in errors if isinstance(exc, kind))
            phase = PHASES[self.phase]
            self.ended = (status, f"the robot stopped the motion during the {phase}: {exc}")
            if o.error_recovery:
                self.recovered = self._recover(errors)

    def _forget_unrecorded_contact(self) -> None:
        """A stop in the cycle that found the contact: that cycle and the contact go unlogged."""
        if self.contact_index is not None and self.contact_index >= self.log.n:
            self.phase, self.contact_index, self.plane = APPROACH, None, None
            self.task = self.controller = self.monitor = None

    def _write(self, control, torque: np.ndarray, finish: bool) -> bool:
        command = self.module.Torques(torque.tolist())
        command.motion_finished = finish
        control.writeOnce(command)
        return finish

    def _finish_quietly(self, control, torque: np.ndarray, errors) -> None:
        """End the motion with the last torque sent; a robot that already stopped is left."""
        try:
            self._write(control, torque, True)
        except tuple(kind for kind, _ in errors):
            pass

    def _recover(self, errors) -> bool:
        try:
            self.robot.automatic_error_recovery()
        except tuple(kind for kind, _ in errors):
            return False
        return True

    def _check_torque(self, command: np.ndarray):
        if self.phase != TASK:
            return None
        return self.limits.check_torque(self.t_task, command)

    def _torque(self, q: np.ndarray, dq: np.ndarray, f: float, dt: float) -> np.ndarray:
        """The torque [N m] of the current phase; raises `Ended` when the run ends."""
        if self.phase == APPROACH:
            self.log.record(p=self.kinematics.tip_position(q))
            if f >= self.contact_spec.plane.initial_force:
                self._bind(q, dq, f)
            else:
                if self.approach.done:
                    raise Ended(
                        "no_surface",
                        f"no contact within the approach's reach: its reference moved "
                        f"{self.approach.travel:.4g} m along the plane's normal and the "
                        f"normal force stayed below contact.plane.initial_force = "
                        f"{self.contact_spec.plane.initial_force:g} N (last {f:.4g} N)",
                    )
                return self.approach.torque(q, dq, dt)
        if self.phase == TASK:
            u = self._task_torque(q, dq, f, dt)
            if u is not None:
                return u
        self.log.record(p=self.kinematics.tip_position(q))
        u = self.retreat.torque(q, dq, dt)
        self.settled += dt if self.retreat.done else 0.0
        if self.settled >= self.options.settle_time:
            raise Ended("finished", "")
        return u

    def _bind(self, q: np.ndarray, dq: np.ndarray, f: float) -> None:
        """The contact: the plane placed where it was found, the envelopes bound there."""
        started = time.perf_counter()
        spec = self.contact_spec
        tip = self.kinematics.tip_position(q)
        placed = plane_under_tip(tip, self.normal, spec.tip_radius, spec.normal_law, f)
        self.plane = Plane(placed.point, placed.normal, spec.plane.tangent)
        self.task = build_task(self.scenario, self.kinematics, self.plane, q)
        margin = 0.0
        if self.scenario.sampling.envelope_policy == "saturate":
            margin = self.scenario.gains.saturation_margin
        self.controller = PrescribedPerformanceController(
            self.kinematics, self.task, self.scenario.gains, margin
        )
        self.contact_index = self.log.n
        self.phase = TASK
        self.t_task = 0.0
        try:
            self.controller.reset(q, dq, f, self.horizon)
        except (EnvelopeError, ContactGuaranteeError) as exc:
            raise Ended("envelope_violated", f"at the contact (f = {f:.4g} N): {exc}") from None
        except SingularJacobianError as exc:
            raise Ended("singular_jacobian", str(exc)) from None
        self.monitor = EnvelopeMonitor(self.task, self.controller.envelopes)
        self.switch_time = time.perf_counter() - started

    def _task_torque(self, q: np.ndarray, dq: np.ndarray, f: float, dt: float) -> np.ndarray | None:
        """The PPC's torque [N m] at task time t; None once t passed the horizon (retreat)."""
        t = self.t_task if self.log.n == self.contact_index else self.t_task + dt
        if t > self.horizon + 0.5 * dt:
            self.phase = RETREAT
            self.retreat.start(q)
            return None
        self.t_task = t
        tip = self.kinematics.evaluate(q, dq)
        e, rho, xi = self.monitor.normalized_errors(t, tip.position, f, tip.rotation)
        self.log.record(p=tip.position, e=e, rho=rho, xi=xi)
        violation = self.monitor.check(t, xi)
        if violation is not None and self.scenario.sampling.envelope_policy == "stop":
            self.violation = violation
            raise Ended("envelope_violated", violation.describe())
        if f <= 0.0:
            self.contact_lost_at = t
            raise Ended("contact_lost", f"contact lost at t = {t:.6g} s (f = {f:.4g} N)")
        crossing = self.limits.check_state(t, q, dq)
        if crossing is not None and self.scenario.simulation.limits == "stop":
            raise Ended(crossing.status, crossing.describe())
        try:
            return self.controller.torque(t, q, dq, f)
        except OutsideDomainError as exc:
            raise Ended("envelope_violated", str(exc)) from None
        except SingularJacobianError as exc:
            raise Ended("singular_jacobian", str(exc)) from None
