"""A tip that really lifts off is reported: contact_lost, when, and a message that says so.

The paper's arm starts pressing on its table with 3 N and a joint velocity that moves the
tip straight up at 1 m/s; nothing drives it back in time (passive controller, no task),
so the penetration χ(t) crosses zero within a few milliseconds. Both loops must say so.
"""

import dataclasses
import logging

import numpy as np
import pytest

from pp_pin.scenario import build, load_scenario
from pp_pin.simulation import SamplingOptions

LIFT_SPEED = 1.0  # [m/s] the tip's initial speed away from the plane
HORIZON = 0.02  # [s]


def lifting_scenario(sampled: bool):
    paper = load_scenario("paper")
    setup = build(paper)
    J = setup.kinematics.evaluate(paper.q0, np.zeros(3)).jacobian[:3]
    away = -setup.plane.normal  # the normal points into the surface
    dq0 = np.linalg.solve(J, LIFT_SPEED * away)
    return dataclasses.replace(
        paper,
        dq0=dq0,
        task=None,
        controller="passive",
        gains=None,
        simulation=dataclasses.replace(paper.simulation, horizon=HORIZON),
        sampling=SamplingOptions(1e-3) if sampled else None,
    )


@pytest.mark.parametrize("sampled", [False, True], ids=["continuous", "sampled"])
def test_a_tip_that_lifts_off_is_reported_with_when_and_a_warning(sampled, caplog):
    sc = lifting_scenario(sampled)
    setup = build(sc)
    assert setup.dynamics.contact_state(sc.q0, sc.dq0).normal_force == pytest.approx(3.0)
    with caplog.at_level(logging.WARNING, logger="pp_pin"):
        result = setup.simulator.run(sc.q0, sc.dq0)
    m, a = result.metrics, result.arrays
    # the tip really left the surface: the penetration of the accepted steps crosses zero
    dynamics = setup.dynamics
    chi = np.array(
        [dynamics.contact_state(q, dq).penetration for q, dq in zip(a["step_q"], a["step_dq"])]
    )
    off = int(np.argmax(chi <= 0))
    assert off > 0 and np.all(chi[:off] > 0) and np.all(chi[off:] < 0)
    # χ0 = (3 N / 5000)^(2/3) = 7.1 mm left at about 1 m/s
    assert 0.005 < a["step_t"][off] < 0.01
    assert m["contact_lost"] is True
    # at the first step or output sample without force (a sample may fall between steps)
    assert a["step_t"][off - 1] < m["contact_lost_at"] <= a["step_t"][off]
    assert np.all(a["step_f"][:off] > 0) and np.all(a["step_f"][off:] == 0)
    assert m["min_normal_force"] == 0.0
    assert m["status"] == "contact_lost"
    note = f"contact lost at t = {m['contact_lost_at']:.6g} s"
    assert note in m["message"]
    assert any(note in r.getMessage() for r in caplog.records if r.levelno == logging.WARNING)


@pytest.mark.parametrize("sampled", [False, True], ids=["continuous", "sampled"])
def test_a_run_that_keeps_contact_reports_no_loss(sampled, caplog):
    """The same start at rest: the arm settles onto the table, contact is never lost."""
    sc = dataclasses.replace(lifting_scenario(sampled), dq0=np.zeros(3))
    with caplog.at_level(logging.WARNING, logger="pp_pin"):
        result = build(sc).simulator.run(sc.q0, sc.dq0)
    m = result.metrics
    assert np.all(result.arrays["step_f"] > 0)
    assert m["contact_lost"] is False and m["contact_lost_at"] is None
    assert m["min_normal_force"] == pytest.approx(result.arrays["step_f"].min())
    assert "contact" not in m["message"]
    assert not [r for r in caplog.records if "contact" in r.getMessage()]
