"""A scenario's controller on a Franka, through pylibfranka's 1 kHz torque control.

`deploy` runs three phases in one torque-control motion: a guarded move along the plane's
normal until the measured normal force reaches ``contact.plane.initial_force`` (the
plane's offset is taken from that contact), the task with the PPC's envelopes bound
there, and a retreat off the surface. Every cycle is logged as a pp_pin result directory
(`pp_pin.deployment.log_result`); `simulated_twin` runs the same scenario, with the plane where
the approach found it, in pp_pin's simulator.
"""

from .force import NormalForce, RobotForceEstimate
from .options import DeployOptions
from .rate_limit import MAX_TORQUE_RATE, limit_rate
from .run import RobotRun, check_scenario, deploy
from .twin import plot_twin, simulated_twin

__all__ = [
    "MAX_TORQUE_RATE",
    "DeployOptions",
    "NormalForce",
    "RobotForceEstimate",
    "RobotRun",
    "check_scenario",
    "deploy",
    "limit_rate",
    "plot_twin",
    "simulated_twin",
]
