import numpy as np
import pytest

from pp_pin import KinematicModel, load_robot
from pp_pin.scenario import build, load_scenario

Q0_PAPER = np.array([np.pi / 4, 0.7849, np.pi / 2])


@pytest.fixture(scope="session")
def paper_robot():
    return load_robot("paper_arm", "fingertip")


@pytest.fixture(scope="session")
def paper_kinematics(paper_robot):
    return KinematicModel(paper_robot.model, "fingertip")


@pytest.fixture(scope="session")
def paper_scenario():
    return load_scenario("paper")


@pytest.fixture()
def paper_setup(paper_scenario):
    """A fresh build of the paper scenario (controller not yet reset)."""
    return build(paper_scenario)


@pytest.fixture()
def rng():
    return np.random.default_rng(20101010)
