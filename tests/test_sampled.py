"""The sampled-data loop: zero-order hold, sensors, actuators and the envelope policies."""

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from pp_pin.actuators import Actuators
from pp_pin.control import PassiveController
from pp_pin.exceptions import InfeasibleSpecificationError, ScenarioError
from pp_pin.scenario import build, load_scenario, parse_scenario
from pp_pin.sensors import ForceSensor, JointEncoders, Sensors
from pp_pin.simulation import SampledSimulator, SamplingOptions, advise_step

SAMPLED = load_scenario("paper_sampled")
RINGING_START = 0.15
"""[s] paper_sampled's command rings until about 0.12 s (T_s λ_max(M⁻¹K) up to 2.7 at its
start, `test_paper_sampled_rings_at_its_start_and_is_smooth_after_it`)."""


def scenario(horizon: float, limits: str = "stop", past_ringing: bool = False, **sampling):
    """The bundled 1 kHz scenario over a shorter horizon, with sampling settings changed.

    ``past_ringing``: its start-up window covers the ringing start (`RINGING_START`, at
    most the horizon), for a run that tests another part of the loop and its verdict.
    """
    simulation = dataclasses.replace(
        SAMPLED.simulation,
        horizon=horizon,
        limits=limits,
        startup_window=min(RINGING_START, horizon) if past_ringing else 0.0,
    )
    return dataclasses.replace(
        SAMPLED, simulation=simulation, sampling=dataclasses.replace(SAMPLED.sampling, **sampling)
    )


def run(sc, **simulator):
    setup = build(sc)
    sim = setup.simulator
    for key, value in simulator.items():
        setattr(sim, key, value)
    return sim, sim.run(sc.q0, sc.dq0)


def test_the_papers_envelopes_stop_with_a_violation_event_not_a_nan():
    """The paper's values (ρ∞ = 1e-6 m, 1e-3 N, ζ_r = 1, (18) as written) at 1 kHz.

    The loop breaks at once: its torque passes the arm's 1000 N m first (reported), then
    the force error leaves its envelope (the run ends there).
    """
    paper = load_scenario("paper")
    sc = dataclasses.replace(
        paper,
        simulation=dataclasses.replace(paper.simulation, horizon=1.0, limits="report"),
        sampling=SamplingOptions(1e-3),
        sensors=Sensors(),
    )
    sim, result = run(sc)
    m, a = result.metrics, result.arrays
    assert m["status"] == "envelope_violated"
    event = m["event"]
    assert event["kind"] in ("envelope", "measured_envelope") and event["signal"] == "f"
    assert 0 < event["t"] < 0.1 and math.isfinite(event["xi"])
    assert event["effort_limited"] == bool(a["effort_limited"][-1])  # the last held torque's
    note = "actuator torque limit active" if event["effort_limited"] else "no actuator limit"
    assert f"at t = {event['t']:.6g} s" in m["message"] and note in m["message"]
    for key in ("q", "dq", "u", "u_command", "u_drive", "f", "e", "xi", "step_q", "step_xi"):
        assert np.all(np.isfinite(a[key])), key
    assert m["t_end"] == pytest.approx(a["step_t"][-1])
    assert any(w["kind"] == "loop_gain" for w in m["warnings"])  # 2.4 > 1 at t = 0


def test_effort_limit_is_flagged_exactly_where_the_command_exceeds_it():
    sc = dataclasses.replace(scenario(0.05, "report"), actuators=Actuators(effort_limit=60.0))
    _, result = run(sc)
    a, m = result.arrays, result.metrics
    over = (np.abs(a["u_command"]) > 60.0).any(axis=1)
    np.testing.assert_array_equal(a["effort_limited"].astype(bool), over)
    np.testing.assert_array_equal(a["u"], np.clip(a["u_command"], -60.0, 60.0))
    assert m["n_effort_limited"] == over.sum() > 0 and m["n_rate_limited"] == 0
    assert m["effort_limit"] == [60.0] * 3  # the drives', not the URDF's 1000 N m
    assert m["over_effort_limit"] == (np.abs(a["u_command"]).max(axis=0) > 60.0).tolist()
    # the verdict: the drives could not deliver the command at the first such sample
    first = int(np.argmax(over))
    joint = int(np.argmax(np.abs(a["u_command"][first]) > 60.0))
    crossing = m["limit_crossings"][0]
    assert m["status"] == "effort_exceeded" and crossing["kind"] == "effort"
    assert crossing["t"] == pytest.approx(a["t"][first]) and crossing["limit"] == 60.0
    assert crossing["joint"] == ("turret_joint", "shoulder_joint", "elbow_joint")[joint]
    assert crossing["value"] == a["u_command"][first, joint]
    assert m["t_end"] == pytest.approx(0.05)  # "report": the run went on


def test_a_limit_crossing_stops_the_run_under_the_stop_policy():
    sc = dataclasses.replace(scenario(0.05), actuators=Actuators(effort_limit=60.0))
    _, result = run(sc)
    m, a = result.metrics, result.arrays
    crossing = m["limit_crossings"][0]
    assert m["status"] == "effort_exceeded" and m["event"]["kind"] == "effort_exceeded"
    assert m["t_end"] == pytest.approx(crossing["t"]) == pytest.approx(a["t"][-1])
    assert m["message"] == (
        f"joint {crossing['joint']!r} torque |{crossing['value']:.6g}| N m above its limit "
        f"60 N m at t = {crossing['t']:.6g} s"
    )


def test_zero_order_hold_and_flags_per_sample():
    sc = scenario(0.05, "report")
    sc = dataclasses.replace(sc, actuators=Actuators(effort_limit=60.0, rate_limit=2e4))
    sim, result = run(sc)
    a, m = result.arrays, result.metrics
    assert m["mode"] == "sampled"
    np.testing.assert_allclose(np.diff(a["t"]), 1e-3)
    assert np.all(np.abs(a["u"]) <= 60.0)
    change = np.abs(np.diff(a["u"], axis=0))
    assert np.all(change <= 2e4 * 1e-3 * (1 + 1e-12))  # 20 N m per period after the first
    assert m["n_effort_limited"] == a["effort_limited"].sum() > 0
    assert m["n_rate_limited"] == a["rate_limited"].sum() > 0
    np.testing.assert_array_equal(a["consistent_u"], a["u"])  # the torque is exact
    # the plant saw the held torque: classical RK4 with u_applied[k] held over every physics
    # step of period k, from the recorded state at t_k, lands on the recorded steps
    n = round(1e-3 / sim.physics_dt)
    assert n > 1 and a["step_t"].size == n * (a["t"].size - 1) + 1
    np.testing.assert_allclose(a["step_t"][::n], a["t"], rtol=0, atol=1e-12)
    changed = np.flatnonzero((a["u"] != a["u_command"]).any(axis=1)[:-1])
    assert changed.size > 5  # periods where holding the command would be wrong
    for k in range(a["t"].size - 1):
        x = np.r_[a["step_q"][k * n], a["step_dq"][k * n]]
        held = rk4(sim.dynamics, x, a["u"][k], sim.physics_dt, n)
        recorded = np.c_[a["step_q"], a["step_dq"]][k * n + 1 : (k + 1) * n + 1]
        np.testing.assert_allclose(held, recorded, rtol=1e-10, atol=1e-12)
    k = changed[0]
    x = np.r_[a["step_q"][k * n], a["step_dq"][k * n]]
    commanded = rk4(sim.dynamics, x, a["u_command"][k], sim.physics_dt, n)
    assert np.abs(commanded[-1] - recorded_state(a, (k + 1) * n)).max() > 1e-6


def rk4(dynamics, x, u, h, n):
    """n classical RK4 steps of the plant under the constant torque u; every step's state."""
    nv = x.size // 2

    def rate(x):
        q, dq = x[:nv], x[nv:]
        return np.r_[dq, dynamics.acceleration(q, dq, u, dynamics.contact_state(q, dq))]

    states = []
    for _ in range(n):
        k1 = rate(x)
        k2 = rate(x + 0.5 * h * k1)
        k3 = rate(x + 0.5 * h * k2)
        k4 = rate(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        states.append(x)
    return np.array(states)


def recorded_state(a, i):
    return np.r_[a["step_q"][i], a["step_dq"][i]]


@pytest.mark.parametrize(
    "encoders",
    [
        JointEncoders(resolution=1e-3, velocity="difference"),
        JointEncoders(resolution=1e-4, noise_std=2e-4, velocity_noise_std=0.05, seed=4),
    ],
    ids=["quantised-differenced", "noisy-measured"],
)
def test_the_controller_acts_on_the_encoder_readings(encoders):
    """End to end: the recorded q_measured, q̇_measured are the encoder channel replayed on the
    true states, and every command is the controller's torque at those readings, not at the
    true state (with 1e-3 rad steps and differenced velocity they differ by up to ~1e3 N m)."""
    sensors = Sensors(ForceSensor(seed=3), encoders)
    sc = dataclasses.replace(
        scenario(0.03), sensors=sensors, actuators=Actuators(effort_limit=math.inf)
    )
    _, result = run(sc)
    a = result.arrays
    assert a["t"].size > 5
    channel = encoders.channel(1e-3)
    readings = [channel.read(q, dq) for q, dq in zip(a["q"], a["dq"])]
    q_m, dq_m = (np.array(r) for r in zip(*readings))
    np.testing.assert_array_equal(a["q_measured"], q_m)
    np.testing.assert_array_equal(a["dq_measured"], dq_m)
    if encoders.noise_std == 0:  # the documented law, independently of the channel
        np.testing.assert_array_equal(q_m, 1e-3 * np.round(a["q"] / 1e-3))
        np.testing.assert_allclose(dq_m[1:], np.diff(q_m, axis=0) / 1e-3, rtol=1e-12)
        np.testing.assert_array_equal(dq_m[0], a["dq"][0])
    controller = build(sc).controller
    controller.reset(q_m[0], dq_m[0], a["f_measured"][0], sc.simulation.horizon)
    expected = [
        controller.torque(t, q, dq, f) for t, q, dq, f in zip(a["t"], q_m, dq_m, a["f_measured"])
    ]
    np.testing.assert_allclose(a["u_command"], expected, rtol=1e-12, atol=1e-9)
    at_truth = [
        controller.torque(t, q, dq, f)
        for t, q, dq, f in zip(a["t"], a["q"], a["dq"], a["f_measured"])
    ]
    assert np.abs(a["u_command"] - at_truth).max() > 1.0  # the readings matter


def test_exact_sensors_deliver_the_true_state():
    _, result = run(scenario(0.01))
    a = result.arrays
    assert SAMPLED.sensors.encoders.resolution > 0  # the bundled scenario's are not exact
    _, exact = run(dataclasses.replace(scenario(0.01), sensors=Sensors.ideal()))
    e = exact.arrays
    np.testing.assert_array_equal(e["q_measured"], e["q"])
    np.testing.assert_array_equal(e["dq_measured"], e["dq"])
    np.testing.assert_array_equal(e["f_measured"], e["f"])
    assert not np.array_equal(a["q_measured"], a["q"])


@pytest.mark.parametrize("period", [1e-3, 5e-4, 3e-4])
def test_the_loop_gain_is_checked_at_the_first_sample(period):
    """T_s λ_max(M⁻¹ K) at t = 0 with the paper's ζ_r = 1 is ≈ 2.4 at 1 kHz: a warning when it
    passes 1 (at 1 and 2 kHz), none below (3.3 kHz). 9 periods: evaluated once, at t = 0."""
    paper = load_scenario("paper")
    sc = dataclasses.replace(
        paper,
        simulation=dataclasses.replace(paper.simulation, horizon=9 * period, startup_window=0.0),
        sampling=SamplingOptions(period),
    )
    setup = build(sc)
    result = setup.simulator.run(sc.q0, sc.dq0)
    m = result.metrics
    controller = build(sc).controller
    controller.reset(sc.q0, sc.dq0, result.arrays["f"][0], sc.simulation.horizon)
    gain = controller.velocity_gain()
    mass = pin.crba(setup.dynamics.model, setup.dynamics.model.createData(), sc.q0)
    mass = np.triu(mass) + np.triu(mass, 1).T
    ratio = period * np.linalg.eigvals(np.linalg.solve(mass, gain)).real.max()
    assert m["max_loop_gain_ratio"] == pytest.approx(ratio, rel=1e-9)
    assert m["max_loop_gain_ratio_t"] == 0.0
    warnings = [w for w in m["warnings"] if w["kind"] == "loop_gain"]
    if ratio > 1:
        assert warnings == [
            {"t": 0.0, "kind": "loop_gain", "ratio": pytest.approx(ratio), "limit": 2.0}
        ]
    else:
        assert warnings == [] and ratio > 0.5


def test_a_point_tip_pressing_on_the_plane_is_not_through_it():
    """tip_radius = 0: any penetration is contact, not the tip having gone through."""
    point_tip = dataclasses.replace(SAMPLED.contact, tip_radius=0.0)
    sc = dataclasses.replace(scenario(0.02, past_ringing=True), contact=point_tip)
    _, result = run(sc)
    m = result.metrics
    assert m["status"] == "finished" and m["contact_lost"] is False
    assert np.all(result.arrays["penetration"] > 0)


def test_the_default_physics_step_is_the_advice_rounded_down_to_a_fraction_of_the_period():
    """docs/scenarios.md: physics_dt defaults to the step-size advice, ≤ T_s, as T_s / n."""
    sim, result = run(scenario(0.002))
    advice = sim.advice.step
    n = round(1e-3 / sim.physics_dt)
    assert sim.physics_dt == pytest.approx(1e-3 / n, rel=1e-15)
    assert sim.physics_dt <= advice < 1e-3 / (n - 1)  # the largest such step under the advice
    assert result.metrics["solver"]["physics_dt"] == sim.physics_dt


def test_rk4_converges_at_fourth_order():
    """The plant between samples: the arm falls on the table and slides (u = 0)."""
    setup = build(SAMPLED)
    options = dataclasses.replace(SAMPLED.simulation, horizon=0.02)

    def final(h):
        sampling = SamplingOptions(1e-3, physics_dt=h)
        sim = SampledSimulator(setup.dynamics, PassiveController(3), None, options, sampling)
        arrays = sim.run(SAMPLED.q0, np.array([0.5, -0.3, 0.2])).arrays
        return np.r_[arrays["step_q"][-1], arrays["step_dq"][-1]]

    reference = final(1e-3 / 64)
    errors = [np.abs(final(1e-3 / n) - reference).max() for n in (2, 4)]
    assert 12 < errors[0] / errors[1] < 20  # 16 for a 4th-order method


def test_step_advice_is_the_arms_normal_inertia_on_the_contact_stiffness():
    setup = build(SAMPLED)
    advice = advise_step(setup.dynamics, SAMPLED.q0, 3.0)
    model = setup.dynamics.model
    data = model.createData()
    pin.computeJointJacobians(model, data, SAMPLED.q0)
    pin.updateFramePlacements(model, data)
    frame = setup.robot.tip_frame_id
    J = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
    minv = pin.computeMinverse(model, data, SAMPLED.q0)
    minv = np.triu(minv) + np.triu(minv, 1).T
    n = setup.plane.normal
    assert advice.normal_inertia == pytest.approx(1 / (n @ J @ minv @ J.T @ n), rel=1e-9)
    chi = (3.0 / 5000.0) ** (2 / 3)
    assert advice.contact_stiffness == pytest.approx(1.5 * 5000 * chi**0.5, rel=1e-12)
    omega = math.sqrt(advice.contact_stiffness / advice.normal_inertia)
    assert advice.contact_frequency == pytest.approx(omega)
    assert advice.friction_rate == pytest.approx(0.5 * 3.0 / 1e-3 / advice.tangent_inertia)
    assert advice.stable_step == pytest.approx(min(2.828 / omega, 2.785 / advice.friction_rate))
    assert advice.step < advice.stable_step


def test_saturate_policy_goes_on_past_the_envelope_until_the_plant_runs_away():
    """The paper's values at 1 kHz under ``saturate``: T_s λ_max(M⁻¹K) = 2.4 > 2 from t = 0,
    so the sampled velocity loop is unstable and the command grows without bound; the drives
    clip it at 1000 N m, the force error leaves its envelope (reported, the run goes on, ξ
    clipped) and the clipped torque then drives the tip through the surface: diverged."""
    paper = load_scenario("paper")
    sc = dataclasses.replace(
        paper,
        simulation=dataclasses.replace(paper.simulation, horizon=0.1, limits="report"),
        sampling=SamplingOptions(1e-3, envelope_policy="saturate"),
    )
    sim, result = run(sc)
    m, a = result.metrics, result.arrays
    gain = [w for w in m["warnings"] if w["kind"] == "loop_gain"]
    assert gain[0]["t"] == 0 and gain[0]["ratio"] > 2  # why: the loop cannot hold
    assert m["status"] == "diverged" and m["event"]["kind"] == "diverged"
    assert "the tip went through the surface" in m["message"]
    assert "(actuator torque limit active)" in m["message"]
    assert f"at t = {m['event']['t']:.6g} s" in m["message"]
    violation = m["first_violation"]
    assert m["inside_envelope"] is False and violation["signal"] == "f"
    assert violation["t"] < m["event"]["t"]  # not stopped at the envelope
    assert m["n_xi_saturated"] == (a["saturated"] > 0).sum() > 0
    assert np.all(a["saturated"][a["t"] < violation["t"] - 1e-3] == 0)
    assert m["n_effort_limited"] >= a["t"].size - 2  # the command is clipped throughout
    assert np.all(np.isfinite(a["u_command"])) and np.all(np.abs(a["u"]) <= 1000.0)


def test_a_measured_force_outside_the_envelope_stops_the_run_as_such():
    """2 N of sensor noise: the controller's measured ξ_f leaves the domain of T at 4 ms while
    the true errors stay inside; the event says it was the measurement."""
    sensors = Sensors(ForceSensor(noise_std=2.0, seed=0), JointEncoders.ideal())
    unlimited = Actuators(effort_limit=math.inf)  # 2 N of noise also asks > 1000 N m at 2 ms
    _, result = run(dataclasses.replace(scenario(0.05), sensors=sensors, actuators=unlimited))
    m = result.metrics
    event = m["event"]
    assert m["status"] == "envelope_violated" and m["first_violation"] is None
    assert event["kind"] == "measured_envelope" and event["signal"] == "f"
    assert event["t"] == pytest.approx(0.004) and not event["effort_limited"]
    assert not (0 < event["xi"] < 1)  # outside (0, 1), the positive side's domain
    assert m["message"] == (
        f"measured xi_f = {event['xi']:.6g} left the domain of T at t = 0.004 s "
        "(no actuator limit active)"
    )
    assert result.arrays["t"][-1] == pytest.approx(0.003)  # the last sample it acted on


@pytest.mark.parametrize("policy", ["saturate", "stop"])
def test_the_envelope_is_judged_on_the_true_force_not_the_measured_one(policy):
    """A sensor biased by +1.5 N: the controller keeps its measured force error inside
    (0, ρ_f), so the true error, 1.5 N lower, leaves the envelope through its lower bound 0.
    ``stop`` ends the run at that true violation; ``saturate`` (nothing to clip: the measured
    ξ stays inside) reaches the horizon and says when the envelope was left."""
    sensors = Sensors(ForceSensor(noise_std=0.0, bias=1.5), JointEncoders.ideal())
    sc = dataclasses.replace(scenario(0.1, envelope_policy=policy), sensors=sensors)
    # the biased force asks 2e4 N m at t = 0: the drives clip it, the verdict reports it
    # (limits = "report" lets the run go on, as this test is about the envelope)
    sc = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, limits="report"))
    _, result = run(sc)
    m, a = result.metrics, result.arrays
    np.testing.assert_allclose(a["f_measured"] - a["f"], 1.5, rtol=0, atol=1e-12)
    violation = m["first_violation"]
    assert m["inside_envelope"] is False and violation["signal"] == "f" and violation["xi"] < 0
    assert m["n_xi_saturated"] == 0
    where = (
        f"xi_f = {violation['xi']:.6g} crossed its lower bound (0, 1) at t = {violation['t']:.6g} s"
    )
    if policy == "stop":
        assert m["status"] == "envelope_violated" and m["event"]["kind"] == "envelope"
        assert m["event"]["t"] == violation["t"] and m["message"].startswith(where)
    else:  # the earliest failure names the status: the torque at t = 0, then the envelope
        assert m["status"] == "effort_exceeded" and m["event"] is None
        assert m["t_end"] == pytest.approx(0.1)
        assert m["message"].startswith("reached the horizon, but joint 'turret_joint' torque")
        assert f"; {where}; " in m["message"]  # then the start's ringing, listed after it
        assert m["message"].endswith("(threshold 10%)")


@pytest.mark.parametrize("policy", ["hold", "skip", "stop"])
def test_dropout_policies(policy):
    sensors = Sensors(ForceSensor(dropout_probability=0.1, dropout_policy=policy, seed=2))
    sc = dataclasses.replace(scenario(0.05, "report", past_ringing=True), sensors=sensors)
    _, result = run(sc)
    m, a = result.metrics, result.arrays
    assert m["n_force_dropouts"] > 0
    if policy == "stop":
        assert m["status"] == "sensor_dropout" and m["event"]["kind"] == "sensor_dropout"
        assert m["n_force_dropouts"] == 1
        return
    # holding the last force keeps the 1 kHz loop inside; holding the last torque does not
    assert m["status"] == ("finished" if policy == "hold" else "envelope_violated")
    missing = a["force_valid"] == 0
    assert missing.sum() == m["n_force_dropouts"]
    held = a["f_measured"][1:][missing[1:]] == a["f_measured"][:-1][missing[1:]]
    assert held.all()  # the last delivered value
    if policy == "skip":
        assert m["n_controller_skipped"] == m["n_force_dropouts"]
        rows = np.flatnonzero(missing[1:]) + 1
        np.testing.assert_array_equal(a["u_command"][rows], a["u_command"][rows - 1])
    else:
        assert m["n_controller_skipped"] == 0


def test_default_sensors_are_seeded():
    sc = dataclasses.replace(scenario(0.02), sensors=Sensors())
    first, second = (run(sc)[1].arrays for _ in range(2))
    np.testing.assert_array_equal(first["f_measured"], second["f_measured"])
    assert not np.array_equal(first["f_measured"], first["f"])
    other = Sensors(dataclasses.replace(ForceSensor(), seed=9), JointEncoders())
    third = run(dataclasses.replace(sc, sensors=other))[1].arrays
    assert not np.array_equal(third["f_measured"], first["f_measured"])


def test_sensors_need_the_sampled_mode():
    data = {
        "robot": {"urdf": "paper_arm", "tip_frame": "fingertip", "q0": [0.0, 0.5, 1.0]},
        "controller": {"type": "passive"},
        "sensors": {"force": {}},
    }
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == (
        'sensors: measurement models need simulation.mode = "sampled" (the '
        "continuous-time loop is the paper's: exact measurements)"
    )


def test_scenario_keys_reach_the_simulator():
    setup = build(SAMPLED)
    sim = setup.simulator
    assert isinstance(sim, SampledSimulator)
    assert sim.sampling.control_period == 1e-3 and sim.sampling.envelope_policy == "stop"
    assert sim.sensors.force.noise_std == 0.02
    assert sim.sensors.encoders.resolution == pytest.approx(2 * math.pi / 2**18)
    assert SAMPLED.gains.force_rate_floor == 2.0 and SAMPLED.gains.zeta_r == 0.4


def test_the_variant_is_what_holds_the_1khz_loop():
    """paper_sampled as bundled holds (tests/test_bundled_scenarios.py checks every sample);
    with c = 0, i.e. the paper's (18), the same loop breaks where ḟ_r crosses zero."""
    paper_law = dataclasses.replace(
        SAMPLED, gains=dataclasses.replace(SAMPLED.gains, force_rate_floor=0.0)
    )
    _, result = run(paper_law)
    m = result.metrics
    assert m["status"] == "envelope_violated" and m["event"]["signal"] == "f"
    assert 0.3 < m["event"]["t"] < 1.0


def test_a_horizon_that_is_not_a_whole_number_of_periods_is_refused():
    with pytest.raises(InfeasibleSpecificationError) as info:
        run(scenario(0.0105))
    assert str(info.value) == (
        "simulation.horizon = 0.0105 s is not a whole number of control periods (0.001 s): use "
        "e.g. 0.01 s"
    )


def test_sampled_keys_need_the_sampled_mode():
    data = {
        "robot": {"urdf": "paper_arm", "tip_frame": "fingertip", "q0": [0.0, 0.5, 1.0]},
        "controller": {"type": "passive"},
        "simulation": {"control_period": 1e-3},
    }
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == (
        'simulation.control_period: only for a sampled loop; add mode = "sampled" to '
        "[simulation] (the default mode is continuous)"
    )


def test_step_advice_includes_the_slope_of_the_joints_friction():
    """xarm7: URDF damping 2-10 N m s/rad and 1 N m of Coulomb friction regularised over
    v = 0.01 rad/s, a slope of 100 N m s/rad: the fastest decay λ_max(M⁻¹(B + F_c/v))."""
    import scipy.linalg

    from pp_pin import GroundTruthDynamics, load_robot

    robot = load_robot("xarm7", "link7")
    dynamics = GroundTruthDynamics(robot)  # no contact: the joints alone set the step
    q = np.array([0.0, 0.3, 0.0, 1.0, 0.0, 0.7, 0.0])
    advice = advise_step(dynamics, q, 0.0)
    mass = dynamics.mass_matrix(q)
    slope = np.diag(robot.joint_damping + robot.model.friction / 0.01)
    rate = scipy.linalg.eigh(slope, mass, eigvals_only=True)[-1]
    assert advice.joint_damping_rate == pytest.approx(rate, rel=1e-12)
    assert advice.stable_step == pytest.approx(2.785 / rate)
    assert advice.step == pytest.approx(0.5 * 2.785 / rate)
    without = scipy.linalg.eigh(np.diag(robot.joint_damping), mass, eigvals_only=True)[-1]
    assert rate > 5 * without  # the friction's slope, not the viscous damping, sets it


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"control_period": 0.0}, "sampling control_period must be finite and > 0 s, got 0.0"),
        ({"physics_dt": 2e-3}, "sampling physics_dt = 0.002 s exceeds control_period = 0.001 s"),
        ({"envelope_policy": "clip"}, "sampling envelope_policy must be one of stop, saturate"),
    ],
)
def test_sampling_options_are_validated(kwargs, message):
    with pytest.raises(InfeasibleSpecificationError) as info:
        SamplingOptions(**kwargs)
    assert str(info.value).startswith(message)


def test_the_loops_force_dropouts_are_the_sensors_seeded_draws_and_hold_the_last_reading():
    """End to end, against the sensor alone: the samples the loop marks missing are those the
    same seeded sensor drops when read once per control period (never the first, delivered
    even at a 60 % dropout rate), and a missing sample gives the controller the last
    delivered force, which for an exact sensor is the true force of that earlier sample."""
    sensor = ForceSensor(noise_std=0.0, dropout_probability=0.6, dropout_policy="hold", seed=7)
    sc = dataclasses.replace(
        scenario(0.04, "report"), sensors=Sensors(sensor, JointEncoders.ideal())
    )
    _, result = run(sc)
    a = result.arrays
    channel = sensor.channel(1e-3, float(a["f"][0]))
    expected = [channel.read(float(f)).valid for f in a["f"]]
    np.testing.assert_array_equal(a["force_valid"] == 1, expected)
    assert expected[0] and 0.4 < 1 - np.mean(expected) < 0.8
    last = np.maximum.accumulate(np.where(a["force_valid"] == 1, np.arange(a["t"].size), 0))
    np.testing.assert_array_equal(a["f_measured"], a["f"][last])
    assert result.metrics["n_force_dropouts"] == (a["force_valid"] == 0).sum()


def test_the_run_reports_its_first_envelope_violation_not_a_later_one():
    """A sensor biased by +1.5 N under ``saturate``: the true force error leaves its envelope
    and stays out while the run goes on. first_violation is the first accepted physics step
    outside (every earlier step inside), though many later steps are outside too."""
    sensors = Sensors(ForceSensor(noise_std=0.0, bias=1.5), JointEncoders.ideal())
    sc = dataclasses.replace(scenario(0.02, envelope_policy="saturate"), sensors=sensors)
    sc = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, limits="report"))
    _, result = run(sc)
    a, first = result.arrays, result.metrics["first_violation"]
    f = result.metrics["errors"].index("f")
    xi_f = a["step_xi"][:, f]
    outside = ~((first["lower"] < xi_f) & (xi_f < first["upper"]))
    k = np.flatnonzero(outside)
    assert first["signal"] == "f" and k.size > 10 and a["step_t"][k[-1]] > first["t"]
    assert first["t"] == a["step_t"][k[0]] and first["xi"] == xi_f[k[0]]


def test_paper_sampled_rings_at_its_start_and_is_smooth_after_it():
    """Its sampled velocity loop starts at T_s λ_max(M⁻¹K) ≈ 2.7 > 1: a pole of the loop
    beyond −1 at first, then between −1 and 0, so the command alternates from sample to
    sample (±20–60 N m, 1 % of the limit is 10 N m) until the gain falls, about 0.12 s in.
    The ringing measure says so; after the start-up it is smooth."""
    short = dataclasses.replace(SAMPLED.simulation, horizon=0.5)
    m = run(dataclasses.replace(SAMPLED, simulation=short))[1].metrics
    assert m["status"] == "ringing" and "command rings" in m["message"]
    assert m["max_loop_gain_ratio"] > 2.0
    figures = m["smoothness"]
    assert max(figures["max_reversal_share"]) > 0.9 and max(figures["max_reversal_share_t"]) < 0.2
    after = dataclasses.replace(short, startup_window=RINGING_START)
    m = run(dataclasses.replace(SAMPLED, simulation=after))[1].metrics
    assert m["status"] == "finished"
    assert max(m["smoothness"]["max_reversal_share"]) < 0.05
