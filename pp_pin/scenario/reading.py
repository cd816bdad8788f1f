"""Reading a scenario: the file → TOML data → the schema's tables → a checked `Scenario`."""

from __future__ import annotations

import copy
import difflib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from .._resources import scenario_dir
from .._text import read_toml
from ..exceptions import (
    FrameNotFoundError,
    PPPinError,
    RobotModelError,
    ScenarioError,
    ScenarioRobotError,
)
from ..robot import Robot, load_robot, resolve_urdf
from ..sensors import ForceSensor, JointEncoders, Sensors
from .errors import describe
from .overrides import apply_overrides
from .schema import ScenarioFile
from .spec import (
    ContactSpec,
    OrientationSpec,
    PlaneSpec,
    Scenario,
    TaskSpec,
    _freeze_arrays,
)


def validate(model: type[BaseModel], data: Any, error: type[PPPinError] = ScenarioError):
    """``data`` checked against ``model``; the first mistake is ``error`` naming its key."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise error(describe(exc, model, data)) from None


def list_scenarios() -> list[str]:
    """Names of the bundled scenarios."""
    return sorted(p.stem for p in scenario_dir().glob("*.toml"))


def scenario_path(source: str | Path) -> Path:
    """The file of a scenario given as a path or a bundled name."""
    path = Path(source)
    if path.is_file():
        return path
    bundled = scenario_dir() / f"{source}.toml"
    if not bundled.is_file():
        names = list_scenarios()
        close = difflib.get_close_matches(str(source), names, n=1, cutoff=0.7)
        guess = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(
            f"scenario {str(source)!r} is neither a file nor a bundled "
            f"scenario ({', '.join(names)}){guess}"
        )
    return bundled


def load_scenario(source: str | Path, overrides: Mapping[str, object] | None = None) -> Scenario:
    """Load a scenario from a TOML file path or a bundled scenario name (see `list_scenarios`).

    Everything that can be checked before a run is checked here, the robot included: its
    URDF, frames and joints, the length of ``q0`` and its joint limits.

    Args:
        source: A TOML file path or a bundled scenario name.
        overrides: Dotted keys and values set on the TOML before parsing (see
            `apply_overrides`), e.g. ``{"contact.friction.mu": 0.2}``.

    Raises:
        ScenarioError: The first mistake, naming its key and what is valid.
    """
    path = scenario_path(source)
    data = read_toml(path, ScenarioError)
    if overrides:
        data = apply_overrides(data, overrides)
    return parse_scenario(data, path.stem, path.resolve().parent)


def parse_scenario(data: dict, name: str = "scenario", folder: Path | None = None) -> Scenario:
    """Build a `Scenario` from the parsed TOML ``data``; every error names its key.

    Args:
        data: The parsed TOML.
        name: Scenario name.
        folder: The scenario file's folder: a relative ``robot.urdf`` path is resolved
            against it.
    """
    file = validate(ScenarioFile, data)
    scenario = _scenario(file, name, folder)
    source = copy.deepcopy(data)
    source["robot"]["urdf"] = scenario.robot  # a relative path resolved
    object.__setattr__(scenario, "source", source)
    check_robot(scenario)
    return scenario


def _scenario(file: ScenarioFile, name: str, folder: Path | None) -> Scenario:
    """The loaded objects of validated tables."""
    robot_t = file.robot
    robot = robot_t.urdf
    if folder is not None and robot.endswith(".urdf") and not Path(robot).is_absolute():
        robot = str((folder / robot).resolve())
    q0 = np.array(robot_t.q0, dtype=float)
    dq0 = np.zeros(q0.size) if robot_t.dq0 is None else np.array(robot_t.dq0, dtype=float)
    contact = None
    if file.contact is not None:
        c = file.contact
        plane = PlaneSpec(
            np.array(c.plane.normal, dtype=float),
            None if c.plane.point is None else np.array(c.plane.point, dtype=float),
            c.plane.initial_force,
            None if c.plane.tangent is None else np.array(c.plane.tangent, dtype=float),
        )
        friction = None if c.friction is None else c.friction.make()
        contact = ContactSpec(plane, c.normal_force.make(), friction, c.tip_radius)
    task = None
    if file.task is not None:
        task = _task(file.task)
    sim = file.simulation
    sensors = actuators = None
    if file.sensors is not None:
        s = file.sensors
        sensors = Sensors(
            ForceSensor.ideal() if s.force is None else s.force.make(),
            JointEncoders.ideal() if s.encoders is None else s.encoders.make(),
        )
    if file.actuators is not None:
        actuators = file.actuators.make()
    return Scenario(
        name,
        file.description,
        robot,
        robot_t.tip_frame,
        q0,
        dq0,
        robot_t.joint_damping,
        contact,
        task,
        file.controller.type,
        file.controller.make(),
        sim.options(),
        tuple((robot_t.locked_joints or {}).items()),
        None if robot_t.tip_offset is None else np.array(robot_t.tip_offset, dtype=float),
        sim.sampling(),
        sensors,
        actuators,
        None if file.plant is None else file.plant.make(),
        robot_t.friction_velocity,
        None if file.plant is None else file.plant.settings(),
    )


def _task(t) -> TaskSpec:
    position, force = t.position.make(), t.force.make()
    for trajectory in (position, force):
        _freeze_arrays(trajectory)
    envelopes = t.envelope.position
    pair = envelopes if isinstance(envelopes, list) else [envelopes, envelopes]
    orientation = None
    if t.orientation is not None:
        o = t.orientation
        rotation = None if o.target == "initial" else np.array(o.rotation, dtype=float)
        orientation = OrientationSpec(rotation, tuple(o.components), o.envelope.make())
    return TaskSpec(
        position,
        force,
        tuple(e.make() for e in pair),
        t.envelope.force.make(),
        orientation,
        t.position.origin == "initial_tip",
    )


def robot_of(scenario: Scenario) -> Robot:
    """Load the scenario's robot; a mistake names its key.

    Raises:
        ScenarioRobotError: An unknown robot, tip frame or locked joint.
    """
    try:
        resolve_urdf(scenario.robot)
    except RobotModelError as exc:
        raise ScenarioRobotError(f"robot.urdf: {exc}") from exc
    try:
        return load_robot(
            scenario.robot, scenario.tip_frame, dict(scenario.locked_joints), scenario.tip_offset
        )
    except FrameNotFoundError as exc:
        raise ScenarioRobotError(f"robot.tip_frame: {exc}") from exc
    except RobotModelError as exc:
        raise ScenarioRobotError(f"robot: {exc}") from exc


def check_robot(scenario: Scenario, robot: Robot | None = None) -> Robot:
    """Check what needs the robot; returns it.

    Its URDF, frames and locked joints, the sizes of q0, dq0 and the per-joint lists, the
    joint limits at q0.
    """
    robot = robot_of(scenario) if robot is None else robot
    joints = ", ".join(robot.joint_names)

    def sized(key: str, values, what: str = "one angle or length per joint") -> None:
        if values is not None and len(values) != robot.nv:
            raise ScenarioError(
                f"{key}: expected {robot.nv} numbers ({what}) for "
                f"{scenario.robot} (joints {joints}), got {len(values)}"
            )

    sized("robot.q0", scenario.q0)
    sized("robot.dq0", scenario.dq0, "one velocity per joint")
    damping = getattr(scenario.gains, "damping", None)
    if scenario.controller == "ppc" and isinstance(damping, tuple):
        sized("controller.damping", damping, "one per joint")
    if scenario.actuators is not None:
        for name in ("effort_limit", "rate_limit", "acceleration_limit", "jerk_limit"):
            value = getattr(scenario.actuators, name)
            if isinstance(value, tuple):
                sized(f"actuators.{name}", value, "one per joint")
    lower, upper = robot.position_limits
    for i, name in enumerate(robot.joint_names):
        if not lower[i] <= scenario.q0[i] <= upper[i]:
            raise ScenarioError(
                f"robot.q0: joint {name!r} = {scenario.q0[i]:g} is outside its limits "
                f"[{lower[i]:g}, {upper[i]:g}]"
            )
    return robot
