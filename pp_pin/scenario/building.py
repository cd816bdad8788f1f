"""Building a scenario: robot, plane, plant, task, controller and simulator; running it."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .. import preflight
from ..baselines import (
    GravityModel,
    ImpedanceController,
    ImpedanceGains,
    ParallelForcePositionController,
    PDPIGains,
)
from ..contact import ContactModel
from ..contact.contact_model import plane_under_tip
from ..control import Controller, PassiveController, PrescribedPerformanceController
from ..dynamics import GroundTruthDynamics
from ..exceptions import (
    ContactGuaranteeError,
    EnvelopeError,
    InfeasibleSpecificationError,
    ScenarioError,
    ScenarioInfeasibleError,
)
from ..kinematics import KinematicModel
from ..mujoco_plant import MujocoPlant
from ..orientation import OrientationTarget
from ..plane import Plane
from ..robot import Robot
from ..simulation import SampledSimulator, SimulationResult, Simulator
from ..task import ForcePositionTask
from ..trajectories import Shifted
from .reading import check_robot
from .spec import Scenario

BASELINES = {"pd_pi": PDPIGains, "impedance": ImpedanceGains}
"""Baseline controller types → their gains; every gain key defaults to the paper arm's."""


class Setup(NamedTuple):
    """Everything a scenario builds."""

    robot: Robot
    kinematics: KinematicModel
    plane: Plane | None
    dynamics: GroundTruthDynamics
    task: ForcePositionTask | None
    controller: Controller
    simulator: Simulator | SampledSimulator


def build(scenario: Scenario) -> Setup:
    """Load the robot, place the plane and assemble plant, controller and simulator."""
    preflight.before_build(scenario)  # sizes and references, before the robot is loaded
    robot = check_robot(scenario)
    kinematics = KinematicModel(robot.model, robot.tip_frame)
    preflight.with_robot(scenario, kinematics.evaluate(scenario.q0, scenario.dq0).jacobian)
    plane = contact = None
    if scenario.contact is not None:
        spec = scenario.contact
        try:
            if spec.plane.point is not None:
                plane = Plane(spec.plane.point, spec.plane.normal, spec.plane.tangent)
            else:
                placed = plane_under_tip(
                    kinematics.tip_position(scenario.q0),
                    spec.plane.normal,
                    spec.tip_radius,
                    spec.normal_law,
                    spec.plane.initial_force,
                )
                plane = Plane(placed.point, placed.normal, spec.plane.tangent)
        except InfeasibleSpecificationError as exc:
            raise ScenarioError(f"contact.plane: {exc}") from None
        contact = ContactModel(plane, spec.normal_law, spec.friction, spec.tip_radius)
    # the plant alone gets the perturbed arm; the controller's kinematics come from `robot`
    try:
        plant_robot = robot if scenario.plant is None else scenario.plant.apply(robot)
    except InfeasibleSpecificationError as exc:  # a payload out of proportion to the arm
        raise ScenarioError(f"plant: {exc}") from None
    dynamics = GroundTruthDynamics(
        plant_robot, contact, scenario.joint_damping, friction_velocity=scenario.friction_velocity
    )
    task = None if plane is None else build_task(scenario, kinematics, plane, scenario.q0)
    if task is not None:
        _check_penetration(scenario, task)
    sampling = scenario.sampling
    if scenario.controller == "ppc":
        margin = 0.0
        if sampling is not None and sampling.envelope_policy == "saturate":
            margin = scenario.gains.saturation_margin
        try:
            controller: Controller = PrescribedPerformanceController(
                kinematics, task, scenario.gains, margin
            )
        except InfeasibleSpecificationError as exc:
            raise ScenarioError(f"task: {exc}") from None
    elif scenario.controller in BASELINES:
        controller = _baseline_controller(scenario, robot, kinematics, task)
    else:
        controller = PassiveController(robot.nv)
    # the PPC's envelopes are its specification; a baseline is not stopped by them
    monitored = None if scenario.controller in BASELINES else task
    # the drives' model is the URDF as loaded: a [plant] perturbation is unknown to them
    try:
        if sampling is None:
            simulator: Simulator | SampledSimulator = Simulator(
                dynamics,
                controller,
                monitored,
                scenario.simulation,
                scenario.actuators,
                robot.model,
            )
        else:
            simulator = SampledSimulator(
                dynamics,
                controller,
                monitored,
                scenario.simulation,
                sampling,
                scenario.sensors,
                scenario.actuators,
                robot.model,
            )
    except InfeasibleSpecificationError as exc:  # e.g. a URDF without effort limits
        message = str(exc)
        named = message.startswith("actuators.")
        raise ScenarioError(message if named else f"actuators.effort_limit: {message}") from None
    if scenario.mujoco is not None:
        simulator.engine = _mujoco_plant(scenario, robot, dynamics, task)
    simulator.scenario_data = scenario.source
    if monitored is not None:
        _check_start(scenario, simulator, monitored)
    return Setup(robot, kinematics, plane, dynamics, task, controller, simulator)


PENETRATION_SAMPLES = 2001
"""Times of the horizon at which the peak desired force is looked for."""


def static_penetration(scenario: Scenario, task: ForcePositionTask) -> tuple[float, float]:
    """The peak desired force over the horizon [N] and the contact's penetration at it [m].

    At rest the contact carries the desired force f_d: χ = law⁻¹(max f_d).
    """
    times = np.linspace(0.0, scenario.simulation.horizon, PENETRATION_SAMPLES)
    peak = float(task.force.sample(times)[:, 0].max())
    return peak, float(scenario.contact.normal_law.penetration(max(peak, 0.0)))


def _check_penetration(scenario: Scenario, task: ForcePositionTask) -> None:
    """Refuse a task whose desired force presses the tip through the surface.

    The static penetration at the peak desired force (`static_penetration`) must stay
    below the tip radius; a run would end ``diverged``.
    """
    radius = scenario.contact.tip_radius
    if radius <= 0:
        return
    peak, chi = static_penetration(scenario, task)
    if chi >= radius:
        raise ScenarioInfeasibleError(
            f"task.force and contact.tip_radius: the peak desired force {peak:.4g} N presses "
            f"the tip {chi:.4g} m into the surface at rest (contact.normal_force), at least "
            f"its radius {radius:g} m: raise contact.tip_radius or the stiffness, or lower "
            "the desired force"
        )


def _mujoco_plant(
    scenario: Scenario,
    robot: Robot,
    dynamics: GroundTruthDynamics,
    task: ForcePositionTask | None,
) -> MujocoPlant:
    """MuJoCo's plant of a sampled scenario (``[plant] engine = "mujoco"``).

    The contact mapping's operating force is f(0) at q0 when the tip starts in contact,
    else the mean desired force over the horizon (1 N without a task).

    Raises:
        ScenarioError: A continuous run, or what MuJoCo cannot take, naming the key.
    """
    if scenario.sampling is None:
        raise ScenarioError(
            'simulation.mode: plant.engine = "mujoco" runs the sampled loop only (mode = '
            '"sampled"); the continuous (Radau) loop integrates pp_pin\'s own plant'
        )
    force = 0.0
    contact = dynamics.contact
    if contact is not None:
        force = dynamics.contact_state(scenario.q0, np.zeros_like(scenario.q0)).normal_force
        if not force > 0 and task is not None:
            times = np.linspace(0.0, scenario.simulation.horizon, 201)
            force = float(np.mean(task.force.sample(times)[:, 0]))
    return MujocoPlant(
        robot, dynamics, scenario.plant, force if force > 0 else 1.0, scenario.mujoco
    )


def build_task(
    scenario: Scenario, kinematics: KinematicModel, plane: Plane, q0: np.ndarray
) -> ForcePositionTask | None:
    """The scenario's task on ``plane``, its relative references bound at q0 [rad].

    A position reference with ``origin = "initial_tip"`` is shifted to the tip at q0, an
    orientation target ``"initial"`` is the tip's orientation at q0 (None: no task).
    """
    t = scenario.task
    if t is None:
        return None
    target = None
    if t.orientation is not None:
        spec = t.orientation
        rotation = spec.rotation
        if rotation is None:
            rotation = kinematics.evaluate(q0, np.zeros(kinematics.nv)).rotation
        try:
            target = OrientationTarget(
                rotation, spec.components, (spec.envelope,) * len(spec.components)
            )
        except InfeasibleSpecificationError as exc:
            raise ScenarioError(f"task.orientation: {exc}") from None
    position = t.position
    if t.relative_position:
        position = Shifted(position, kinematics.tip_position(q0))
    return ForcePositionTask(
        plane, position, t.force, t.position_envelopes, t.force_envelope, target
    )


def _check_start(
    scenario: Scenario, simulator: Simulator | SampledSimulator, task: ForcePositionTask
) -> None:
    """The checks of a run's start, made once: the run from q0 reuses them.

    An error names the scenario key.
    """
    try:
        simulator.check_start(scenario.q0, scenario.dq0)
    except (EnvelopeError, ContactGuaranteeError) as exc:
        key = _envelope_key(task, getattr(exc, "signal", "f"))
        raise ScenarioInfeasibleError(f"{key}: {exc}") from exc
    except InfeasibleSpecificationError as exc:  # the tip not in contact, or too deep
        raise ScenarioInfeasibleError(f"contact.plane: {exc}") from exc


def _baseline_controller(
    scenario: Scenario, robot: Robot, kinematics: KinematicModel, task: ForcePositionTask
) -> Controller:
    """A baseline with gravity compensation from the URDF's (nominal) model, not the plant."""
    gravity = GravityModel(robot.model)
    cls = ParallelForcePositionController if scenario.controller == "pd_pi" else ImpedanceController
    try:
        return cls(kinematics, task, scenario.gains, gravity)
    except InfeasibleSpecificationError as exc:
        raise ScenarioError(f"controller.type: {exc}") from None


def _envelope_key(task: ForcePositionTask, signal: str) -> str:
    """The scenario key of the envelope of error ``signal``."""
    index = task.error_names.index(signal)
    if index < 2:
        return "task.envelope.position"
    if signal == task.error_names[-1]:
        return "task.envelope.force"
    return "task.orientation.envelope"


def run_scenario(
    scenario: Scenario, progress: Callable[[float], None] | None = None
) -> SimulationResult:
    """Build and simulate a scenario; the metrics carry its name.

    Raises:
        ScenarioInfeasibleError: An envelope that cannot hold at the start, naming its
            scenario key.
    """
    setup = build(scenario)
    try:
        result = setup.simulator.run(scenario.q0, scenario.dq0, progress)
    except (EnvelopeError, ContactGuaranteeError) as exc:
        key = _envelope_key(setup.task, getattr(exc, "signal", "f"))
        raise ScenarioInfeasibleError(f"{key}: {exc}") from exc
    result.metrics = {"scenario": scenario.name, **result.metrics}
    return result
