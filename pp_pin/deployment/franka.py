"""The connection to a Franka through pylibfranka (the ``franka`` extra)."""

from __future__ import annotations

import socket

import numpy as np
import pinocchio as pin

from ..exceptions import RobotConnectionError, UsageError

COMMAND_PORT = 1337
"""libfranka's TCP command port (``research_interface::robot::kCommandPort``)."""
FRANKA_JOINTS = 7
FLANGE_SUFFIX = "link8"
"""The Franka's flange frame in franka_description's URDFs (``fr3_link8``, ``panda_link8``)."""
FLANGE_TOLERANCE = 0.005
"""How far the URDF's flange may be from the robot's own [m]."""
INSTALL_HINT = (
    "pp-pin deploy needs pylibfranka: pip install 'pp-pin[franka]' "
    "(pylibfranka 0.21.3, a wheel for CPython 3.11 on manylinux_2_34)"
)


def pylibfranka():
    """The pylibfranka module, or a `UsageError` that says what to install."""
    try:
        import pylibfranka as module
    except ImportError as exc:
        raise UsageError(f"{INSTALL_HINT} ({exc})") from None
    return module


def robot_errors(module) -> tuple[tuple[type, str], ...]:
    """Pylibfranka's exceptions of a motion → the status they end a run with."""
    return (
        (module.NetworkException, "communication_lost"),
        (module.ControlException, "robot_error"),
        (module.CommandException, "robot_error"),
        (module.InvalidOperationException, "robot_error"),
        (module.RealtimeException, "robot_error"),
    )


def probe(host: str, timeout: float) -> None:
    """Raise `RobotConnectionError` unless ``host`` accepts libfranka's TCP connection."""
    try:
        with socket.create_connection((host, COMMAND_PORT), timeout=timeout):
            pass
    except OSError as exc:
        raise RobotConnectionError(
            f"--robot {host}: no robot answered on TCP port {COMMAND_PORT} within "
            f"{timeout:g} s ({exc.strerror or exc}); check the address, the network "
            "(the FCI must be enabled in the robot's Desk) or start the simulator"
        ) from None


def connect(host: str, enforce_realtime: bool, timeout: float):
    """A ``pylibfranka.Robot`` connected to ``host`` (probed first: a bounded wait)."""
    module = pylibfranka()
    probe(host, timeout)
    config = module.RealtimeConfig.kEnforce if enforce_realtime else module.RealtimeConfig.kIgnore
    try:
        return module.Robot(host, config)
    except RuntimeError as exc:  # pylibfranka's exceptions derive from RuntimeError
        hint = ""
        if isinstance(exc, module.RealtimeException):
            hint = " (kEnforce needs a real-time kernel; use --realtime ignore for a simulator)"
        raise RobotConnectionError(f"--robot {host}: {exc}{hint}") from None


def _pose(column_major) -> np.ndarray:
    """A 4 × 4 transform from libfranka's column-major 16 numbers."""
    return np.asarray(column_major, dtype=float).reshape(4, 4, order="F")


def robot_flange(state) -> np.ndarray:
    """The flange's pose O_T_F the robot reports: O_T_EE · (F_T_EE)⁻¹."""
    return _pose(state.O_T_EE) @ np.linalg.inv(_pose(state.F_T_EE))


def check_robot(robot_model, state, host: str) -> None:
    """Raise `RobotConnectionError` when the scenario's arm is not the connected Franka.

    Checked: 7 joints, the measured q inside the URDF's limits, and the URDF's flange
    (the frame whose name ends in ``link8``) where the robot reports its own
    (O_T_EE · F_T_EE⁻¹), within `FLANGE_TOLERANCE`.

    Args:
        robot_model: The scenario's `pp_pin.robot.Robot`.
        state: The robot's state (``read_once()``).
        host: The robot's address, for the message.
    """
    q = np.asarray(state.q, dtype=float)
    names = ", ".join(robot_model.joint_names)
    if robot_model.nv != FRANKA_JOINTS or len(q) != FRANKA_JOINTS:
        raise RobotConnectionError(
            f"robot.urdf: the scenario's arm has {robot_model.nv} joints ({names}) but the "
            f"robot at {host} reports {len(q)}; deploy needs the Franka's URDF (7 joints, "
            "fingers locked)"
        )
    lower, upper = robot_model.position_limits
    outside = np.flatnonzero((q < lower - 1e-6) | (q > upper + 1e-6))
    if outside.size:
        j = int(outside[0])
        raise RobotConnectionError(
            f"robot.urdf: the robot at {host} has joint {j + 1} at {q[j]:.4g} rad, outside "
            f"the scenario's limits [{lower[j]:.4g}, {upper[j]:.4g}] for "
            f"{robot_model.joint_names[j]!r}: the URDF is not this robot's"
        )

    model = robot_model.model
    flanges = [f.name for f in model.frames if f.name.endswith(FLANGE_SUFFIX)]
    if not flanges:
        raise RobotConnectionError(
            f"robot.urdf: the scenario's URDF has no Franka flange frame (a name ending in "
            f"{FLANGE_SUFFIX!r}): deploy needs the Franka's URDF (franka_description)"
        )
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    urdf = data.oMf[model.getFrameId(flanges[0])]
    reported = robot_flange(state)
    distance = float(np.linalg.norm(urdf.translation - reported[:3, 3]))
    if distance > FLANGE_TOLERANCE:
        raise RobotConnectionError(
            f"robot.urdf: at the robot's joint positions the URDF puts {flanges[0]!r} "
            f"{distance * 1000:.3g} mm from the flange the robot at {host} reports (more "
            f"than {FLANGE_TOLERANCE * 1000:g} mm): the URDF is not this robot's"
        )
