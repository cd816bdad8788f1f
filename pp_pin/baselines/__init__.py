"""Baseline force/position controllers that use a model of the robot, to compare with the PPC.

Unlike `pp_pin.control`, this package may use the dynamics: each baseline is handed an
explicit, separate Pinocchio model (the nominal model) for its gravity compensation, and
says which model information it uses in ``model_information``. Nothing in
`pp_pin.control` imports it.
"""

from .gravity import GravityModel
from .impedance import ImpedanceController
from .impedance_gains import ImpedanceGains
from .pd_pi import ParallelForcePositionController
from .pd_pi_gains import PDPIGains

__all__ = [
    "GravityModel",
    "ImpedanceController",
    "ImpedanceGains",
    "PDPIGains",
    "ParallelForcePositionController",
]
