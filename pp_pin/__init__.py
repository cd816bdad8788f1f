"""pp_pin: model-free force/position robot control with prescribed performance, on Pinocchio.

Implements Bechlioulis, Doulgeri & Rovithakis, "Model Free Force/Position Robot Control
with Prescribed Performance" (2010).
"""

from importlib.metadata import version

from .contact import ContactModel, CoulombFriction, HuntCrossley, PowerLaw, ViscousFriction
from .control import Controller, PassiveController, PPCGains, PrescribedPerformanceController
from .dynamics import GroundTruthDynamics
from .exceptions import (
    ContactGuaranteeError,
    EnvelopeError,
    FrameNotFoundError,
    InadmissibleStateError,
    InfeasibleSpecificationError,
    OutsideDomainError,
    PPPinError,
    RobotModelError,
    ScenarioError,
    SingularJacobianError,
)
from .kinematics import KinematicModel
from .performance import Envelope
from .plane import Plane
from .robot import Robot, load_robot
from .simulation import SimulationOptions, SimulationResult, Simulator
from .task import ForcePositionTask
from .tuning import TuneOptions, TuneResult, tune

__version__ = version("pp-pin")  # pyproject.toml's, as installed

__all__ = [
    "ContactGuaranteeError",
    "ContactModel",
    "Controller",
    "CoulombFriction",
    "Envelope",
    "EnvelopeError",
    "ForcePositionTask",
    "FrameNotFoundError",
    "GroundTruthDynamics",
    "HuntCrossley",
    "InadmissibleStateError",
    "InfeasibleSpecificationError",
    "KinematicModel",
    "OutsideDomainError",
    "PPCGains",
    "PPPinError",
    "PassiveController",
    "Plane",
    "PowerLaw",
    "PrescribedPerformanceController",
    "Robot",
    "RobotModelError",
    "ScenarioError",
    "SimulationOptions",
    "SimulationResult",
    "Simulator",
    "SingularJacobianError",
    "TuneOptions",
    "TuneResult",
    "ViscousFriction",
    "load_robot",
    "tune",
]
