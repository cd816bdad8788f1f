import numpy as np
import pinocchio as pin
import pytest

from pp_pin import (
    Controller,
    GroundTruthDynamics,
    PassiveController,
    SimulationOptions,
    SimulationResult,
    Simulator,
)
from pp_pin.exceptions import InfeasibleSpecificationError, OutsideDomainError
from pp_pin.simulation import EnvelopeMonitor, Violation

Q0 = np.array([0.3, 0.5, 0.8])


def _energy(robot, q, dq):
    model, data = robot.model, robot.model.createData()
    return pin.computeKineticEnergy(model, data, q, dq) + pin.computePotentialEnergy(model, data, q)


def test_free_fall_conserves_energy(paper_robot):
    dyn = GroundTruthDynamics(paper_robot, None, joint_damping=0.0)
    sim = Simulator(
        dyn,
        PassiveController(3),
        None,
        SimulationOptions(horizon=1.0, rtol=1e-9, atol=1e-11, output_dt=0.01, limits="report"),
    )
    result = sim.run(Q0, np.array([0.5, 0.0, 0.0]))
    # the falling elbow passes the URDF's 10 rad/s: reported, and the run goes on
    assert result.metrics["status"] == "velocity_limit_exceeded"
    assert result.metrics["t_end"] == 1.0
    crossing = result.metrics["limit_crossings"][0]
    assert crossing["joint"] == "elbow_joint" and abs(crossing["value"]) > crossing["limit"] == 10
    assert result.metrics["message"].startswith("reached the horizon, but joint 'elbow_joint'")
    energy = [_energy(paper_robot, q, dq) for q, dq in zip(result["q"], result["dq"])]
    assert np.ptp(energy) < 1e-6 * max(1.0, abs(energy[0]))
    assert np.ptp(result["q"][:, 1]) > 0.1  # it really fell
    assert result.metrics["inside_envelope"] is None and result.metrics["min_normal_force"] is None


def test_joint_damping_dissipates(paper_robot):
    dyn = GroundTruthDynamics(paper_robot, None, joint_damping=0.5)
    result = Simulator(
        dyn, PassiveController(3), None, SimulationOptions(horizon=1.0, output_dt=0.01)
    ).run(Q0)
    energy = np.array([_energy(paper_robot, q, dq) for q, dq in zip(result["q"], result["dq"])])
    assert np.all(np.diff(energy) < 1e-9)
    assert energy[-1] < energy[0] - 0.1


class _Wall(Controller):
    """No torque, but q[1] > limit is outside the controller's domain (like ξ outside T's)."""

    def __init__(self, limit):
        self.limit = limit

    def torque(self, t, q, dq, f):
        if q[1] > self.limit:
            raise OutsideDomainError(t, "wall", q[1] - self.limit)
        return np.zeros(3)


def test_trial_steps_outside_the_domain_are_rejected_never_clipped(paper_robot):
    """The arm falls towards the wall; the solver never commits a state past it and stops."""
    dyn = GroundTruthDynamics(paper_robot, None, joint_damping=0.0)
    sim = Simulator(dyn, _Wall(0.7), None, SimulationOptions(horizon=2.0, output_dt=1e-3))
    result = sim.run(Q0)
    m = result.metrics
    assert m["status"] == "step_size_underflow"
    assert "after 3 retries from t = " in m["message"]  # restarts cannot cross a wall
    assert 0.05 < m["t_end"] < 2.0
    assert m["n_rhs_rejected"] > 0
    assert result["q"][:, 1].max() <= 0.7
    assert result["step_t"][-1] == pytest.approx(m["t_end"], abs=1e-6)
    assert all(np.all(np.isfinite(v)) for k, v in result.arrays.items() if k != "u")


class _Kick(Controller):
    def torque(self, t, q, dq, f):
        return np.full(3, 1e5)


def test_divergence_ends_the_run_and_keeps_the_data(paper_robot):
    dyn = GroundTruthDynamics(paper_robot, None)
    options = SimulationOptions(horizon=1.0, max_speed=100.0, limits="report")
    result = Simulator(dyn, _Kick(), None, options).run(Q0)
    m = result.metrics
    assert m["status"] == "diverged"
    assert "state diverged at t = " in m["message"]
    # what the verdict saw first is in the message too
    assert "; before that: joint " in m["message"] and "above its limit 10 rad/s" in m["message"]
    assert m["t_end"] < 1.0 and result["t"].size >= 1
    assert np.all(np.isfinite(result["q"]))


def test_result_round_trips_through_files(paper_robot, tmp_path):
    dyn = GroundTruthDynamics(paper_robot, None)
    result = Simulator(
        dyn, PassiveController(3), None, SimulationOptions(horizon=0.05, output_dt=0.01)
    ).run(Q0)
    loaded = SimulationResult.load(result.save(tmp_path / "run"))
    assert loaded.metrics == result.metrics
    assert set(loaded.arrays) == set(result.arrays)
    np.testing.assert_array_equal(loaded["q"], result["q"])
    np.testing.assert_allclose(loaded["t"], np.arange(6) * 0.01, atol=1e-15)


def test_monitor_reports_the_first_violation(paper_setup):
    task = paper_setup.task
    q0 = np.array([np.pi / 4, 0.7849, np.pi / 2])
    envelopes = task.bind(paper_setup.kinematics.tip_position(q0), 3.0, 4.0)
    monitor = EnvelopeMonitor(task, envelopes)
    assert monitor.check(0.1, np.array([-0.5, -0.5, 0.5])) is None
    violation = monitor.check(0.2, np.array([-0.5, 0.01, 0.5]))
    assert violation == Violation(0.2, "y", 0.01, -1.0, 0.0)
    assert violation.describe() == "xi_y = 0.01 crossed its upper bound (-1, 0) at t = 0.2 s"
    monitor.check(0.3, np.array([-0.5, -0.5, 1.5]))
    assert monitor.first_violation.signal == "y"
    np.testing.assert_allclose(monitor.min_margin, [0.5, -0.01, -0.5])
    np.testing.assert_allclose(monitor.max_xi, [-0.5, 0.01, 1.5])
    np.testing.assert_allclose(monitor.min_xi, [-0.5, -0.5, 0.5])
    later = monitor.check(0.4, np.array([-1.2, -0.5, 0.5]), interpolated=True)
    assert later == Violation(0.4, "x", -1.2, -1.0, 0.0, interpolated=True)
    assert later.describe() == (
        "xi_x = -1.2 crossed its lower bound (-1, 0) at t = 0.4 s "
        "(output sample between accepted steps)"
    )
    assert monitor.first_violation.t == 0.2  # the first is kept
    assert monitor.violation(0.5, np.array([-0.5, np.nan, 0.5])).signal == "y"  # NaN is outside
    on_bound = monitor.violation(0.6, np.array([-1.0, -0.5, 0.5]))  # the bounds are strict
    assert on_bound.describe() == "xi_x = -1 crossed its lower bound (-1, 0) at t = 0.6 s"
    on_bound = monitor.violation(0.6, np.array([-0.5, -0.5, 1.0]))
    assert on_bound.describe() == "xi_f = 1 crossed its upper bound (0, 1) at t = 0.6 s"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"method": "RK45"}, "integrator method must be one of Radau, got 'RK45'"),
        ({"rtol": 0.0}, "simulation rtol must be finite and > 0, got 0.0"),
        ({"horizon": 0.1, "output_dt": 0.2}, "output_dt = 0.2 s exceeds the horizon 0.1 s"),
    ],
)
def test_options_are_validated(kwargs, message):
    with pytest.raises(InfeasibleSpecificationError, match=message):
        SimulationOptions(**kwargs)


def test_leaving_the_envelope_is_located_and_reported(paper_setup, paper_scenario):
    """A passive arm sinks into the table until f exceeds f_d + ρ_f: the run stops there.

    Accepted steps that land outside are undone and retried shorter, so the crossing is
    located to a tiny fraction of ρ_f rather than at the end of a long step.
    """
    options = SimulationOptions(horizon=1.0, output_dt=1e-3)
    passive = Simulator(paper_setup.dynamics, PassiveController(3), paper_setup.task, options)
    result = passive.run(paper_scenario.q0)
    m = result.metrics
    assert m["status"] == "envelope_violated" and m["inside_envelope"] is False
    violation = m["first_violation"]
    assert violation["signal"] == "f" and violation["upper"] == 1.0
    assert 1.0 <= violation["xi"] < 1.0 + 1e-9
    assert m["message"] == (
        f"xi_f = {violation['xi']:.6g} crossed its upper bound (0, 1) at t = {violation['t']:.6g} s"
    )
    assert 0.0 < violation["t"] == m["t_end"] < 1.0
    committed_inside = result["step_xi"][:-1, 2]
    assert committed_inside.max() < 1.0 and committed_inside.max() > 1.0 - 1e-6
    assert result["t"][-1] <= violation["t"]
    assert m["contact_lost"] is False


class _Conditioned(PassiveController):
    """No torque; reports a condition number that grows with the last evaluation's time."""

    def torque(self, t, q, dq, f):
        self._t = t
        return super().torque(t, q, dq, f)

    def diagnostics(self):
        return {"condition_number": 1.0 + 2000.0 * self._t}


def test_an_ill_conditioned_jacobian_is_a_warning_event(paper_robot):
    dyn = GroundTruthDynamics(paper_robot, None)
    options = SimulationOptions(horizon=1.0, output_dt=0.01, limits="report")
    result = Simulator(dyn, _Conditioned(3), None, options).run(Q0)
    m = result.metrics
    assert result["condition_number"].shape == result["t"].shape
    assert m["max_condition_number"] == pytest.approx(2001.0)
    assert m["warnings"] == [
        {
            "t": pytest.approx(0.5),
            "kind": "ill_conditioned",
            "condition_number": 1001.0,
            "limit": 1000.0,
        }
    ]
    assert m["status"] == "velocity_limit_exceeded"  # the arm falls: not this test's point


def test_the_consistent_torque_of_a_passive_arm_on_its_table_is_zero(paper_setup, paper_scenario):
    """u = 0 on the paper's table with joint damping: inverse dynamics of the recorded motion
    (with the contact wrench and the damping) must give back ≈ 0, against gravity torques of
    several N m; the accepted steps it uses are at least 10 µs apart."""
    dynamics = GroundTruthDynamics(paper_setup.robot, paper_setup.dynamics.contact, 5.0)
    options = SimulationOptions(horizon=0.05)
    result = Simulator(dynamics, PassiveController(3), None, options).run(paper_scenario.q0)
    a, m = result.arrays, result.metrics
    gravity = dynamics.inverse_dynamics(paper_scenario.q0, np.zeros(3), np.zeros(3))
    assert np.abs(gravity).max() > 1.0 and np.abs(a["step_dq"]).max() > 0.03  # it moves
    assert np.abs(a["consistent_u"]).max() < 0.02
    assert m["peak_torque"]["all"] == np.abs(a["consistent_u"]).max(axis=0).tolist()
    assert m["n_steps"] == a["step_t"].size - 1  # the initial state is not a step
    # the steps kept: the first, each one 10 µs or more after the last kept, and the last
    kept = np.searchsorted(a["step_t"], a["consistent_t"])
    np.testing.assert_array_equal(a["step_t"][kept], a["consistent_t"])
    assert kept[0] == 0 and kept[-1] == a["step_t"].size - 1
    assert np.all(np.diff(a["consistent_t"][:-1]) >= 1e-5)
    for i in range(1, a["step_t"].size - 1):
        previous = a["consistent_t"][a["consistent_t"] < a["step_t"][i]][-1]
        assert (i in kept) == (a["step_t"][i] - previous >= 1e-5)


@pytest.mark.parametrize("damping", [-0.5, [0.1, -1e-9, 0.0], np.inf])
def test_joint_damping_must_be_finite_and_not_negative(paper_robot, damping):
    with pytest.raises(InfeasibleSpecificationError, match="joint damping B must be finite"):
        GroundTruthDynamics(paper_robot, None, damping)
    assert GroundTruthDynamics(paper_robot, None, 0.0).joint_damping.tolist() == [0.0] * 3


def test_the_last_step_replaces_a_kept_step_closer_than_10_us(paper_setup, paper_scenario):
    from pp_pin._compiled import native
    from pp_pin.simulation.simulator import CONSISTENT_SPACING

    steps = [0.0, 4e-6, 2e-5, 4e-5, 4.5e-5]
    for given, kept in ((steps, [0.0, 2e-5, 4.5e-5]), (steps[:4], [0.0, 2e-5, 4e-5])):
        torque = native.testing.StepTorque(paper_setup.dynamics.native, None, CONSISTENT_SPACING)
        known = [torque.push(t, paper_scenario.q0, np.zeros(3)) for t in given]
        assert known[:3] == [[], [], []]  # a step's torque is known once the next kept one is
        assert sorted(set(sum(known, []) + torque.finish())) == list(range(len(kept)))
        assert torque.t == kept


def test_the_recorded_torque_is_the_controllers_at_the_recorded_state(paper_setup, paper_scenario):
    options = SimulationOptions(horizon=0.02)
    sim = Simulator(paper_setup.dynamics, paper_setup.controller, paper_setup.task, options)
    a = sim.run(paper_scenario.q0).arrays
    controller = paper_setup.controller
    for i in range(0, a["t"].size, 4):
        u = controller.torque(a["t"][i], a["q"][i], a["dq"][i], a["f"][i])
        np.testing.assert_allclose(a["u_raw"][i], u, rtol=1e-12)
        state = paper_setup.dynamics.contact_state(a["q"][i], a["dq"][i])
        assert a["f"][i] == state.normal_force and a["penetration"][i] == state.penetration


def test_a_two_sample_grid_differences_its_two_velocities(paper_robot):
    """The consistent torque on the grid: inverse dynamics with q̈ from differencing q̇, which
    for two samples is the one-sided quotient (not the raw output u = 0)."""
    dyn = GroundTruthDynamics(paper_robot, None)
    options = SimulationOptions(horizon=0.01, output_dt=0.01)
    a = Simulator(dyn, PassiveController(3), None, options).run(Q0).arrays
    assert a["t"].size == 2
    ddq = (a["dq"][1] - a["dq"][0]) / 0.01
    expected = [dyn.inverse_dynamics(a["q"][i], a["dq"][i], ddq) for i in range(2)]
    np.testing.assert_allclose(a["u"], expected, rtol=1e-9)
    assert np.abs(a["u"]).max() > 1e-3
