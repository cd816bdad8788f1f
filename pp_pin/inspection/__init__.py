"""Before a run: what a robot offers a scenario, and what a scenario implies (no simulation).

`inspect_robot` (``pp-pin robot``) lists a URDF arm's joints, frames, mass and tip pose, and
can suggest a starting configuration with the tool pointing down onto a horizontal plane.
`check_scenario` (``pp-pin check``) is a dry run: the scenario with its defaults filled in,
the plane's placement, the static penetration at the peak desired force, the physics step
and what limits it, the loop gain at q0 and the expected run time.
"""

from __future__ import annotations

from .json_form import jsonable
from .robot import (
    TOOL_AXES,
    FrameInfo,
    JointInfo,
    RobotReport,
    SuggestedPose,
    default_tip_frame,
    inspect_robot,
    joint_type,
    robot_text,
    suggest_q0,
)
from .scenario_check import (
    PhysicsStep,
    ScenarioCheck,
    check_scenario,
    check_text,
    physics_step,
    resolved_data,
)

__all__ = [
    "TOOL_AXES",
    "FrameInfo",
    "JointInfo",
    "PhysicsStep",
    "RobotReport",
    "ScenarioCheck",
    "SuggestedPose",
    "check_scenario",
    "check_text",
    "default_tip_frame",
    "inspect_robot",
    "joint_type",
    "jsonable",
    "physics_step",
    "resolved_data",
    "robot_text",
    "suggest_q0",
]
