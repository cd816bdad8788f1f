import signal

import numpy as np
import pytest

from pp_pin import KinematicModel, load_robot
from pp_pin.scenario import build, load_scenario

Q0_PAPER = np.array([np.pi / 4, 0.7849, np.pi / 2])

# A shell starts a background job (`cmd &`) with SIGINT ignored, and Python then keeps it
# ignored: Ctrl-C is never a KeyboardInterrupt, in pytest and in every pp-pin it starts. The
# signal tests need Ctrl-C to work as it does at a terminal; a caught signal is reset to its
# default in the programs the tests start.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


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
