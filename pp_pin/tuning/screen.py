"""The fast screen: reject a candidate before simulating it, and say why.

Checks in order, each cheaper than the next (the first failure is the reason):

1. **range**: every ρ∞ below its ρ0 (an envelope needs ρ0 > ρ∞ > 0);
   **kinematics**: the joint path the task asks for (θ̇ = θ̇_r with every error at 0,
   integrated once) stays inside the joints' position and velocity limits, away from
   singular task Jacobians;
2. **noise floor**: every ρ∞ above what the sensors permit (`noise_floor`);
3. **start**: e(0) strictly inside the envelopes (not on a bound) and the contact
   guarantee (cases A/B);
4. **torque limit** / **rate limit** / **chatter**: the torque at the start, what holds
   the arm still (twin), and the torque noise the sensors make through the controller's
   gains, inside the drives' limits, and its step from sample to sample under the ringing
   measure's (`pp_pin.simulation.smoothness`);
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
    InfeasibleSpecificationError,
    PPPinError,
)
from ..scenario import Scenario, apply_overrides, build, parse_scenario
from .candidate import Candidate, apply_envelopes, kind_of
from .linear_loop import (
    FeedbackJacobians,
    PlantJacobians,
    feedback_jacobians,
    gain_margin,
    loop_model,
    plant_jacobians,
    velocity_loop_gain,
    zero_order_hold,
)
from .noise_floor import NoiseFloor, gaussian_quantile, noise_floor
from .rollout import task_path
from .sampling_bound import SamplingBound

MODES = ("twin", "model-free")
# the linearised loop must stay stable with twice its feedback: a sampled velocity loop of
# gain g = T_s λ(M⁻¹K) has its pole at 1 − g, stable up to g = 2 but alternating in sign
# from sample to sample (ringing, noise amplified near the Nyquist rate) beyond g = 1; a
# margin of 2 keeps g <= 1. The simulations judge the rest
REQUIRED_GAIN_MARGIN = 2.0
PATH_PLANTS = 4  # points of the path where the twin linearises the plant (per plant corner)
GROWTH_RATE = 0.1  # [1/s] a mode growing slower than this counts as stable (null space)
EFFORT_SHARE = {"twin": 0.9, "model-free": 0.5}  # the share of the effort limit a candidate
# may plan to use (model-free: the rest is for the drives' compensation it cannot compute)


class ScreenResult(NamedTuple):
    """A candidate's screen.

    Attributes:
        candidate: The candidate.
        kind: "" (passed) or the check that failed: "range", "kinematics", "noise floor",
            "start", "torque limit", "rate limit", "chatter", "loop gain".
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
        # the drive profile's rate limit [N m/s] (inf: none), per joint
        self.rate_step = setup.simulator.drives.torque_rate * self.period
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
        self.path, self.path_problem = task_path(self)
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

    def path_margin(self, velocity_gain: np.ndarray) -> tuple[float, float]:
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
        controller = self.controller(candidate, settles)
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
        rows[-1] = task.force_row(tip.jacobian)
        return rows

    def _reference_acceleration(self) -> np.ndarray:
        """The largest θ̈_r = A⁺ (Eᵀ p̈_d, 0, f̈_d/∂f) on a grid over the horizon [rad/s²]."""
        task = self.setup.task
        pseudo = np.linalg.pinv(self.rows)
        largest = np.zeros(self.q0.size)
        for t in np.linspace(0.0, self.horizon, 201):
            wanted = np.zeros(len(self.names))
            wanted[:2] = task.tangent_rows(task.position.evaluate(t)[2][:, None])[:, 0]
            if self.stiffness > 0:
                wanted[-1] = task.force.evaluate(t)[2][0] / self.stiffness
            joints = pseudo @ wanted
            if joints @ self.plant.mass @ joints > largest @ self.plant.mass @ largest:
                largest = joints
        return largest

    def controller(self, candidate: Candidate, settled: bool) -> PrescribedPerformanceController:
        """The candidate's controller, reset at the start (raises when it cannot start)."""
        task = apply_envelopes(self.setup.task, dict(candidate.envelopes), settled)
        controller = PrescribedPerformanceController(self.setup.kinematics, task, candidate.gains())
        # the contact guarantee over the horizon is `start_problem`'s (once per envelope choice)
        controller.reset(self.q0, self.dq0, self.f0, self.period)
        return controller

    def start_problem(self, candidate: Candidate) -> str:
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
        from .checks import run_checks  # the checks module builds on this one

        result = run_checks(self, candidate)
        return result._replace(seconds=time.perf_counter() - start)

    def rho0(self, kind: str) -> float:
        """ρ0 of an envelope family: position, force or orientation."""
        task = self.setup.task
        if kind == "position":
            return task.position_envelopes[0].rho0
        if kind == "force":
            return task.force_envelope.rho0
        return task.orientation.envelopes[0].rho0
