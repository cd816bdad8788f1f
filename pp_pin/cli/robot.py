"""``pp-pin robot``: a URDF arm's joints, frames, mass and tip pose, before any scenario."""

from __future__ import annotations

import argparse
import json

from . import _arguments as arg
from ._common import EXIT_OK


def _robot(args: argparse.Namespace) -> int:
    from ..inspection import inspect_robot, jsonable, robot_text

    report = inspect_robot(
        args.source,
        args.tip,
        args.q0,
        dict(args.lock or ()),
        args.suggest_q0,
        args.tool_axis,
        args.seed,
    )
    if args.json:
        print(json.dumps(jsonable(report), indent=1))
    else:
        print(robot_text(report), end="")
    return EXIT_OK


def _locked(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    number = arg.number(None)
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(
            f"expected JOINT=VALUE, e.g. finger_joint1=0, got {text!r}"
        )
    return name.strip(), number(value)


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    robot = commands.add_parser(
        "robot",
        help="show a robot's joints, limits, frames, tip pose and mass (and suggest a q0)",
        description="Load a URDF arm as a scenario would and list its joints (type, position "
        "limits, effort and velocity limits, friction, damping), the frames on the arm "
        "(candidates for robot.tip_frame), the model's mass and the tip's pose at q0. "
        "--suggest-q0 searches a q0 with the tool axis pointing straight down onto a "
        "horizontal plane, away from singularities. Exit code 0, or 2 for a URDF or "
        "argument pp-pin cannot use.",
    )
    robot.add_argument(
        "source", help="URDF path, bundled URDF name (urdf/) or example-robot-data name (ur10)"
    )
    robot.add_argument("--tip", help="tip frame (default: the last frame of the last joint)")
    robot.add_argument(
        "--q0",
        type=arg.numbers(arg.number(None)),
        help="joint coordinates of the pose, comma-separated [rad or m] (default: 0)",
    )
    robot.add_argument(
        "--lock",
        type=_locked,
        action="append",
        metavar="JOINT=VALUE",
        help="lock a joint at a value, as robot.locked_joints (repeatable)",
    )
    robot.add_argument(
        "--suggest-q0", action="store_true", help="suggest a q0 with the tool pointing down"
    )
    robot.add_argument(
        "--tool-axis",
        default="z",
        help="the tip frame's axis along the tool, for --suggest-q0: x, y, z, -x, -y or -z "
        "(default: z)",
    )
    robot.add_argument(
        "--seed", type=arg.integer(0, 2**32 - 1), default=0, help="seed of the search (0)"
    )
    robot.add_argument("--json", action="store_true", help="print the report as JSON")
    robot.set_defaults(handler=_robot, imports=lambda args: ("pp_pin.inspection",))
