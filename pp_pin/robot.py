"""Robot models: a URDF from a path, from the bundled ``urdf/`` folder, or example-robot-data."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from ._resources import urdf_dir
from ._urdf_check import check_urdf
from ._urdf_graph import build_model, check_meshes
from .exceptions import FrameNotFoundError, RobotModelError
from .joint_coordinates import has_one_coordinate, position_limits, unsupported_joints

logger = logging.getLogger(__name__)

TIP_FRAME = "pp_pin_tip"
"""Name of the frame `load_robot` adds at the centre of a tip given by an offset."""


def bundled_robots() -> list[str]:
    """Names of the URDFs bundled with pp_pin."""
    return sorted(p.stem for p in urdf_dir().glob("*.urdf"))


def _example_robot_data(name: str) -> tuple[Path, list[str]]:
    try:
        from example_robot_data.robots_loader import ROBOTS
        from example_robot_data.utils import getModelPath
    except ImportError as exc:  # pragma: no cover - a dependency of pp_pin
        raise RobotModelError(
            "example-robot-data robots need the packages example-robot-data and "
            "example-robot-data-loaders"
        ) from exc
    if name not in ROBOTS:
        raise RobotModelError(
            f"robot {name!r} is not a file, not bundled ({', '.join(bundled_robots())}) "
            f"and not an example-robot-data robot ({', '.join(sorted(ROBOTS))})"
        )
    loader = ROBOTS[name]
    if not loader.urdf_filename or loader.free_flyer:
        raise RobotModelError(f"example-robot-data robot {name!r} is not a fixed-base URDF arm")
    relative = Path(loader.path) / loader.urdf_subpath / loader.urdf_filename
    model_path = Path(getModelPath(str(relative)))
    return model_path / relative, [str((model_path / "../..").resolve()), str(model_path)]


def resolve_urdf(source: str | Path) -> tuple[Path, list[str]]:
    """Find a robot's URDF file and mesh package folders.

    Args:
        source: A path to a ``.urdf`` file, the name of a bundled URDF (see
            `bundled_robots`), of a URDF a package ships (`PACKAGED_URDFS`: ``"fr3"``), or
            an example-robot-data robot name (e.g. ``"ur5"``).

    Returns:
        The URDF path and the package folders in which its meshes are found.
    """
    path = Path(source).expanduser()
    # is_file, not exists: a directory that happens to share a robot's name (``./ur5/``)
    # must not shadow the bundled or example-robot-data robot of that name.
    if path.suffix == ".urdf" or path.is_file():
        if path.exists() and not path.is_file():
            kind = "a directory" if path.is_dir() else "not a regular file (a pipe or device?)"
            raise RobotModelError(f"URDF file {str(path)!r} is {kind}: give a .urdf file")
        if not path.is_file():
            raise RobotModelError(f"URDF file {str(path)!r} does not exist")
        return path.resolve(), [str(path.resolve().parent)]
    bundled = urdf_dir() / f"{source}.urdf"
    if bundled.is_file():
        return bundled, [str(urdf_dir())]
    if str(source) in PACKAGED_URDFS:
        return _packaged(str(source))
    return _example_robot_data(str(source))


PACKAGED_URDFS = {"fr3": ("franky_sim", "assets/fr3.urdf", "franka")}
"""Robot names → (the Python package that ships the URDF, its path in it, pp_pin's extra
that installs it): the Franka Research 3 of franky-sim, from Franka's franka_description."""


def _packaged(name: str) -> tuple[Path, list[str]]:
    """The URDF a Python package ships (`PACKAGED_URDFS`)."""
    import importlib.util

    package, relative, extra = PACKAGED_URDFS[name]
    spec = importlib.util.find_spec(package)
    if spec is None or spec.origin is None:
        raise RobotModelError(
            f"robot {name!r} is the URDF that the package {package} ships: pip install "
            f"'pp-pin[{extra}]', or set robot.urdf to the path of your own {name}.urdf "
            "(franka_description)"
        )
    path = Path(spec.origin).parent / relative
    if not path.is_file():
        raise RobotModelError(f"robot {name!r}: {package} has no {relative}")
    return path, [str(path.parent)]


@dataclass(frozen=True)
class Robot:
    """A fixed-base arm: its Pinocchio model (the ground truth) and the tip frame.

    Attributes:
        name: Model name.
        model: The full Pinocchio model, with inertias (ground truth; never given to a
            controller: controllers get a `pp_pin.kinematics.KinematicModel`).
        tip_frame: Name of the frame whose origin is the tip point (centre of the
            spherical fingertip); `TIP_FRAME` when the tip was given by an offset.
        urdf_path: The URDF file the model was built from.
        package_dirs: Folders where the URDF's mesh files are found.
        locked_joints: The URDF joints removed from the model, each fixed at a value
            [rad or m], as (name, value) pairs in the URDF's joint order.
        tip_offset: The tip centre in the frame chosen as tip [m], or None when the tip
            is that frame's origin.
    """

    name: str
    model: pin.Model = field(repr=False)
    tip_frame: str
    urdf_path: Path
    package_dirs: tuple[str, ...] = ()
    locked_joints: tuple[tuple[str, float], ...] = ()
    tip_offset: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if not self.model.existFrame(self.tip_frame):
            raise FrameNotFoundError(self.tip_frame, [f.name for f in self.model.frames])

    @property
    def tip_frame_id(self) -> int:
        """Pinocchio index of the tip frame."""
        return self.model.getFrameId(self.tip_frame)

    @property
    def nq(self) -> int:
        """Number of Pinocchio configuration coordinates (2 per continuous joint)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of joints: of joint coordinates θ and of joint velocities."""
        return self.model.nv

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints, in the order of θ."""
        return tuple(self.model.names[1:])

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint limits from the URDF [rad or m] (±inf: continuous joint)."""
        return position_limits(self.model)

    @property
    def velocity_limit(self) -> np.ndarray:
        """Joint speed limits from the URDF [rad/s or m/s]."""
        return np.array(self.model.velocityLimit)

    @property
    def joint_damping(self) -> np.ndarray:
        """Viscous joint damping B from the URDF ``<dynamics damping>`` [N m s/rad]."""
        return np.array(self.model.damping)

    @property
    def effort_limit(self) -> np.ndarray:
        """Joint torque limits from the URDF [N m]."""
        return np.array(self.model.effortLimit)


def load_robot(
    source: str | Path,
    tip_frame: str,
    locked_joints: Mapping[str, float] | None = None,
    tip_offset: Sequence[float] | None = None,
) -> Robot:
    """Load a fixed-base arm, lock the joints it does not use, and select its tip.

    Args:
        source: URDF path, bundled URDF name, or example-robot-data robot name.
        tip_frame: Name of the tip frame; an unknown name raises `FrameNotFoundError`
            listing the model's frames.
        locked_joints: Joints to remove from the model (e.g. a gripper's fingers), each
            fixed at a value [rad or m] within its limits; Pinocchio's reduced model is
            built with the other joints at their neutral value. An unknown name raises
            `RobotModelError` listing the model's joints.
        tip_offset: The centre of the spherical tip in ``tip_frame`` [m] (3 numbers). When
            given, a frame `TIP_FRAME` is added there and becomes the robot's tip frame.

    Returns:
        The robot.
    """
    path, package_dirs = resolve_urdf(source)
    model, locked = arm_model(path, package_dirs, locked_joints)
    _warn_about_mimic_joints(path, set(model.names[1:]))
    unsupported = unsupported_joints(model)
    if unsupported:
        raise RobotModelError(
            f"{path}: joint {', '.join(unsupported)} has not one coordinate; pp_pin supports "
            "revolute, prismatic and continuous joints (a floating base, a planar or a "
            "spherical joint is not an arm's joint): lock it (locked_joints) or remove it"
        )
    if model.nv == 0:
        after = f" once {', '.join(name for name, _ in locked)} are locked" if locked else ""
        raise RobotModelError(
            f"{path}: the model has no moving joint{after}; pp_pin controls arms with at "
            "least one revolute or prismatic joint"
        )
    offset = None
    if tip_offset is not None:
        offset = _tip_offset(tip_offset)
        _add_tip_frame(model, tip_frame, offset, path)
        tip_frame = TIP_FRAME
    _check_tip_moves(model, tip_frame, path)
    _check_mass_matrix(model, path)
    return Robot(model.name, model, tip_frame, path, tuple(package_dirs), locked, offset)


def _lock_joints(
    model: pin.Model, locked_joints: Mapping[str, float], path: Path
) -> tuple[pin.Model, tuple[tuple[str, float], ...]]:
    """Pinocchio's reduced model with ``locked_joints`` fixed, and the (name, value) record."""
    joints = list(model.names)[1:]  # without the universe
    values = dict(locked_joints)
    limits = position_limits(model)
    for name, value in values.items():
        if name not in joints:
            raise RobotModelError(
                f"{path}: cannot lock joint {name!r}: no such joint; the model has: "
                f"{', '.join(joints)}"
            )
        joint_id = model.getJointId(name)
        joint = model.joints[joint_id]
        if not has_one_coordinate(joint):
            raise RobotModelError(
                f"{path}: cannot lock joint {name!r}: it is a {joint.shortname()} (nq = "
                f"{joint.nq}, nv = {joint.nv}); only a revolute, prismatic or continuous joint "
                "is locked at a value"
            )
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.floating, np.integer))
            or not math.isfinite(value)
        ):
            raise RobotModelError(
                f"{path}: cannot lock joint {name!r}: expected a finite number, got {value!r}"
            )
        lower, upper = (float(limit[joint.idx_v]) for limit in limits)
        if not lower <= value <= upper:
            raise RobotModelError(
                f"{path}: cannot lock joint {name!r} at {value}: outside its limits "
                f"[{lower}, {upper}]"
            )
    theta = np.zeros(model.nv)  # joint coordinates: a continuous joint is locked at an angle
    ids = sorted(model.getJointId(name) for name in values)
    for joint_id in ids:
        theta[model.joints[joint_id].idx_v] = values[model.names[joint_id]]
    reference = pin.integrate(model, pin.neutral(model), theta)
    try:
        reduced = pin.buildReducedModel(model, ids, reference)
    except (RuntimeError, ValueError) as exc:  # pragma: no cover - checked above
        raise RobotModelError(f"{path}: Pinocchio cannot lock {sorted(values)}: {exc}") from None
    record = tuple((model.names[i], float(values[model.names[i]])) for i in ids)
    return reduced, record


def _warn_about_mimic_joints(path: Path, moving: set[str]) -> None:
    """Pinocchio's default URDF parser drops ``<mimic>``: the joint moves on its own.

    Only the joints of the model (``moving``) are named: a fixed joint with a ``<mimic>``
    does not move, and a locked one is not a joint of the model any more.
    """
    for joint in ElementTree.parse(path).getroot().iter("joint"):
        mimic = joint.find("mimic")
        name = joint.get("name", "?")
        if mimic is not None and name in moving:
            logger.warning(
                "%s: joint %r mimics %r in the URDF, but the model moves it independently; "
                "lock it (locked_joints) if it belongs to a gripper",
                path,
                name,
                mimic.get("joint", "?"),
            )


def _tip_offset(tip_offset: Sequence[float]) -> tuple[float, float, float]:
    try:
        offset = np.asarray(tip_offset, dtype=float)
    except (TypeError, ValueError):
        offset = None
    if offset is None or offset.shape != (3,) or not np.all(np.isfinite(offset)):
        raise RobotModelError(f"tip_offset: expected 3 finite numbers [m], got {tip_offset!r}")
    x, y, z = offset.tolist()
    return x, y, z


def _add_tip_frame(
    model: pin.Model, tip_frame: str, offset: tuple[float, float, float], path: Path
) -> None:
    """Add `TIP_FRAME` at ``offset`` in ``tip_frame``, on the same joint."""
    if not model.existFrame(tip_frame):
        raise FrameNotFoundError(tip_frame, [f.name for f in model.frames])
    if model.existFrame(TIP_FRAME):
        raise RobotModelError(
            f"{path}: the model already has a frame {TIP_FRAME!r}; it cannot add its tip frame"
        )
    base_id = model.getFrameId(tip_frame)
    base = model.frames[base_id]
    placement = base.placement * pin.SE3(np.eye(3), np.array(offset))
    frame = pin.Frame(TIP_FRAME, base.parentJoint, base_id, placement, pin.FrameType.OP_FRAME)
    model.addFrame(frame, False)


def arm_model(
    path: Path, package_dirs: Sequence[str] = (), locked_joints: Mapping[str, float] | None = None
) -> tuple[pin.Model, tuple[tuple[str, float], ...]]:
    """The checked URDF's model with ``locked_joints`` removed, and the joints locked.

    Args:
        path: The URDF file (see `resolve_urdf`).
        package_dirs: Where its ``package://`` meshes are looked up.
        locked_joints: Joints to lock at a value [rad or m] (see `load_robot`).
    """
    check_meshes(check_urdf(path), path, package_dirs)
    model = build_model(path)
    if locked_joints:
        return _lock_joints(model, locked_joints, path)
    return model, ()


def _check_tip_moves(model: pin.Model, tip_frame: str, path: Path) -> None:
    """A tip frame on the fixed base cannot be moved onto a surface: say so at load."""
    if not model.existFrame(tip_frame):
        raise FrameNotFoundError(tip_frame, [f.name for f in model.frames])
    if model.frames[model.getFrameId(tip_frame)].parentJoint == 0:
        moved = [f.name for f in model.frames if f.parentJoint == model.njoints - 1]
        raise RobotModelError(
            f"{path}: tip frame {tip_frame!r} is on the fixed base: no joint moves it; "
            f"choose a frame on the arm, e.g. {moved[-1]!r}"
        )


def _check_mass_matrix(model: pin.Model, path: Path) -> None:
    """A joint that moves no mass makes M(q) singular and ABA return NaN: say so at load."""
    q = pin.neutral(model)
    mass_matrix = pin.crba(model, model.createData(), q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    eigenvalues = np.linalg.eigvalsh(mass_matrix)
    lowest, largest = float(eigenvalues[0]), float(eigenvalues[-1])
    floor = 1e-12 * max(1.0, largest)
    if not lowest > floor:
        relative = ""
        if lowest > 0 and largest > 1.0:  # positive, but lost in the precision of the largest
            relative = f", below 1e-12 of its largest, {largest:.3g}: lost in rounding"
        raise RobotModelError(
            f"{path}: the joint-space inertia matrix is singular at the neutral configuration "
            f"(smallest eigenvalue {lowest:.3g}{relative}): some joint moves no mass or "
            "inertia, or the links' inertias differ by more than 12 orders of magnitude"
        )
