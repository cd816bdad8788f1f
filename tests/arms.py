"""Arms and a wide task shared by the redundancy, orientation and model-free tests."""

import numpy as np

from pp_pin import (
    Envelope,
    ForcePositionTask,
    KinematicModel,
    Plane,
    PPCGains,
    PrescribedPerformanceController,
    load_robot,
)
from pp_pin.trajectories import Circle, Sinusoid

FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
# name -> (load_robot arguments, a configuration away from singularities [rad])
ARMS = {
    "ur5": (("ur5", "tool0", None, [0.0, 0.0, 0.05]), [0.0, -1.3, 1.8, -2.07, -1.57, 0.0]),
    "panda": (
        ("panda", "panda_hand", FINGERS, [0.0, 0.0, 0.12]),
        [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8],
    ),
}
WIDE = Envelope(2.0, 1.0, 2.0, 0.3, 0.1)  # position (and orientation) errors stay inside


def load_arm(name):
    """The robot, its kinematics view and its configuration."""
    arguments, q0 = ARMS[name]
    robot = load_robot(*arguments)
    return robot, KinematicModel(robot.model, robot.tip_frame), np.array(q0)


def wide_task(kinematics, q0, orientation=None):
    """A 5 cm circle and f_d = 3 − cos t on a table 4 mm into the tip at q0, wide envelopes."""
    p0 = kinematics.tip_position(q0)
    return ForcePositionTask(
        Plane(p0 + [0, 0, 0.05 - 0.004], [0, 0, -1]),
        Circle(p0 + [0.05, 0, 0], 0.05, 2.0, np.pi),
        Sinusoid(3.0, -1.0, 1.0),
        (WIDE, WIDE),
        Envelope(20.0, 10.0, 2.0, 0.0, 0.1),
        orientation,
    )


def wide_controller(kinematics, q0, orientation=None, gains=None):
    """A reset controller for `wide_task`."""
    controller = PrescribedPerformanceController(
        kinematics, wide_task(kinematics, q0, orientation), gains or PPCGains.paper()
    )
    controller.reset(q0, np.zeros(kinematics.nv), 3.0, 4.0)
    return controller
