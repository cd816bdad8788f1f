"""The fast screen: reject a candidate before simulating it, and say why.

Checks in order, each cheaper than the next (the first failure is the reason):

1. **range**: every ρ∞ below its ρ0 (an envelope needs ρ0 > ρ∞ > 0);
   **kinematics**: the joint path the task asks for (θ̇ = θ̇_r with every error at 0,
   integrated once) stays inside the joints' position and velocity limits, away from
   singular task Jacobians;
2. **noise floor**: every ρ∞ above what the sensors permit (`noise_floor`);
3. **start**: e(0) strictly inside the envelopes (not on a bound) and the contact
   guarantee (cases A/B);
4. **torque limit** / **rate limit**: the torque at the start, what holds the arm still
   (twin), and the torque noise the sensors make through the controller's gains, inside
   the drives' limits;
5. **loop gain** (twin only): the sampled velocity loop (the plant with its own damping
   and friction, θ̇ fed back through the controller's velocity gain) linearised at points
   of that path, and the whole loop linearised at the start, with the candidate's
   envelopes as they start and as they end (`linear_loop`): stable with a gain margin of
   `REQUIRED_GAIN_MARGIN`. T_s λ_max(M⁻¹K) along the path is reported with it.

The model-free screen runs 1–4 with what a user knows without a dynamic model: the
kinematics, T_s, the sensors' specs, the drives' limits, and the controller itself (its
torque and its derivatives with respect to its measurements). It leaves half of each
effort limit to the drives' compensation, which it cannot compute. The twin screen also
reads the plant: M(θ), the contact stiffness, the drives' compensation and the torque
that holds the arm (the unknown payload's weight included).
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from ..control import PrescribedPerformanceController
from ..exceptions import (
    InadmissibleStateError,
    InfeasibleSpecificationError,
    PPPinError,
    SingularJacobianError,
)
from ..scenario import Scenario, apply_overrides, build, parse_scenario
from .candidate import Candidate, apply_envelopes, kind_of
from .linear_loop import (
    FeedbackJacobians,
    PlantJacobians,
    feedback_jacobians,
    gain_margin,
    loop_model,
    noise_covariance,
    plant_jacobians,
    spectral_radius,
    steady_state,
    velocity_loop_gain,
    zero_order_hold,
)
from .noise_floor import NoiseFloor, filtered_std, gaussian_quantile, noise_floor
from .sampling_bound import SamplingBound, sampling_bound

MODES = ("twin", "model-free")
REQUIRED_GAIN_MARGIN = 1.25  # the linearised loop must stay stable with 25 % more feedback
# (an arm 20 % lighter than the twin), the simulations judge the rest
PATH_PLANTS = 4  # points of the path where the twin linearises the plant (per plant corner)
PATH_POINTS = 200  # points of the task's joint path kept (for M along it)
ROLLOUT_STEPS = 1000  # midpoint steps of the kinematic rollout (at most one per period)
GROWTH_RATE = 0.1  # [1/s] a mode growing slower than this counts as stable (null space)
EFFORT_SHARE = {"twin": 0.9, "model-free": 0.5}  # the share of the effort limit a candidate
# may plan to use (model-free: the rest is for the drives' compensation it cannot compute)


class ScreenResult(NamedTuple):
    """A candidate's screen.

    Attributes:
        candidate: The candidate.
        kind: "" (passed) or the check that failed: "range", "kinematics", "noise floor",
            "start", "torque limit", "rate limit", "loop gain".
        reason: What failed, with its numbers.
        loop_gain: T_s λ_max(M⁻¹K) at the settled envelopes (NaN: model-free, or not
            reached).
        spectral_radius: max |z| of the linearised loop (the larger of start and settled).
        gain_margin: The factor on the feedback that makes it unstable (the smaller).
        predicted: The ρ∞ each error needs by the linear model (twin; () otherwise).
        bound: The sampling-period bound at the settled envelopes (twin), or None.
        seconds: Time the screen took [s].
    """

    candidate: Candidate
    kind: str
    reason: str
    loop_gain: float = math.nan
    spectral_radius: float = math.nan
    gain_margin: float = math.nan
    predicted: tuple[float, ...] = ()
    bound: SamplingBound | None = None
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        """The candidate passed every check."""
        return not self.kind


class Screen:
    """Screens candidates on one prepared (sampled) scenario.

    Args:
        scenario: The scenario as the tuner runs it (sampled, its sensors and drives).
        mode: "twin" or "model-free".
        target: λ, the margin target of max |ξ|.
    """

    def __init__(self, scenario: Scenario, mode: str, target: float):
        if mode not in MODES:
            raise PPPinError(f"tuning mode must be one of {', '.join(MODES)}, got {mode!r}")
        if scenario.sampling is None or scenario.controller != "ppc":
            raise PPPinError("the screen needs a sampled PPC scenario")
        self.scenario, self.mode, self.target = scenario, mode, target
        setup = build(scenario)
        self.setup = setup
        self.q0, self.dq0 = np.array(scenario.q0), np.array(scenario.dq0)
        # f(0): what the force sensor reads at the start (the plane was placed for it)
        self.f0 = setup.dynamics.contact_state(self.q0, self.dq0).normal_force
        self.period = scenario.sampling.control_period
        self.horizon = scenario.simulation.horizon
        self.samples = round(self.horizon / self.period)
        self.sensors = setup.simulator.sensors
        self.names = setup.task.error_names
        self.rows = self._task_rows()
        tip = setup.kinematics.evaluate(self.q0, self.dq0)
        self.e0 = setup.task.errors(0.0, tip.position, self.f0, tip.rotation)
        self.floor: NoiseFloor = noise_floor(
            self.rows[:-1], self.names, self.sensors, self.period, self.horizon, target
        )
        limits = setup.simulator.limits
        self.effort = limits.effort
        rate = setup.simulator.actuators.rate_limit
        self.rate_step = np.broadcast_to(np.asarray(rate, float), self.effort.shape) * self.period
        self.k = gaussian_quantile(self.samples)
        encoders = self.sensors.encoders
        position_std = math.hypot(encoders.noise_std, encoders.resolution / math.sqrt(12.0))
        velocity_std = encoders.velocity_noise_std if encoders.velocity == "measured" else 0.0
        nv = self.q0.size
        self.stds = np.concatenate(
            [np.full(nv, position_std), np.full(nv, velocity_std), [self.sensors.force.noise_std]]
        )
        self.twin = mode == "twin"
        self._starts: dict[tuple, str] = {}
        self.path, self.path_problem = self._rollout()
        if self.twin:
            dyn = setup.dynamics
            self.compensation = setup.simulator.compensation
            self.drive_torque = (
                np.zeros(nv)
                if self.compensation is None
                else self.compensation.torque(self.q0, self.dq0)
            )
            self.drive_jacobians: FeedbackJacobians | None = (
                None
                if self.compensation is None
                else feedback_jacobians(
                    lambda q, dq, f: self.compensation.torque(q, dq),
                    self.q0,
                    self.dq0,
                    self.f0,
                    1.0,
                )
            )
            self.plant = plant_jacobians(dyn, self.q0, self.dq0, self.drive_torque)
            n_x = 2 * nv
            self.hold = zero_order_hold(self.plant.A, self.plant.B, self.period)
            self.integral = zero_order_hold(self.plant.A, np.eye(n_x), self.period)[1]
            # what holds the arm still against gravity and the contact force (payload included)
            self.holding = dyn.clone().inverse_dynamics(self.q0, np.zeros(nv), np.zeros(nv))
            law = dyn.contact.normal_law if dyn.contact is not None else None
            self.stiffness = (
                law.stiffness(law.penetration(self.f0)) if law is not None and self.f0 > 0 else 0.0
            )
            self.reference_acceleration = self._reference_acceleration()
            # the loop gain along the path on every plant the result must hold on: the
            # scenario's and, with a [plant] perturbation, the nominal arm (a payload makes
            # the arm heavier: the nominal one has the larger M⁻¹K)
            plants = [dyn] + self._nominal_plants()
            self.path_masses = [p.mass_matrix(q) for p in plants for _, q, _ in self.path]
            self.path_plants = [point for p in plants for point in self._path_plants(p)]
            zero = np.zeros(nv)
            self.holding_peak = np.max(
                [np.abs(dyn.clone().inverse_dynamics(q, zero, zero)) for _, q, _ in self.path],
                axis=0,
            )

    def _nominal_plants(self) -> list:
        """The nominal arm's plant (without the `[plant]` perturbation), if there is one."""
        plant = self.scenario.plant
        if plant is None or plant.is_identity or self.scenario.source is None:
            return []
        nominal = parse_scenario(apply_overrides(self.scenario.source, {"plant": {}}), "nominal")
        return [build(nominal).dynamics]

    def _path_plants(self, dyn) -> list[tuple[float, PlantJacobians, tuple]]:
        """The plant linearised at `PATH_PLANTS` points of the path, moving as the path does.

        At the path's velocity the contact friction slides (its tanh saturates) or sticks as
        it will in the run; the torque is the one that holds each state.
        """
        picks = np.unique(np.linspace(0, len(self.path) - 1, PATH_PLANTS).round().astype(int))
        plants = []
        for i in picks:
            t, q, dq = self.path[i]
            torque = dyn.clone().inverse_dynamics(q, dq, np.zeros_like(q))
            plant = plant_jacobians(dyn, q, dq, torque)
            plants.append((t, plant, zero_order_hold(plant.A, plant.B, self.period)))
        return plants

    def _path_margin(self, velocity_gain: np.ndarray) -> tuple[float, float]:
        """The smallest gain margin of the velocity loop along the path, and where it is.

        The loop: the plant with its damping and friction, θ̇ fed back by the gain K.
        """
        nv = self.q0.size
        law = FeedbackJacobians(np.zeros((nv, nv)), velocity_gain, np.zeros(nv), np.zeros(nv))
        tolerance = math.exp(GROWTH_RATE * self.period)
        worst, where = math.inf, 0.0
        for t, plant, hold in self.path_plants:
            model = loop_model(plant, law, None, self.period, self.sensors, hold)
            margin = gain_margin(model, stable=tolerance)
            if margin < worst:
                worst, where = margin, t
        return worst, where

    def joint_stiffness(self, candidate: Candidate) -> np.ndarray:
        """The stiffness the controller's position and orientation rows put on each joint.

        −diag ∂τ/∂θ [N m/rad] as the envelopes end (or at the start when e(0) does not fit
        them), at least 0.
        """
        settles = bool(np.all(np.abs(self.e0) < self.target * self.rho_inf(candidate)))
        controller = self._controller(candidate, settles)
        jacobians = feedback_jacobians(
            lambda q, dq, f: controller.torque(0.0, q, dq, f), self.q0, self.dq0, self.f0, 1e-4
        )
        return np.maximum(-np.diag(jacobians.K_q), 0.0)

    def path_loop_gain(self, gain: np.ndarray, where: bool = False):
        """The largest T_s λ_max(M⁻¹K) along the path for the velocity gain K (twin), and its t.

        Over every plant corner's path (`path_masses`).
        """
        values = [velocity_loop_gain(m, -gain, self.period) for m in self.path_masses]
        worst = int(np.argmax(values))
        t = self.path[worst % len(self.path)][0]
        return (values[worst], t) if where else values[worst]

    def _rollout(self) -> tuple[list[tuple[float, np.ndarray]], str]:
        """The joint path the task asks for, [(t, θ, θ̇)]: θ̇ = θ̇_r(t, θ), the velocity loop exact.

        The scenario's own controller gives θ̇_r (kinematics only, Eq. (24)); the force is
        taken at the middle of its envelope; the path is integrated with the midpoint rule
        (`ROLLOUT_STEPS`, at most one step per period), where it stays inside the
        envelopes. Returns the path
        [(t, θ)] and what makes it infeasible ("": nothing): a joint position or velocity
        limit, or a singular task Jacobian.
        """
        setup = self.setup
        controller, task, robot = setup.controller, setup.task, setup.robot
        controller.reset(self.q0, self.dq0, self.f0, self.period)
        bound = controller.envelopes
        centre = 0.5 * (bound.lower[-1] + bound.upper[-1])  # ξ_f at the middle of its bounds
        lower, upper = robot.position_limits
        speed = robot.velocity_limit
        q, dq = self.q0.copy(), self.dq0.copy()
        steps = max(PATH_POINTS, min(ROLLOUT_STEPS, self.samples))
        dt = self.horizon / steps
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

    def _task_rows(self) -> np.ndarray:
        """∂e/∂θ at q0 by central differences of the task's errors (force row: nᵀ J_v)."""
        kinematics, task = self.setup.kinematics, self.setup.task
        nv = self.q0.size

        def errors(q: np.ndarray) -> np.ndarray:
            tip = kinematics.evaluate(q, np.zeros(nv))
            return task.errors(0.0, tip.position, self.f0, tip.rotation)

        rows = np.zeros((len(self.names), nv))
        for j in range(nv):
            step = np.zeros(nv)
            step[j] = 1e-7
            rows[:, j] = (errors(self.q0 + step) - errors(self.q0 - step)) / 2e-7
        tip = kinematics.evaluate(self.q0, np.zeros(nv))
        rows[-1] = task.plane.normal @ tip.jacobian[:3]
        return rows

    def _reference_acceleration(self) -> np.ndarray:
        """The largest θ̈_r = A⁺ (Eᵀ p̈_d, 0, f̈_d/∂f) on a grid over the horizon [rad/s²]."""
        task = self.setup.task
        basis = task.plane.basis
        pseudo = np.linalg.pinv(self.rows)
        largest = np.zeros(self.q0.size)
        for t in np.linspace(0.0, self.horizon, 201):
            wanted = np.zeros(len(self.names))
            wanted[:2] = basis.T @ task.position.evaluate(t)[2]
            if self.stiffness > 0:
                wanted[-1] = task.force.evaluate(t)[2][0] / self.stiffness
            joints = pseudo @ wanted
            if joints @ self.plant.mass @ joints > largest @ self.plant.mass @ largest:
                largest = joints
        return largest

    def _controller(self, candidate: Candidate, settled: bool) -> PrescribedPerformanceController:
        """The candidate's controller, reset at the start (raises when it cannot start)."""
        task = apply_envelopes(self.setup.task, dict(candidate.envelopes), settled)
        controller = PrescribedPerformanceController(self.setup.kinematics, task, candidate.gains())
        # the contact guarantee over the horizon is `_start`'s (once per envelope choice)
        controller.reset(self.q0, self.dq0, self.f0, self.period)
        return controller

    def _start(self, candidate: Candidate) -> str:
        """Why the candidate's envelopes cannot start (e(0), cases A/B), or ""; cached."""
        key = candidate.envelopes
        if key not in self._starts:
            task = apply_envelopes(self.setup.task, dict(key))
            tip = self.setup.kinematics.evaluate(self.q0, self.dq0)
            try:
                task.bind(tip.position, self.f0, self.horizon, tip.rotation)
                self._starts[key] = ""
            except InfeasibleSpecificationError as exc:
                self._starts[key] = f"cannot start: {exc}"
        return self._starts[key]

    def rho_inf(self, candidate: Candidate) -> np.ndarray:
        """ρ∞ of every task error under the candidate."""
        return np.array(
            [candidate.envelope(kind_of(name, self.names)).rho_inf for name in self.names]
        )

    def screen(self, candidate: Candidate) -> ScreenResult:
        """Run the checks on one candidate (see the module docstring)."""
        start = time.perf_counter()
        result = self._screen(candidate)
        return result._replace(seconds=time.perf_counter() - start)

    def _screen(self, candidate: Candidate) -> ScreenResult:
        for kind, choice in candidate.envelopes:
            rho0 = self._rho0(kind)
            if not 0 < choice.rho_inf < rho0:
                return ScreenResult(
                    candidate,
                    "range",
                    f"{kind} rho_inf {choice.rho_inf:.3g} is not in (0, rho0 = {rho0:.3g})",
                )
        if self.path_problem:
            return ScreenResult(candidate, "kinematics", self.path_problem)
        rho = self.rho_inf(candidate)
        low = np.flatnonzero(rho < self.floor.rho_inf)
        if low.size:
            i = low[0]
            return ScreenResult(
                candidate,
                "noise floor",
                f"rho_{self.names[i]} inf {rho[i]:.3g} < {self.floor.rho_inf[i]:.3g}: the "
                f"sensors' error bound {self.floor.bound[i]:.3g} must fit in the "
                f"{1 - self.target:.0%} of the envelope the margin target leaves",
            )
        problem = self._start(candidate)
        if problem:
            return ScreenResult(candidate, "start", problem)
        controllers = {}
        # the loop as the envelopes end, linearised at q0, only if e(0) fits inside them
        settles = bool(np.all(np.abs(self.e0) < self.target * self.rho_inf(candidate)))
        for settled in (False, True) if settles else (False,):
            try:
                controllers[settled] = self._controller(candidate, settled)
            except InfeasibleSpecificationError as exc:
                return ScreenResult(candidate, "start", f"cannot start: {exc}")
        checks = []
        for settled, controller in controllers.items():

            def law(q, dq, f, controller=controller):
                return controller.torque(0.0, q, dq, f)

            step = 1e-4 * min(candidate.envelope("force").rho_inf, 1.0)
            try:
                # on the reference velocity (s_q = 0): the loop's local behaviour, not the
                # start-up transient of an arm at rest whose q'_r(0) is not
                on_reference = controller.signals(0.0, self.q0, self.dq0, self.f0).dq_r
                jacobians = feedback_jacobians(law, self.q0, on_reference, self.f0, step)
                start = law(self.q0, self.dq0, self.f0)
            except InadmissibleStateError as exc:
                return ScreenResult(
                    candidate, "start", f"cannot start: e(0) lies on an envelope's bound ({exc})"
                )
            failed = self._torque(candidate, jacobians._replace(torque=start), settled)
            if failed is not None:
                return failed
            checks.append(jacobians)
        if not self.twin:
            return ScreenResult(candidate, "", "")
        # the robustifying gain on the path: at q0 as the envelopes start (its bracket holds
        # ρ_f(0)) and as they end; a task that starts off its path has a start-up value
        # that says nothing about the path: then D alone
        robust = (
            max(c.diagnostics()["robust_gain"] for c in controllers.values()) if settles else 0.0
        )
        damping = np.diag(np.broadcast_to(candidate.damping, self.q0.shape)) + robust * np.eye(
            self.q0.size
        )
        return self._loop(candidate, checks[0], checks[-1], damping)

    def _rho0(self, kind: str) -> float:
        task = self.setup.task
        if kind == "position":
            return task.position_envelopes[0].rho0
        if kind == "force":
            return task.force_envelope.rho0
        return task.orientation.envelopes[0].rho0

    def _torque(
        self, candidate: Candidate, jacobians: FeedbackJacobians, settled: bool
    ) -> ScreenResult | None:
        """The torque budget and the torque noise against the drives' limits."""
        force_std = filtered_std(self.sensors, self.period)
        stds = self.stds
        nv = self.q0.size
        noise = np.sqrt(
            (jacobians.K_q**2) @ (stds[:nv] ** 2)
            + (jacobians.K_dq**2) @ (stds[nv : 2 * nv] ** 2)
            + (jacobians.K_f * force_std) ** 2
        )
        when = "as the envelopes end" if settled else "at the start"
        if self.twin:
            planned = np.maximum(np.abs(jacobians.torque + self.drive_torque), self.holding_peak)
        else:
            planned = np.abs(jacobians.torque)
        need = planned + self.k * noise
        share = EFFORT_SHARE[self.mode]
        over = np.flatnonzero(need > share * self.effort)
        if over.size:
            j = over[0]
            return ScreenResult(
                candidate,
                "torque limit",
                f"joint {self.setup.robot.joint_names[j]!r} {when}: {planned[j]:.3g} N m "
                f"+ noise {self.k:.1f} x {noise[j]:.3g} N m > {share:.0%} of its limit "
                f"{self.effort[j]:.3g} N m",
            )
        jump = math.sqrt(2.0) * self.k * noise
        over = np.flatnonzero(jump > self.rate_step)
        if over.size:
            j = over[0]
            return ScreenResult(
                candidate,
                "rate limit",
                f"joint {self.setup.robot.joint_names[j]!r} {when}: the torque noise moves "
                f"{jump[j]:.3g} N m per sample > the rate limit's {self.rate_step[j]:.3g} N m",
            )
        return None

    def _loop(
        self,
        candidate: Candidate,
        start: FeedbackJacobians,
        settled: FeedbackJacobians,
        velocity_gain: np.ndarray,
    ) -> ScreenResult:
        """The linearised sampled loop at the start and settled; the predicted ρ∞ (twin).

        ``velocity_gain``: D + r I, the velocity feedback along the path (r: the
        robustifying gain at q0, the larger of start and settled; 0 when e(0) does not fit
        the settled envelopes).
        """
        radius, margin = 0.0, math.inf
        tolerance = math.exp(GROWTH_RATE * self.period)
        models = {}
        for name, jacobians in (("start", start), ("settled", settled)):
            model = loop_model(
                self.plant, jacobians, self.drive_jacobians, self.period, self.sensors, self.hold
            )
            models[name] = model
            r = spectral_radius(model.plant + model.feedback)
            g = gain_margin(model, stable=tolerance)
            radius, margin = max(radius, r), min(margin, g)
        loop_gain, worst = self.path_loop_gain(velocity_gain, where=True)
        path_margin, where = self._path_margin(-velocity_gain)
        numbers = dict(
            loop_gain=loop_gain, spectral_radius=radius, gain_margin=min(margin, path_margin)
        )
        if path_margin < REQUIRED_GAIN_MARGIN:
            return ScreenResult(
                candidate,
                "loop gain",
                f"the sampled velocity loop along the path has a gain margin of "
                f"{path_margin:.3g} < {REQUIRED_GAIN_MARGIN:g} (at t = {where:.3g} s; "
                f"T_s lambda_max(M^-1 K) up to {loop_gain:.3g} at t = {worst:.3g} s)",
                **numbers,
            )
        if radius > tolerance or margin < REQUIRED_GAIN_MARGIN:
            stability = "unstable" if radius > tolerance else "stable"
            return ScreenResult(
                candidate,
                "loop gain",
                f"linearised sampled loop {stability} (max |z| {radius:.6g}), gain margin "
                f"{margin:.3g} < {REQUIRED_GAIN_MARGIN:g}; T_s lambda_max(M^-1 K) = "
                f"{loop_gain:.3g}",
                **numbers,
            )
        predicted = self._predicted(candidate, models["settled"], settled)
        bound = self.bound(candidate, settled)
        return ScreenResult(candidate, "", "", predicted=predicted, bound=bound, **numbers)

    def _predicted(self, candidate: Candidate, model, settled: FeedbackJacobians) -> tuple:
        """The ρ∞ each error needs by the linearised loop.

        The offset the unknown residual leaves plus k σ of the noise, over λ, and never
        below the noise floor.
        """
        nv = self.q0.size
        drift = self.plant.drift.copy()
        drift[nv:] = np.linalg.solve(
            self.plant.mass, settled.torque + self.drive_torque - self.holding
        )
        offset = steady_state(model, drift, self.integral)[:nv]
        errors = self.rows[:-1] @ offset
        force = self.plant.force_row[:nv] @ offset
        covariance = noise_covariance(model, self.stds, self.samples)[: 2 * nv, : 2 * nv]
        rows = np.zeros((len(self.names), 2 * nv))
        rows[:-1, :nv] = self.rows[:-1]
        rows[-1] = self.plant.force_row
        spread = np.sqrt(np.maximum(np.diag(rows @ covariance @ rows.T), 0.0))
        need = (np.abs(np.append(errors, force)) + self.k * spread) / self.target
        return tuple(np.maximum(need, self.floor.rho_inf).tolist())

    def bound(self, candidate: Candidate, settled: FeedbackJacobians) -> SamplingBound:
        """The sampling-period bound (`sampling_bound`) at the candidate's settled loop.

        Its static residual: the torque that holds the arm still (the unknown payload's
        weight, the contact force) less the drives' compensation and the controller's own
        command there; its drift: the largest reference acceleration
        θ̈_r = A⁺ (Eᵀ p̈_d, 0, f̈_d/∂f) over the horizon.
        """
        rates = np.full(len(self.names), candidate.alpha)
        rates[-1] = candidate.beta
        return sampling_bound(
            self.plant.mass,
            -settled.K_dq,
            self.rows,
            rates,
            self.rho_inf(candidate),
            self.holding - self.drive_torque - settled.torque,
            self.reference_acceleration,
            self.target,
            self.stiffness,
        )
