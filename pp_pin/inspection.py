"""Before a run: what a robot offers a scenario, and what a scenario implies (no simulation).

`inspect_robot` (``pp-pin robot``) lists a URDF arm's joints, frames, mass and tip pose, and
can suggest a starting configuration with the tool pointing down onto a horizontal plane.
`check_scenario` (``pp-pin check``) is a dry run: the scenario with its defaults filled in,
the plane's placement, the static penetration at the peak desired force, the physics step
and what limits it, the loop gain at q0 and the expected run time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from .exceptions import UsageError

TOOL_AXES = ("x", "y", "z", "-x", "-y", "-z")
"""The tip frame's axes a tool can point along (``--tool-axis``)."""

SUGGESTION_STARTS = 24  # seeded random starts of the suggestion's search
SUGGESTION_TOLERANCE_DEG = 1.0  # a pose whose tool axis is within this of vertical counts


class JointInfo(NamedTuple):
    """One joint of the arm, in the order of the joint coordinates θ.

    Attributes:
        name: The URDF joint's name.
        type: ``revolute``, ``continuous`` or ``prismatic``.
        lower: Lower position limit [rad or m] (-inf: none).
        upper: Upper position limit [rad or m] (inf: none).
        effort: Effort limit [N m or N].
        velocity: Velocity limit [rad/s or m/s].
        friction: Coulomb friction F_c of ``<dynamics friction>`` [N m or N].
        damping: Viscous damping B of ``<dynamics damping>`` [N m s/rad].
    """

    name: str
    type: str
    lower: float
    upper: float
    effort: float
    velocity: float
    friction: float
    damping: float


class FrameInfo(NamedTuple):
    """A frame on the arm (one a joint moves): a candidate tip frame.

    Attributes:
        name: The frame's name (``robot.tip_frame``).
        joint: The joint that moves it.
    """

    name: str
    joint: str


class SuggestedPose(NamedTuple):
    """A starting configuration with the tool pointing down.

    Attributes:
        q0: Joint coordinates [rad or m] (``robot.q0``).
        tip_position: The tip's position there, world [m].
        axis_error_deg: Angle between the tool axis and the downward vertical [deg].
        min_singular_value: Smallest singular value of the tip's position Jacobian there
            [m/rad]: how freely the tip moves in every direction (0: a singularity).
    """

    q0: tuple[float, ...]
    tip_position: tuple[float, float, float]
    axis_error_deg: float
    min_singular_value: float


class RobotReport(NamedTuple):
    """What ``pp-pin robot`` prints.

    Attributes:
        name: The model's name.
        urdf: The URDF file read.
        tip_frame: The tip frame the pose is given for.
        q0: The joint coordinates of the pose [rad or m].
        tip_position: The tip's position at q0, world [m].
        tip_rotation: The tip's orientation at q0 (3 × 3, rows).
        mass: The model's total mass [kg].
        joints: The moving joints.
        frames: The frames on the arm, candidates for ``robot.tip_frame``.
        locked: The joints locked at a value (``robot.locked_joints``).
        suggestion: A q0 with the tool pointing down, when asked for.
    """

    name: str
    urdf: str
    tip_frame: str
    q0: tuple[float, ...]
    tip_position: tuple[float, float, float]
    tip_rotation: tuple[tuple[float, float, float], ...]
    mass: float
    joints: tuple[JointInfo, ...]
    frames: tuple[FrameInfo, ...]
    locked: tuple[tuple[str, float], ...]
    suggestion: SuggestedPose | None


def joint_type(joint: Any) -> str:
    """``revolute``, ``continuous`` or ``prismatic`` of a Pinocchio joint model."""
    short = joint.shortname()
    if "RUB" in short or "RevoluteUnboundedUnaligned" in short:
        return "continuous"
    if short.startswith(("JointModelP", "JointModelPrismatic")):
        return "prismatic"
    return "revolute"


def default_tip_frame(model: Any) -> str:
    """The last frame moved by the last joint: usually the flange or the tool."""
    last = model.njoints - 1
    return [f.name for f in model.frames if f.parentJoint == last][-1]


def inspect_robot(
    source: str,
    tip_frame: str | None = None,
    q0: Sequence[float] | None = None,
    locked_joints: Mapping[str, float] | None = None,
    suggest: bool = False,
    tool_axis: str = "z",
    seed: int = 0,
) -> RobotReport:
    """The joints, frames, mass and tip pose of an arm (see the module docstring).

    Args:
        source: A URDF path, a bundled URDF name or an example-robot-data name.
        tip_frame: The tip frame (default: the last frame the last joint moves).
        q0: Joint coordinates of the pose [rad or m] (default: 0, clipped to the limits).
        locked_joints: Joints to lock at a value [rad or m], as ``robot.locked_joints``.
        suggest: Also search a q0 with ``tool_axis`` pointing down (`suggest_q0`).
        tool_axis: The tip frame's axis along the tool, one of `TOOL_AXES`.
        seed: Seed of the suggestion's random starts.

    Raises:
        UsageError: A q0 of the wrong length or a tool axis that is not one of `TOOL_AXES`.
        RobotModelError: A URDF pp_pin cannot use (the message says why).
        FrameNotFoundError: An unknown tip frame (the message lists the frames).
    """
    import pinocchio as pin

    from .robot import arm_model, load_robot, resolve_urdf

    if tool_axis not in TOOL_AXES:
        raise UsageError(f"tool axis must be one of {', '.join(TOOL_AXES)}, got {tool_axis!r}")
    if tip_frame is None:
        tip_frame = default_tip_frame(arm_model(*resolve_urdf(source), locked_joints)[0])
    robot = load_robot(source, tip_frame, locked_joints)
    model = robot.model
    lower, upper = robot.position_limits
    if q0 is None:
        theta = np.clip(np.zeros(robot.nv), lower, upper)
    else:
        theta = np.asarray(q0, dtype=float)
        if theta.shape != (robot.nv,):
            raise UsageError(
                f"q0 must have {robot.nv} values, one per joint "
                f"({', '.join(robot.joint_names)}), got {theta.size}"
            )
    position, rotation = _tip_pose(robot, theta)
    joints = tuple(
        JointInfo(
            name,
            joint_type(model.joints[i + 1]),
            float(lower[i]),
            float(upper[i]),
            float(model.effortLimit[i]),
            float(model.velocityLimit[i]),
            float(model.friction[i]),
            float(model.damping[i]),
        )
        for i, name in enumerate(robot.joint_names)
    )
    frames = tuple(
        {
            f.name: FrameInfo(f.name, model.names[f.parentJoint])
            for f in model.frames
            if f.parentJoint > 0 and f.type != pin.FrameType.JOINT  # a joint's frame: its name
        }.values()
    )  # a name once (a URDF link and a fixed joint may share one)
    return RobotReport(
        robot.name,
        str(robot.urdf_path),
        robot.tip_frame,
        tuple(float(v) for v in theta),
        _floats(position),
        tuple(_floats(row) for row in rotation),
        float(pin.computeTotalMass(model)),
        joints,
        frames,
        robot.locked_joints,
        suggest_q0(robot, tool_axis, seed) if suggest else None,
    )


def _floats(values: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def _tip_pose(robot: Any, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tip frame's position [m] and rotation at joint coordinates θ (Pinocchio only)."""
    import pinocchio as pin

    from .joint_coordinates import JointCoordinates

    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, JointCoordinates(model).configuration(theta))
    placement = data.oMf[robot.tip_frame_id]
    return np.array(placement.translation), np.array(placement.rotation)


def suggest_q0(robot: Any, tool_axis: str = "z", seed: int = 0) -> SuggestedPose:
    """A q0 with the tool axis pointing straight down, well away from singularities.

    Damped Gauss–Newton on the tool axis's direction from `SUGGESTION_STARTS` seeded
    random configurations inside the joint limits; among the poses whose axis is within
    `SUGGESTION_TOLERANCE_DEG` of vertical with the tip above the base, the one whose
    position Jacobian has the largest smallest singular value (the tip free to move along
    the plane and into it). An arm that cannot point its tool down (too few joints) gets
    the closest pose found; `SuggestedPose.axis_error_deg` says how close.

    Args:
        robot: A loaded `pp_pin.robot.Robot`.
        tool_axis: The tip frame's axis along the tool, one of `TOOL_AXES`.
        seed: Seed of the random starts.
    """
    sign = -1.0 if tool_axis.startswith("-") else 1.0
    column = "xyz".index(tool_axis[-1])
    down = np.array([0.0, 0.0, -1.0])
    lower, upper = robot.position_limits
    low = np.where(np.isfinite(lower), lower, -math.pi)
    high = np.where(np.isfinite(upper), upper, math.pi)
    rng = np.random.default_rng(seed)

    def axis(theta: np.ndarray) -> np.ndarray:
        return sign * _tip_pose(robot, theta)[1][:, column]

    best: tuple[tuple[bool, float], np.ndarray] | None = None
    for _ in range(SUGGESTION_STARTS):
        theta = low + (high - low) * (0.25 + 0.5 * rng.random(robot.nv))
        for _ in range(30):
            residual = axis(theta) - down
            if np.linalg.norm(residual) < 1e-6:
                break
            jacobian = np.empty((3, robot.nv))
            for j in range(robot.nv):
                step = np.zeros(robot.nv)
                step[j] = 1e-6
                jacobian[:, j] = (axis(theta + step) - axis(theta)) / 1e-6
            damped = jacobian @ jacobian.T + 1e-4 * np.eye(3)
            theta = np.clip(theta - jacobian.T @ np.linalg.solve(damped, residual), low, high)
        score = _pose_score(robot, theta, axis(theta), down)
        if best is None or score > best[0]:
            best = (score, theta)
    assert best is not None
    theta = best[1]
    error = math.degrees(math.acos(float(np.clip(axis(theta) @ down, -1.0, 1.0))))
    return SuggestedPose(
        _floats(theta),
        _floats(_tip_pose(robot, theta)[0]),
        error,
        _position_conditioning(robot, theta),
    )


def _pose_score(
    robot: Any, theta: np.ndarray, axis: np.ndarray, down: np.ndarray
) -> tuple[bool, float]:
    """(axis vertical and tip above the base, the position Jacobian's σ_min) or (False, -error)."""
    error = math.degrees(math.acos(float(np.clip(axis @ down, -1.0, 1.0))))
    tip = _tip_pose(robot, theta)[0]
    if error <= SUGGESTION_TOLERANCE_DEG and tip[2] > 0.0:
        return True, _position_conditioning(robot, theta)
    return False, -error


def _position_conditioning(robot: Any, theta: np.ndarray) -> float:
    """σ_min of the tip's world-aligned position Jacobian at θ [m/rad]."""
    import pinocchio as pin

    from .joint_coordinates import JointCoordinates

    model, data = robot.model, robot.model.createData()
    q = JointCoordinates(model).configuration(theta)
    jacobian = pin.computeFrameJacobian(
        model, data, q, robot.tip_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )[:3]
    return float(np.linalg.svd(jacobian, compute_uv=False)[-1])


class PhysicsStep(NamedTuple):
    """The physics step of a sampled loop and what sets it.

    Attributes:
        step: The advised RK4 step [s].
        substeps: RK4 steps per control period.
        limited_by: The term that sets the step, with its numbers.
        relax: The scenario keys that lengthen it.
        configured: ``simulation.physics_dt`` when the scenario sets it [s], else None.
    """

    step: float
    substeps: int
    limited_by: str
    relax: str
    configured: float | None


class ScenarioCheck(NamedTuple):
    """What ``pp-pin check`` prints.

    Attributes:
        name: The scenario's name.
        resolved: The scenario's TOML data with every default filled in.
        mode: ``continuous`` or ``sampled``.
        control_period: T_s [s] (None: continuous time).
        horizon: The simulated time [s].
        plane_point: A point of the plane, world [m] (None: no contact).
        plane_normal: The plane's normal into the surface (None: no contact).
        tip_position: The tip's position at q0, world [m].
        initial_force: f(0) at q0 [N] (None: no contact).
        peak_desired_force: The largest f_d over the horizon [N] (None: no force task).
        peak_penetration: The static penetration χ at that force [m].
        tip_radius: The tip sphere's radius [m].
        physics_step: The sampled loop's physics step (None: continuous time).
        velocity_gain_rate: λ_max(M⁻¹K) at q0 [1/s], K the controller's velocity gain
            (None: a controller without one).
        loop_gain: T_s λ_max(M⁻¹K) at q0 (None: continuous time or no velocity gain).
        expected_run_time: The run's wall time expected on this machine [s].
        expected_how: How `expected_run_time` was measured.
        seconds: How long the check took [s].
    """

    name: str
    resolved: dict
    mode: str
    control_period: float | None
    horizon: float
    plane_point: tuple[float, float, float] | None
    plane_normal: tuple[float, float, float] | None
    tip_position: tuple[float, float, float]
    initial_force: float | None
    peak_desired_force: float | None
    peak_penetration: float | None
    tip_radius: float | None
    physics_step: PhysicsStep | None
    velocity_gain_rate: float | None
    loop_gain: float | None
    expected_run_time: float
    expected_how: str
    seconds: float


def resolved_data(scenario: Any) -> dict:
    """A scenario's TOML data with every default filled in (the schema's defaults)."""
    from .scenario.reading import validate
    from .scenario.schema import ScenarioFile

    tables = validate(ScenarioFile, scenario.source)
    # warnings=False: a union picked by the value's shape (a table or a list of tables) has
    # no tag to serialise by; pydantic then tries its members in order, which is right here
    return tables.model_dump(mode="json", exclude_none=True, warnings=False)


def physics_step(setup: Any, scenario: Any) -> PhysicsStep | None:
    """The physics step a sampled loop takes at q0 and its cause (None: continuous time)."""
    if scenario.sampling is None:
        return None
    f0 = 0.0
    if setup.dynamics.contact is not None:
        f0 = setup.dynamics.contact_state(scenario.q0, scenario.dq0).normal_force
    advice = setup.simulator.step_advice(scenario.q0, f0)
    period = scenario.sampling.control_period
    configured = scenario.sampling.physics_dt
    step = advice.step if configured is None else configured
    substeps = math.ceil(period / min(step, period) - 1e-9)
    return PhysicsStep(advice.step, substeps, advice.limited_by, advice.relax, configured)


def check_scenario(scenario: Any, probe_periods: int = 200) -> ScenarioCheck:
    """Dry-run a loaded scenario: build it, evaluate it at q0, time a short probe.

    Args:
        scenario: A loaded `pp_pin.scenario.Scenario`.
        probe_periods: Control periods of the probe run that times a sampled loop (a
            continuous-time run is probed on its first tenth).
    """
    import dataclasses

    from ._logs import quiet
    from .scenario import build

    started = time.perf_counter()
    setup = build(scenario)
    built = time.perf_counter() - started
    q0, dq0 = scenario.q0, scenario.dq0
    sim = scenario.simulation
    tip = setup.kinematics.tip_position(q0)
    plane_point = plane_normal = f0 = peak = chi = radius = None
    if setup.plane is not None and scenario.contact is not None:
        plane_point, plane_normal = _floats(setup.plane.point), _floats(setup.plane.normal)
        f0 = float(setup.dynamics.contact_state(q0, dq0).normal_force)
        radius = float(scenario.contact.tip_radius)
        if setup.task is not None:
            times = np.linspace(0.0, sim.horizon, 401)
            peak = float(setup.task.force.sample(times)[:, 0].max())
            chi = float(scenario.contact.normal_law.penetration(max(peak, 0.0)))
    step = physics_step(setup, scenario)
    rate = _velocity_gain_rate(setup, scenario, f0 or 0.0)
    period = None if scenario.sampling is None else scenario.sampling.control_period
    loop_gain = None if rate is None or period is None else rate * period
    if period is not None:
        short = min(sim.horizon, probe_periods * period)
        how = f"a {short:g} s probe ({round(short / period)} periods) scaled to the horizon"
    else:
        short = sim.horizon / 10
        how = (
            f"a {short:g} s probe (the first tenth) scaled to the horizon; the adaptive step "
            "varies along a run, so this is rough"
        )
    window = min(sim.startup_window, short)
    probe = dataclasses.replace(
        scenario, simulation=dataclasses.replace(sim, horizon=short, startup_window=window)
    )
    with quiet():
        probe_setup = build(probe)
        start = time.perf_counter()
        t_end = probe_setup.simulator.run(probe.q0, probe.dq0).metrics["t_end"]
        seconds = time.perf_counter() - start
    expected = built + seconds * sim.horizon / max(t_end, period or 1e-3 * short, 1e-12)
    return ScenarioCheck(
        scenario.name,
        resolved_data(scenario),
        "continuous" if period is None else "sampled",
        period,
        float(sim.horizon),
        plane_point,
        plane_normal,
        _floats(tip),
        f0,
        peak,
        chi,
        radius,
        step,
        rate,
        loop_gain,
        expected,
        how,
        time.perf_counter() - started,
    )


def _velocity_gain_rate(setup: Any, scenario: Any, f0: float) -> float | None:
    """λ_max(M⁻¹K) at q0 [1/s] after the controller's first evaluation (None: no K)."""
    import scipy.linalg

    controller = setup.controller
    controller.reset(scenario.q0, scenario.dq0, f0, scenario.simulation.horizon)
    controller.torque(0.0, scenario.q0, scenario.dq0, f0)
    gain = controller.velocity_gain()
    if gain is None:
        return None
    mass = setup.dynamics.mass_matrix(scenario.q0)
    return float(scipy.linalg.eigh(gain, mass, eigvals_only=True)[-1])


def jsonable(value: Any) -> Any:
    """A report (NamedTuples, tuples, numpy numbers) as JSON values; ±inf as None."""
    if hasattr(value, "_asdict"):
        return {k: jsonable(v) for k, v in value._asdict().items()}
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def robot_text(report: RobotReport) -> str:
    """The report as ``pp-pin robot`` prints it."""

    def limit(low: float, high: float) -> str:
        return (
            "none" if not (math.isfinite(low) or math.isfinite(high)) else f"{low:.4g} … {high:.4g}"
        )

    lines = [
        f"robot {report.name} ({report.urdf})",
        f"mass {report.mass:.4g} kg, {len(report.joints)} joints",
        "",
        "| joint | type | limits [rad or m] | effort [N m] | velocity [rad/s] | friction F_c "
        "[N m] | damping [N m s/rad] |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {j.name} | {j.type} | {limit(j.lower, j.upper)} | {j.effort:.4g} | "
        f"{j.velocity:.4g} | {j.friction:.4g} | {j.damping:.4g} |"
        for j in report.joints
    ]
    if report.locked:
        lines.append("locked: " + ", ".join(f"{n} = {v:g}" for n, v in report.locked))
    by_joint: dict[str, list[str]] = {}
    for frame in report.frames:
        by_joint.setdefault(frame.joint, []).append(frame.name)
    lines += ["", "frames on the arm (robot.tip_frame), by the joint that moves them:"]
    lines += [f"  {joint}: {', '.join(names)}" for joint, names in by_joint.items()]
    rows = "; ".join(" ".join(f"{v:+.3f}" for v in row) for row in report.tip_rotation)
    lines += [
        "",
        f"tip frame {report.tip_frame!r} at q0 = {_list(report.q0)}:",
        f"  position {_list(report.tip_position)} m",
        f"  rotation [{rows}]",
    ]
    s = report.suggestion
    if s is not None:
        lines += [
            "",
            f"suggested q0 (tool axis {s.axis_error_deg:.2g} deg from straight down, tip at "
            f"{_list(s.tip_position)} m, position Jacobian sigma_min {s.min_singular_value:.3g}"
            " m/rad):",
            f"  q0 = {_list(s.q0)}",
        ]
        if s.axis_error_deg > SUGGESTION_TOLERANCE_DEG:
            lines.append(
                "  this arm cannot point that axis straight down: try another --tool-axis, "
                "or place the plane with contact.plane.normal along the tool"
            )
    return "\n".join(lines) + "\n"


def check_text(check: ScenarioCheck) -> str:
    """The check as ``pp-pin check`` prints it (the resolved scenario not included)."""
    mode = (
        "continuous time"
        if check.mode == "continuous"
        else f"sampled, T_s {check.control_period:g} s"
    )
    lines = [f"scenario {check.name}: {mode}, horizon {check.horizon:g} s"]
    lines.append(f"tip at q0: {_list(check.tip_position)} m")
    if check.plane_point is not None:
        lines.append(
            f"plane through {_list(check.plane_point)} m, normal {_list(check.plane_normal)}"
            f" (into the surface); f(0) = {check.initial_force:.4g} N"
        )
    else:
        lines.append("no contact: no plane")
    if check.peak_penetration is not None:
        share = check.peak_penetration / check.tip_radius
        lines.append(
            f"static penetration at the peak desired force {check.peak_desired_force:.4g} N: "
            f"{check.peak_penetration:.3g} m, {share:.1%} of the tip radius "
            f"{check.tip_radius:g} m"
            + (
                " (deeper than the tip is round: soften the contact or use a larger tip)"
                if share > 0.5
                else ""
            )
        )
    step = check.physics_step
    if step is None:
        lines.append("physics step: adaptive (the continuous-time integrator's error control)")
    else:
        given = (
            "" if step.configured is None else f" (simulation.physics_dt = {step.configured:g} s)"
        )
        lines.append(
            f"physics step {step.step:.3g} s advised{given}, {step.substeps} RK4 steps per "
            f"period; limited by the {step.limited_by}"
        )
        if step.relax:
            lines.append(f"  to lengthen it: {step.relax}")
    if check.loop_gain is not None:
        lines.append(
            f"loop gain at q0: T_s lambda_max(M^-1 K) = {check.loop_gain:.3g} (a sampled loop "
            "breaks near 2; warned above 1)"
        )
    elif check.velocity_gain_rate is not None:
        lines.append(
            f"velocity loop at q0: lambda_max(M^-1 K) = {check.velocity_gain_rate:.4g} 1/s"
        )
    lines.append(f"expected run time ≈ {check.expected_run_time:.2g} s ({check.expected_how})")
    lines.append(f"checked in {check.seconds:.2f} s; no run was made")
    return "\n".join(lines) + "\n"


def _list(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.4g}" for v in values) + "]"
