"""Robot models: a URDF from a path, from the bundled ``urdf/`` folder, or example-robot-data."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from ._resources import urdf_dir
from ._urdf_check import check_urdf
from .exceptions import FrameNotFoundError, RobotModelError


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
            `bundled_robots`), or an example-robot-data robot name (e.g. ``"ur5"``).

    Returns:
        The URDF path and the package folders in which its meshes are found.
    """
    path = Path(source).expanduser()
    # is_file, not exists: a directory that happens to share a robot's name (``./ur5/``)
    # must not shadow the bundled or example-robot-data robot of that name.
    if path.suffix == ".urdf" or path.is_file():
        if not path.is_file():
            raise RobotModelError(f"URDF file {str(path)!r} does not exist")
        return path.resolve(), [str(path.resolve().parent)]
    bundled = urdf_dir() / f"{source}.urdf"
    if bundled.is_file():
        return bundled, [str(urdf_dir())]
    return _example_robot_data(str(source))


@dataclass(frozen=True)
class Robot:
    """A fixed-base arm: its Pinocchio model (the ground truth) and the tip frame.

    Attributes:
        name: Model name.
        model: The full Pinocchio model, with inertias (ground truth; never given to a
            controller: controllers get a `pp_pin.kinematics.KinematicModel`).
        tip_frame: Name of the frame whose origin is the tip point (centre of the
            spherical fingertip).
        urdf_path: The URDF file the model was built from.
        package_dirs: Folders where the URDF's mesh files are found.
    """

    name: str
    model: pin.Model = field(repr=False)
    tip_frame: str
    urdf_path: Path
    package_dirs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.model.existFrame(self.tip_frame):
            raise FrameNotFoundError(self.tip_frame, [f.name for f in self.model.frames])

    @property
    def tip_frame_id(self) -> int:
        """Pinocchio index of the tip frame."""
        return self.model.getFrameId(self.tip_frame)

    @property
    def nq(self) -> int:
        """Number of configuration coordinates."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of joint velocities."""
        return self.model.nv

    @property
    def joint_damping(self) -> np.ndarray:
        """Viscous joint damping B from the URDF ``<dynamics damping>`` [N m s/rad]."""
        return np.array(self.model.damping)

    @property
    def effort_limit(self) -> np.ndarray:
        """Joint torque limits from the URDF [N m]."""
        return np.array(self.model.effortLimit)


def load_robot(source: str | Path, tip_frame: str) -> Robot:
    """Load a fixed-base arm and select its tip frame.

    Args:
        source: URDF path, bundled URDF name, or example-robot-data robot name.
        tip_frame: Name of the tip frame; an unknown name raises `FrameNotFoundError`
            listing the model's frames.

    Returns:
        The robot.
    """
    path, package_dirs = resolve_urdf(source)
    check_urdf(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise RobotModelError(f"Pinocchio cannot build a model from {path}: {exc}") from None
    if model.nq != model.nv:
        raise RobotModelError(
            f"{path}: nq = {model.nq} != nv = {model.nv}; only arms whose joints are "
            "revolute or prismatic are supported"
        )
    _check_mass_matrix(model, path)
    return Robot(model.name, model, tip_frame, path, tuple(package_dirs))


def _check_mass_matrix(model: pin.Model, path: Path) -> None:
    """A joint that moves no mass makes M(q) singular and ABA return NaN: say so at load."""
    q = pin.neutral(model)
    mass_matrix = pin.crba(model, model.createData(), q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    lowest = float(np.linalg.eigvalsh(mass_matrix)[0]) if model.nv else 1.0
    if not lowest > 1e-12 * max(1.0, float(np.abs(mass_matrix).max())):
        raise RobotModelError(
            f"{path}: the joint-space inertia matrix is singular at the neutral configuration "
            f"(smallest eigenvalue {lowest:.3g}): some joint moves no mass or inertia"
        )
