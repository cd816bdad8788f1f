"""``pp-pin robot``: what a URDF arm offers a scenario, and a suggested start."""

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from ..exceptions import UsageError
from ._format import floats, numbers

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

    from ..robot import arm_model, load_robot, resolve_urdf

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
        floats(position),
        tuple(floats(row) for row in rotation),
        float(pin.computeTotalMass(model)),
        joints,
        frames,
        robot.locked_joints,
        suggest_q0(robot, tool_axis, seed) if suggest else None,
    )


def _tip_pose(robot: Any, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tip frame's position [m] and rotation at joint coordinates θ (Pinocchio only)."""
    import pinocchio as pin

    from ..joint_coordinates import JointCoordinates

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
        floats(theta),
        floats(_tip_pose(robot, theta)[0]),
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

    from ..joint_coordinates import JointCoordinates

    model, data = robot.model, robot.model.createData()
    q = JointCoordinates(model).configuration(theta)
    jacobian = pin.computeFrameJacobian(
        model, data, q, robot.tip_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )[:3]
    return float(np.linalg.svd(jacobian, compute_uv=False)[-1])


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
        f"tip frame {report.tip_frame!r} at q0 = {numbers(report.q0)}:",
        f"  position {numbers(report.tip_position)} m",
        f"  rotation [{rows}]",
    ]
    s = report.suggestion
    if s is not None:
        lines += [
            "",
            f"suggested q0 (tool axis {s.axis_error_deg:.2g} deg from straight down, tip at "
            f"{numbers(s.tip_position)} m, position Jacobian sigma_min {s.min_singular_value:.3g}"
            " m/rad):",
            f"  q0 = {numbers(s.q0)}",
        ]
        if s.axis_error_deg > SUGGESTION_TOLERANCE_DEG:
            lines.append(
                "  this arm cannot point that axis straight down: try another --tool-axis, "
                "or place the plane with contact.plane.normal along the tool"
            )
    return "\n".join(lines) + "\n"
