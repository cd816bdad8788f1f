"""Controllers. They see the kinematics view, the task and the measurements, nothing else."""

from .controller import Controller
from .passive import PassiveController
from .ppc_gains import PPCGains
from .prescribed_performance import PPCSignals, PrescribedPerformanceController

__all__ = [
    "Controller",
    "PPCGains",
    "PPCSignals",
    "PassiveController",
    "PrescribedPerformanceController",
]
