"""What a scenario is once loaded: immutable objects (frozen dataclasses, read-only arrays)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..actuators import Actuators
from ..baselines import ImpedanceGains, PDPIGains
from ..contact.friction_law import FrictionLaw
from ..contact.normal_force_law import NormalForceLaw
from ..control import PPCGains
from ..dynamics import FRICTION_VELOCITY
from ..mujoco_plant.settings import MujocoSettings
from ..performance import Envelope
from ..perturbation import PlantPerturbation
from ..sensors import Sensors
from ..simulation import SamplingOptions, SimulationOptions
from ..trajectories import Trajectory


def _read_only(array: np.ndarray) -> np.ndarray:
    """A read-only copy of ``array``: a loaded scenario cannot be changed in place."""
    frozen = np.array(array, dtype=float)
    frozen.flags.writeable = False
    return frozen


def _freeze_arrays(owner: object) -> None:
    """Replace every numpy array attribute of ``owner`` by a read-only copy."""
    for name, value in vars(owner).items():
        if isinstance(value, np.ndarray):
            object.__setattr__(owner, name, _read_only(value))


@dataclass(frozen=True)
class PlaneSpec:
    """Where the plane is: a ``point``, or placed under the tip at q0 for ``initial_force``.

    Attributes:
        normal: Unit normal into the surface.
        point: A point of the plane [m], or None.
        initial_force: f(0) [N] that places the plane under the tip at q0, or None.
        tangent: First tangent axis, or None for the default.
    """

    normal: np.ndarray
    point: np.ndarray | None = None
    initial_force: float | None = None
    tangent: np.ndarray | None = None

    def __post_init__(self) -> None:
        _freeze_arrays(self)


@dataclass(frozen=True)
class ContactSpec:
    """The contact of a scenario."""

    plane: PlaneSpec
    normal_law: NormalForceLaw
    friction: FrictionLaw | None
    tip_radius: float


@dataclass(frozen=True)
class OrientationSpec:
    """A constant desired orientation: ``rotation``, or the tip's at q0 when it is None."""

    rotation: np.ndarray | None
    components: tuple[str, ...]
    envelope: Envelope

    def __post_init__(self) -> None:
        _freeze_arrays(self)


@dataclass(frozen=True)
class TaskSpec:
    """The references and envelopes of a scenario."""

    position: Trajectory
    force: Trajectory
    position_envelopes: tuple[Envelope, Envelope]
    force_envelope: Envelope
    orientation: OrientationSpec | None = None
    relative_position: bool = False  # the path is given relative to the tip at q0


@dataclass(frozen=True)
class Scenario:
    """An experiment: robot, initial state, contact, task, controller and simulation.

    Attributes:
        name: Scenario name (file stem).
        description: One line.
        robot: URDF path, bundled URDF name or example-robot-data name.
        tip_frame: Tip frame name (the frame the tip offset is expressed in, if any).
        q0: Initial joint positions [rad].
        dq0: Initial joint velocities [rad/s].
        joint_damping: B [N m s/rad], or None for the URDF's.
        contact: The contact, or None for free motion.
        task: The task, or None (then the controller must be passive).
        controller: ``"ppc"``, ``"passive"`` or a baseline (``"pd_pi"``, ``"impedance"``).
        gains: The controller's gains (None for a passive controller).
        simulation: Integration settings.
        locked_joints: URDF joints fixed at a value [rad or m], as (name, value) pairs.
        tip_offset: The tip centre in the tip frame [m], or None for its origin.
        sampling: The sampled-data loop, or None for the paper's continuous time.
        sensors: Measurement models of the sampled loop (None: exact).
        actuators: The drives' compensation and limits (None: no compensation, the URDF's
            limits).
        plant: How the ground-truth arm differs from its URDF (``[plant]``), or None.
        friction_velocity: v of the joint friction F_c tanh(q̇/v) [rad/s].
        mujoco: MuJoCo's settings when the plant's engine is MuJoCo (``[plant] engine``),
            None for pp_pin's own plant.
        source: The TOML data this scenario was parsed from (overrides applied, a relative
            robot path resolved), written with a result as the scenario as run; None for a
            scenario made in Python. `dataclasses.replace` drops it (the data would no
            longer describe the scenario): change a scenario with
            `pp_pin.scenario.with_overrides` to keep it.
    """

    name: str
    description: str
    robot: str
    tip_frame: str
    q0: np.ndarray
    dq0: np.ndarray
    joint_damping: float | None
    contact: ContactSpec | None
    task: TaskSpec | None
    controller: str
    gains: PPCGains | PDPIGains | ImpedanceGains | None
    simulation: SimulationOptions
    locked_joints: tuple[tuple[str, float], ...] = ()
    tip_offset: np.ndarray | None = None
    sampling: SamplingOptions | None = None
    sensors: Sensors | None = None
    actuators: Actuators | None = None
    plant: PlantPerturbation | None = None
    friction_velocity: float = FRICTION_VELOCITY
    mujoco: MujocoSettings | None = None
    source: dict | None = dataclasses.field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _freeze_arrays(self)
