"""A result directory rebuilt for drawing: robot geometry, plane and the recorded motion."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._manifest import check_complete
from ..exceptions import PPPinError, VisualizationError
from ..plane import Plane
from ..scenario import build, parse_scenario
from ..simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE, SimulationResult

_HINT = "write one with `pp-pin run`"

GEOMETRIES = ("visual", "collision")
MAX_FRAMES = 100_000
"""The most animation frames a replay draws."""


@dataclass(frozen=True)
class Replay:
    """What is drawn: the arm's full URDF model and geometry, the plane, the motion.

    Attributes:
        model: The URDF's full model (locked joints included, so every mesh has a body).
        geometry: The visual or collision geometry of ``model``.
        plane: The contact plane, or None for free motion.
        t: Output times [s].
        q: Pinocchio configurations of ``model`` at ``t`` (locked joints at their value).
        p: Tip position [m] (world), one row per ``t``.
        p_d: Desired tip position [m].
        f: Normal force [N].
        name: The scenario's name.
    """

    model: pin.Model
    geometry: pin.GeometryModel
    plane: Plane | None
    t: np.ndarray
    q: np.ndarray
    p: np.ndarray
    p_d: np.ndarray
    f: np.ndarray
    name: str


def load_replay(directory: str | Path, geometry: str = "visual") -> Replay:
    """Read a result directory written by `pp-pin run` and rebuild its robot and plane.

    Args:
        directory: Holds ``result.npz``, ``metrics.json`` and ``scenario.toml``.
        geometry: ``"visual"`` (the URDF's visual meshes) or ``"collision"`` (its collision
            geometry: simplified meshes or primitives, a much smaller file).

    Raises:
        VisualizationError: A file is missing or does not match the scenario's robot.
    """
    if geometry not in GEOMETRIES:
        raise VisualizationError(
            f"geometry must be one of {', '.join(GEOMETRIES)}, got {geometry!r}"
        )
    directory = Path(directory)
    if not directory.is_dir():
        raise VisualizationError(f"{directory} is not a directory (write one with `pp-pin run`)")
    check_complete(directory, (RESULT_FILE, METRICS_FILE, SCENARIO_FILE), _HINT)
    result = SimulationResult.load(directory)
    for key in ("t", "q", "p", "p_d", "f"):
        if key not in result.arrays:
            raise VisualizationError(f"{directory / RESULT_FILE} has no array {key!r}")
    source = result.metrics.get("scenario_file")
    folder = Path(source).parent if isinstance(source, str) and source else directory
    data = result.scenario
    name = result.metrics.get("scenario")
    try:
        scenario = parse_scenario(data, name if isinstance(name, str) else "scenario", folder)
        setup = build(scenario)
    except PPPinError as exc:
        raise VisualizationError(f"{directory / SCENARIO_FILE}: {exc}") from None
    robot = setup.robot
    q = result["q"]
    if q.ndim != 2 or q.shape[1] != robot.nv:
        raise VisualizationError(
            f"{directory / RESULT_FILE}: q has shape {q.shape}, but the scenario's robot has "
            f"{robot.nv} joints"
        )
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    kind = pin.GeometryType.VISUAL if geometry == "visual" else pin.GeometryType.COLLISION
    try:
        geom = pin.buildGeomFromUrdf(
            model, str(robot.urdf_path), kind, package_dirs=list(robot.package_dirs)
        )
    except Exception as exc:  # coal and assimp raise their own kinds, for a file not a mesh
        other = "collision" if geometry == "visual" else "visual"
        raise VisualizationError(
            f"{robot.urdf_path}: its {geometry} geometry cannot be loaded ({exc}); try "
            f"--geometry {other}"
        ) from None
    return Replay(
        model,
        geom,
        setup.plane,
        result["t"],
        _full_configurations(model, robot.model, dict(robot.locked_joints), q),
        result["p"],
        result["p_d"],
        result["f"],
        scenario.name,
    )


def _full_configurations(
    full: pin.Model, reduced: pin.Model, locked: dict[str, float], q: np.ndarray
) -> np.ndarray:
    """The URDF's full model's q for joint coordinates θ of the (reduced) arm, by joint name.

    The full model's θ holds the arm's joints and the locked joints' values; Pinocchio's
    q is integrate(neutral, θ) (`pp_pin.joint_coordinates`).
    """
    theta = np.zeros((q.shape[0], full.nv))
    for name, value in locked.items():
        theta[:, full.joints[full.getJointId(name)].idx_v] = value
    columns = [full.joints[full.getJointId(name)].idx_v for name in reduced.names[1:]]
    theta[:, columns] = q
    neutral = pin.neutral(full)
    if full.nq == full.nv:
        return neutral + theta
    return np.array([pin.integrate(full, neutral, row) for row in theta])


def frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Indices of the samples nearest to the frame times k / ``fps`` [s], k = 0, 1, ....

    The last sample is always included.

    Raises:
        VisualizationError: ``fps`` is not a finite number > 0, or the animation would have
            more than `MAX_FRAMES` frames.
    """
    if not (math.isfinite(fps) and fps > 0):
        raise VisualizationError(f"fps must be a finite number > 0, got {fps}")
    frames = t[-1] * fps + 1
    if not frames <= MAX_FRAMES:
        raise VisualizationError(
            f"{t[-1]:g} s at {fps:g} frames per second makes {frames:.6g} frames; at most "
            f"{MAX_FRAMES} are drawn: lower fps"
        )
    times = np.arange(0.0, t[-1] + 0.5 / fps, 1.0 / fps)
    indices = np.clip(np.searchsorted(t, times), 0, t.size - 1)
    previous = np.clip(indices - 1, 0, t.size - 1)
    nearer = np.abs(t[previous] - times) < np.abs(t[indices] - times)
    return np.where(nearer, previous, indices)
