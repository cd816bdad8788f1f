"""Tests of pp_pin.robot (loading) and pp_pin._urdf_check (defects Pinocchio hides)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from example_robot_data.robots_loader import ROBOTS

from pp_pin import Robot, load_robot
from pp_pin._urdf_check import check_urdf
from pp_pin.exceptions import FrameNotFoundError, RobotModelError
from pp_pin.robot import bundled_robots, resolve_urdf

REPO = Path(__file__).resolve().parent.parent
PAPER_URDF = REPO / "urdf" / "paper_arm.urdf"
PAPER_FRAMES = (
    "universe, base, turret_joint, turret, shoulder_joint, upper_arm, elbow_joint, "
    "forearm, fingertip_joint, fingertip"
)


def edited_copy(tmp_path: Path, old: str, new: str, name: str = "edited.urdf") -> Path:
    """Write urdf/paper_arm.urdf with the first ``old`` replaced by ``new``."""
    text = PAPER_URDF.read_text()
    assert old in text, f"the edit {old!r} does not apply to {PAPER_URDF}"
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


# --- loading -------------------------------------------------------------------------------


@pytest.mark.parametrize("as_str", [False, True])
def test_load_from_urdf_path(as_str):
    robot = load_robot(str(PAPER_URDF) if as_str else PAPER_URDF, "fingertip")
    assert isinstance(robot, Robot)
    assert robot.name == "paper_arm"
    assert robot.urdf_path == PAPER_URDF
    assert robot.package_dirs == (str(PAPER_URDF.parent),)
    assert (robot.nq, robot.nv) == (3, 3)
    assert robot.model.frames[robot.tip_frame_id].name == "fingertip"


def test_load_from_relative_path(tmp_path, monkeypatch):
    (tmp_path / "arm.urdf").write_text(PAPER_URDF.read_text())
    monkeypatch.chdir(tmp_path)
    robot = load_robot("arm.urdf", "fingertip")
    assert robot.urdf_path == (tmp_path / "arm.urdf").resolve()
    assert robot.urdf_path.is_absolute()


def test_load_bundled_name():
    assert "paper_arm" in bundled_robots()
    robot = load_robot("paper_arm", "fingertip")
    assert robot.name == "paper_arm"
    assert robot.urdf_path.name == "paper_arm.urdf"
    assert robot.urdf_path.read_text() == PAPER_URDF.read_text()
    assert robot.nq == 3


def test_bundled_name_not_shadowed_by_a_directory(tmp_path, monkeypatch):
    # a folder named like a robot in the working directory is not a URDF file
    (tmp_path / "paper_arm").mkdir()
    monkeypatch.chdir(tmp_path)
    robot = load_robot("paper_arm", "fingertip")
    assert robot.urdf_path.read_text() == PAPER_URDF.read_text()


def test_load_example_robot_data_ur5():
    robot = load_robot("ur5", "tool0")
    assert (robot.nq, robot.nv) == (6, 6)
    assert robot.tip_frame == "tool0"
    assert robot.model.frames[robot.tip_frame_id].name == "tool0"
    assert robot.urdf_path.is_file()
    # the package folders let Pinocchio find every mesh of the model
    geometry = pin.buildGeomFromUrdf(
        robot.model,
        str(robot.urdf_path),
        pin.GeometryType.VISUAL,
        package_dirs=list(robot.package_dirs),
    )
    assert geometry.ngeoms > 0
    meshes = [g.meshPath for g in geometry.geometryObjects if g.meshPath]
    assert meshes
    assert all(Path(m).is_file() for m in meshes), meshes


def test_unknown_tip_frame_lists_the_frames():
    with pytest.raises(FrameNotFoundError) as info:
        load_robot("paper_arm", "tool0")
    assert str(info.value) == f"frame 'tool0' not found; the model has: {PAPER_FRAMES}"
    assert info.value.name == "tool0"
    assert ", ".join(info.value.frames) == PAPER_FRAMES
    assert isinstance(info.value, RobotModelError)
    assert isinstance(info.value, ValueError)


def test_unknown_robot_name_lists_bundled_and_example_robot_data_names():
    assert "ur5" in ROBOTS
    with pytest.raises(RobotModelError) as info:
        load_robot("no_such_robot", "tip")
    assert str(info.value) == (
        f"robot 'no_such_robot' is not a file, not bundled ({', '.join(bundled_robots())}) "
        f"and not an example-robot-data robot ({', '.join(sorted(ROBOTS))})"
    )
    assert "paper_arm" in str(info.value)


def test_missing_urdf_file(tmp_path):
    missing = tmp_path / "missing.urdf"
    with pytest.raises(RobotModelError) as info:
        load_robot(missing, "fingertip")
    assert str(info.value) == f"URDF file {str(missing)!r} does not exist"


def test_free_flyer_robot_is_rejected():
    assert ROBOTS["solo12"].free_flyer
    with pytest.raises(RobotModelError) as info:
        load_robot("solo12", "FL_FOOT")
    assert str(info.value) == "example-robot-data robot 'solo12' is not a fixed-base URDF arm"


def test_continuous_joints_are_rejected():
    path, _ = resolve_urdf("double_pendulum_continuous")
    with pytest.raises(RobotModelError) as info:
        load_robot("double_pendulum_continuous", "link2")
    assert str(info.value) == (
        f"{path}: nq = 4 != nv = 2; only arms whose joints are revolute or prismatic are supported"
    )


# --- defects that check_urdf catches ---------------------------------------------------------


def test_committed_urdf_passes_the_check():
    check_urdf(PAPER_URDF)  # raises on a defect


def test_pinocchio_silently_loads_a_non_numeric_mass_as_zero(tmp_path):
    path = edited_copy(tmp_path, '<mass value="0.5" />', '<mass value="abc" />')
    model = pin.buildModelFromUrdf(str(path))  # no exception: only a line on C stderr
    upper_arm = model.frames[model.getFrameId("upper_arm")].parentJoint
    assert model.inertias[upper_arm].mass == 0.0


def test_pinocchio_silently_keeps_a_negative_mass(tmp_path):
    path = edited_copy(tmp_path, '<mass value="0.5" />', '<mass value="-0.5" />')
    model = pin.buildModelFromUrdf(str(path))
    upper_arm = model.frames[model.getFrameId("upper_arm")].parentJoint
    assert model.inertias[upper_arm].mass == pytest.approx(-0.5)


def test_non_numeric_mass(tmp_path):
    path = edited_copy(tmp_path, '<mass value="0.5" />', '<mass value="abc" />')
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: link 'upper_arm' <mass value>: expected a number, got 'abc'"


def test_negative_mass(tmp_path):
    path = edited_copy(tmp_path, '<mass value="0.5" />', '<mass value="-0.5" />')
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: link 'upper_arm' has mass -0.5 kg; a mass must be >= 0"


def test_inertia_not_positive_semi_definite(tmp_path):
    # [[0.05, 0.2, 0], [0.2, 0.05, 0], [0, 0, 0.001]] has the eigenvalue 0.05 - 0.2 = -0.15
    path = edited_copy(tmp_path, 'ixx="0.05" ixy="0.0"', 'ixx="0.05" ixy="0.2"')
    model = pin.buildModelFromUrdf(str(path))  # Pinocchio takes it too
    upper_arm = model.frames[model.getFrameId("upper_arm")].parentJoint
    assert np.linalg.eigvalsh(model.inertias[upper_arm].inertia)[0] < 0
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == (
        f"{path}: link 'upper_arm' inertia is not positive semi-definite "
        "(smallest eigenvalue -0.15 kg m^2)"
    )


def test_nan_in_an_origin(tmp_path):
    path = edited_copy(tmp_path, '<origin xyz="0.0 0.0 0.8"', '<origin xyz="0.0 nan 0.8"')
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: <origin xyz>: expected a finite number, got 'nan'"


def test_zero_joint_axis(tmp_path):
    path = edited_copy(tmp_path, '<axis xyz="0.0 1.0 0.0" />', '<axis xyz="0.0 0.0 0.0" />')
    pin.buildModelFromUrdf(str(path))  # Pinocchio builds a joint about a zero axis
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: joint 'shoulder_joint' has a zero axis"


def test_invalid_xml(tmp_path):
    path = edited_copy(tmp_path, "</robot>", "</robt>")
    line = path.read_text().splitlines().index("</robt>") + 1
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: not valid XML (mismatched tag: line {line}, column 2)"


def test_wrong_root_element(tmp_path):
    text = PAPER_URDF.read_text().replace("<robot ", "<model ").replace("</robot>", "</model>")
    path = tmp_path / "model.urdf"
    path.write_text(text)
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == f"{path}: root element is <model>, expected <robot>"


def test_negative_joint_damping_is_rejected(tmp_path):
    path = edited_copy(
        tmp_path,
        '<dynamics damping="0.0" friction="0.0" />',
        '<dynamics damping="-3" friction="0.0" />',
    )
    with pytest.raises(RobotModelError) as info:
        load_robot(path, "fingertip")
    assert str(info.value) == (
        f"{path}: joint 'turret_joint' <dynamics damping> is -3; it must be >= 0"
    )


def test_a_joint_that_moves_no_mass_is_rejected(tmp_path):
    text = PAPER_URDF.read_text()
    for mass in ('<mass value="0.5" />',):
        text = text.replace(mass, '<mass value="0.0" />')
    text = text.replace(
        'ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.001"',
        'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"',
    )
    path = tmp_path / "massless.urdf"
    path.write_text(text)
    with pytest.raises(
        RobotModelError,
        match=r"joint-space inertia matrix is singular at the "
        r"neutral configuration \(smallest eigenvalue",
    ):
        load_robot(path, "fingertip")
