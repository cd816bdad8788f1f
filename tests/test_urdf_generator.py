"""Tests of scripts/make_paper_arm.py and of the committed urdf/paper_arm.urdf against the paper."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin
import pytest

from pp_pin.scenario import load_scenario

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "make_paper_arm.py"
PAPER_URDF = REPO / "urdf" / "paper_arm.urdf"

# Bechlioulis, Doulgeri & Rovithakis (2010), Sec. V
L2 = L3 = 0.8  # [m]
M2 = M3 = 0.5  # [kg]
IX = IY = 5e-2  # [kg m^2]
IZ = 1e-3  # [kg m^2]
TIP_RADIUS = 0.05  # [m]
Q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])  # [rad]
X0 = Y0 = 0.8  # x(0), y(0) [m]


@pytest.fixture(scope="module")
def generator():
    spec = importlib.util.spec_from_file_location("make_paper_arm", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def model():
    return pin.buildModelFromUrdf(str(PAPER_URDF))


def link_joint(model: pin.Model, link: str) -> int:
    """The index of the joint that moves ``link``."""
    assert model.existFrame(link), link
    return model.frames[model.getFrameId(link)].parentJoint


# --- generator -------------------------------------------------------------------------------


def test_build_urdf_equals_the_committed_file(generator):
    assert generator.build_urdf() == PAPER_URDF.read_text()


def test_check_flag_passes_on_the_committed_file():
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout == f"{PAPER_URDF}: up to date\n"


def test_check_flag_fails_on_a_stale_file(generator, tmp_path, monkeypatch, capsys):
    stale = tmp_path / "paper_arm.urdf"
    stale.write_text(
        PAPER_URDF.read_text().replace('<mass value="0.5" />', '<mass value="0.6" />', 1)
    )
    monkeypatch.setattr(generator, "OUT", stale)
    monkeypatch.setattr(sys, "argv", ["make_paper_arm.py", "--check"])
    assert generator.main() == 1
    assert capsys.readouterr().out == f"{stale}: stale\n"
    assert stale.read_text() != generator.build_urdf()  # --check never writes


def test_write_mode_writes_the_generated_text(generator, tmp_path, monkeypatch):
    out = tmp_path / "paper_arm.urdf"
    monkeypatch.setattr(generator, "OUT", out)
    monkeypatch.setattr(sys, "argv", ["make_paper_arm.py"])
    assert generator.main() == 0
    assert out.read_text() == PAPER_URDF.read_text()


# --- the committed file against the paper ---------------------------------------------------


def test_initial_tip_position_is_the_papers(model):
    data = model.createData()
    pin.framesForwardKinematics(model, data, Q0)
    tip = data.oMf[model.getFrameId("fingertip")].translation
    assert tip[0] == pytest.approx(X0, abs=1e-6)
    assert tip[1] == pytest.approx(Y0, abs=1e-6)


@pytest.mark.parametrize("link, mass", [("upper_arm", M2), ("forearm", M3)])
def test_link_mass_and_inertia(model, link, mass):
    inertia = model.inertias[link_joint(model, link)]
    assert inertia.mass == pytest.approx(mass, rel=1e-12)
    # about the centre of mass, z along the link
    np.testing.assert_allclose(inertia.inertia, np.diag([IX, IY, IZ]), rtol=1e-12, atol=0)


@pytest.mark.parametrize("link, length", [("upper_arm", L2), ("forearm", L3)])
def test_link_lengths_and_mid_link_centres_of_mass(model, link, length):
    joint = link_joint(model, link)
    np.testing.assert_allclose(model.inertias[joint].lever, [0.0, 0.0, length / 2], atol=1e-12)
    # the next joint (or the fingertip) sits `length` along the link's z axis
    children = [j for j in range(1, model.njoints) if model.parents[j] == joint]
    tips = [f for f in model.frames if f.parentJoint == joint and f.name == "fingertip"]
    placements = [model.jointPlacements[j] for j in children] + [f.placement for f in tips]
    assert len(placements) == 1
    np.testing.assert_allclose(placements[0].translation, [0.0, 0.0, length], atol=1e-12)
    np.testing.assert_allclose(placements[0].rotation, np.eye(3), atol=1e-12)


def test_joint_axes(model):
    assert model.nq == 3
    rng = np.random.default_rng(2010)
    data = model.createData()
    for q in [Q0, *rng.uniform(-np.pi, np.pi, (5, 3))]:
        pin.computeJointJacobians(model, data, q)
        world = [
            pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)[3:, j - 1]
            for j in (1, 2, 3)
        ]
        local = [
            pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)[3:, j - 1]
            for j in (1, 2, 3)
        ]
        np.testing.assert_allclose(world[0], [0.0, 0.0, 1.0], atol=1e-12)  # world z
        for j in (1, 2):  # joints 2 and 3: about their own y, horizontal and parallel
            np.testing.assert_allclose(local[j], [0.0, 1.0, 0.0], atol=1e-12)
            assert world[j][2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(world[1], world[2], atol=1e-12)


def test_fingertip_is_a_sphere_of_the_papers_radius():
    root = ElementTree.parse(PAPER_URDF).getroot()
    fingertip = root.find("link[@name='fingertip']")
    spheres = fingertip.findall("visual/geometry/sphere")
    assert len(spheres) == 1
    assert float(spheres[0].get("radius")) == TIP_RADIUS
    # the frame is the sphere's centre: the visual is not offset
    origin = fingertip.find("visual/origin")
    assert origin is None or [float(v) for v in origin.get("xyz").split()] == [0.0, 0.0, 0.0]
    # and the paper scenario uses the same radius for its contact
    assert load_scenario("paper").contact.tip_radius == TIP_RADIUS
