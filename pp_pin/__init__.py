"""pp_pin: model-free force/position robot control with prescribed performance, on Pinocchio.

Implements Bechlioulis, Doulgeri & Rovithakis, "Model Free Force/Position Robot Control
with Prescribed Performance" (2010).
"""

from typing import TYPE_CHECKING

# Each public name and the module that defines it. They load on first use (PEP 562), so
# that `import pp_pin.cli` (``pp-pin --help``) does not pay for Pinocchio, scipy and the tuner.
_HOMES = {
    "ContactModel": "contact",
    "CoulombFriction": "contact",
    "HuntCrossley": "contact",
    "PowerLaw": "contact",
    "ViscousFriction": "contact",
    "Controller": "control",
    "DeployOptions": "deployment",
    "deploy": "deployment",
    "PassiveController": "control",
    "PPCGains": "control",
    "PrescribedPerformanceController": "control",
    "GroundTruthDynamics": "dynamics",
    "ContactGuaranteeError": "exceptions",
    "EnvelopeError": "exceptions",
    "FrameNotFoundError": "exceptions",
    "InadmissibleStateError": "exceptions",
    "InfeasibleSpecificationError": "exceptions",
    "OutsideDomainError": "exceptions",
    "PPPinError": "exceptions",
    "RobotModelError": "exceptions",
    "ScenarioError": "exceptions",
    "SingularJacobianError": "exceptions",
    "KinematicModel": "kinematics",
    "Envelope": "performance",
    "Plane": "plane",
    "Robot": "robot",
    "load_robot": "robot",
    "SimulationOptions": "simulation",
    "SimulationResult": "simulation",
    "Simulator": "simulation",
    "ForcePositionTask": "task",
    "TuneOptions": "tuning",
    "TuneResult": "tuning",
    "tune": "tuning",
    "VerdictCheck": "verdict_check",
    "check_verdict": "verdict_check",
}

if TYPE_CHECKING:  # what the names are, for type checkers and editors
    from .contact import ContactModel, CoulombFriction, HuntCrossley, PowerLaw, ViscousFriction
    from .control import Controller, PassiveController, PPCGains, PrescribedPerformanceController
    from .deployment import DeployOptions, deploy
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
    from .verdict_check import VerdictCheck, check_verdict


def __getattr__(name: str):
    """A public name, imported from its module on first use (or a submodule, ``pp_pin.robot``).

    ``__version__`` is the installed distribution's version.
    """
    import importlib

    if name == "__version__":  # pyproject.toml's, as installed (importlib.metadata is slow)
        from importlib.metadata import version

        globals()[name] = version("pp-pin")
        return globals()[name]
    if name not in _HOMES:
        try:
            return importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise  # the submodule exists and needs what is missing
            raise AttributeError(f"module 'pp_pin' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_HOMES})


__all__ = [
    "ContactGuaranteeError",
    "ContactModel",
    "Controller",
    "CoulombFriction",
    "DeployOptions",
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
    "VerdictCheck",
    "ViscousFriction",
    "check_verdict",
    "deploy",
    "load_robot",
    "tune",
]
