"""``pp-pin check``: what a scenario implies before it runs (no simulation)."""

import math
import time
from typing import Any, NamedTuple

from .._linalg import generalized_eigh
from ._format import floats, numbers


class PhysicsStep(NamedTuple):
    """The physics step of a sampled loop and what sets it.

    Attributes:
        step: The advised RK4 step [s].
        substeps: RK4 steps per control period.
        limited_by: The term that sets the step, with its numbers.
        relax: The scenario keys that lengthen it.
        configured: ``simulation.physics_dt`` when the scenario sets it [s], else None.
    """

    step: float
    substeps: int
    limited_by: str
    relax: str
    configured: float | None


class ScenarioCheck(NamedTuple):
    """What ``pp-pin check`` prints.

    Attributes:
        name: The scenario's name.
        resolved: The scenario's TOML data with every default filled in.
        mode: ``continuous`` or ``sampled``.
        control_period: T_s [s] (None: continuous time).
        horizon: The simulated time [s].
        plane_point: A point of the plane, world [m] (None: no contact).
        plane_normal: The plane's normal into the surface (None: no contact).
        tip_position: The tip's position at q0, world [m].
        initial_force: f(0) at q0 [N] (None: no contact).
        peak_desired_force: The largest f_d over the horizon [N] (None: no force task).
        peak_penetration: The static penetration χ at that force [m].
        tip_radius: The tip sphere's radius [m].
        physics_step: The sampled loop's physics step (None: continuous time).
        velocity_gain_rate: λ_max(M⁻¹K) at q0 [1/s], K the controller's velocity gain
            (None: a controller without one).
        loop_gain: T_s λ_max(M⁻¹K) at q0 (None: continuous time or no velocity gain).
        expected_run_time: The run's wall time expected on this machine [s].
        expected_how: How `expected_run_time` was measured.
        seconds: How long the check took [s].
    """

    name: str
    resolved: dict
    mode: str
    control_period: float | None
    horizon: float
    plane_point: tuple[float, float, float] | None
    plane_normal: tuple[float, float, float] | None
    tip_position: tuple[float, float, float]
    initial_force: float | None
    peak_desired_force: float | None
    peak_penetration: float | None
    tip_radius: float | None
    physics_step: PhysicsStep | None
    velocity_gain_rate: float | None
    loop_gain: float | None
    expected_run_time: float
    expected_how: str
    seconds: float


def resolved_data(scenario: Any) -> dict:
    """A scenario's TOML data with every default filled in (the schema's defaults)."""
    from ..scenario.reading import validate
    from ..scenario.schema import ScenarioFile

    tables = validate(ScenarioFile, scenario.source)
    # warnings=False: a union picked by the value's shape (a table or a list of tables) has
    # no tag to serialise by; pydantic then tries its members in order, which is right here
    return tables.model_dump(mode="json", exclude_none=True, warnings=False)


def physics_step(setup: Any, scenario: Any) -> PhysicsStep | None:
    """The physics step a sampled loop takes at q0 and its cause (None: continuous time)."""
    if scenario.sampling is None:
        return None
    f0 = 0.0
    if setup.dynamics.contact is not None:
        f0 = setup.dynamics.contact_state(scenario.q0, scenario.dq0).normal_force
    advice = setup.simulator.step_advice(scenario.q0, f0)
    period = scenario.sampling.control_period
    configured = scenario.sampling.physics_dt
    step = advice.step if configured is None else configured
    substeps = math.ceil(period / min(step, period) - 1e-9)
    return PhysicsStep(advice.step, substeps, advice.limited_by, advice.relax, configured)


def check_scenario(scenario: Any, probe_periods: int = 200) -> ScenarioCheck:
    """Dry-run a loaded scenario: build it, evaluate it at q0, time a short probe.

    Args:
        scenario: A loaded `pp_pin.scenario.Scenario`.
        probe_periods: Control periods of the probe run that times a sampled loop (a
            continuous-time run is probed on its first tenth).
    """
    import dataclasses

    from .._logs import quiet
    from ..scenario import build
    from ..scenario.building import static_penetration

    started = time.perf_counter()
    setup = build(scenario)
    built = time.perf_counter() - started
    q0, dq0 = scenario.q0, scenario.dq0
    sim = scenario.simulation
    tip = setup.kinematics.tip_position(q0)
    plane_point = plane_normal = f0 = peak = chi = radius = None
    if setup.plane is not None and scenario.contact is not None:
        plane_point, plane_normal = floats(setup.plane.point), floats(setup.plane.normal)
        f0 = float(setup.dynamics.contact_state(q0, dq0).normal_force)
        radius = float(scenario.contact.tip_radius)
        if setup.task is not None:
            peak, chi = static_penetration(scenario, setup.task)
    step = physics_step(setup, scenario)
    rate = _velocity_gain_rate(setup, scenario, f0 or 0.0)
    period = None if scenario.sampling is None else scenario.sampling.control_period
    loop_gain = None if rate is None or period is None else rate * period
    if period is not None:
        short = min(sim.horizon, probe_periods * period)
        how = f"a {short:g} s probe ({round(short / period)} periods) scaled to the horizon"
    else:
        short = sim.horizon / 10
        how = (
            f"a {short:g} s probe (the first tenth) scaled to the horizon; the adaptive step "
            "varies along a run, so this is rough"
        )
    window = min(sim.startup_window, short)
    probe = dataclasses.replace(
        scenario, simulation=dataclasses.replace(sim, horizon=short, startup_window=window)
    )
    with quiet():
        probe_setup = build(probe)
        start = time.perf_counter()
        t_end = probe_setup.simulator.run(probe.q0, probe.dq0).metrics["t_end"]
        seconds = time.perf_counter() - start
    expected = built + seconds * sim.horizon / max(t_end, period or 1e-3 * short, 1e-12)
    return ScenarioCheck(
        scenario.name,
        resolved_data(scenario),
        "continuous" if period is None else "sampled",
        period,
        float(sim.horizon),
        plane_point,
        plane_normal,
        floats(tip),
        f0,
        peak,
        chi,
        radius,
        step,
        rate,
        loop_gain,
        expected,
        how,
        time.perf_counter() - started,
    )


def _velocity_gain_rate(setup: Any, scenario: Any, f0: float) -> float | None:
    """λ_max(M⁻¹K) at q0 [1/s] after the controller's first evaluation (None: no K)."""
    controller = setup.controller
    controller.reset(scenario.q0, scenario.dq0, f0, scenario.simulation.horizon)
    controller.torque(0.0, scenario.q0, scenario.dq0, f0)
    gain = controller.velocity_gain()
    if gain is None:
        return None
    mass = setup.dynamics.mass_matrix(scenario.q0)
    return float(generalized_eigh(gain, mass)[0][-1])


def check_text(check: ScenarioCheck) -> str:
    """The check as ``pp-pin check`` prints it (the resolved scenario not included)."""
    mode = (
        "continuous time"
        if check.mode == "continuous"
        else f"sampled, T_s {check.control_period:g} s"
    )
    lines = [f"scenario {check.name}: {mode}, horizon {check.horizon:g} s"]
    lines.append(f"tip at q0: {numbers(check.tip_position)} m")
    if check.plane_point is not None:
        lines.append(
            f"plane through {numbers(check.plane_point)} m, normal {numbers(check.plane_normal)}"
            f" (into the surface); f(0) = {check.initial_force:.4g} N"
        )
    else:
        lines.append("no contact: no plane")
    if check.peak_penetration is not None:
        share = check.peak_penetration / check.tip_radius
        lines.append(
            f"static penetration at the peak desired force {check.peak_desired_force:.4g} N: "
            f"{check.peak_penetration:.3g} m, {share:.1%} of the tip radius "
            f"{check.tip_radius:g} m"
            + (
                " (deeper than the tip is round: soften the contact or use a larger tip)"
                if share > 0.5
                else ""
            )
        )
    step = check.physics_step
    if step is None:
        lines.append("physics step: adaptive (the continuous-time integrator's error control)")
    else:
        given = (
            "" if step.configured is None else f" (simulation.physics_dt = {step.configured:g} s)"
        )
        lines.append(
            f"physics step {step.step:.3g} s advised{given}, {step.substeps} RK4 steps per "
            f"period; limited by the {step.limited_by}"
        )
        if step.relax:
            lines.append(f"  to lengthen it: {step.relax}")
    if check.loop_gain is not None:
        lines.append(
            f"loop gain at q0: T_s lambda_max(M^-1 K) = {check.loop_gain:.3g} (a sampled loop "
            "breaks near 2; warned above 1)"
        )
    elif check.velocity_gain_rate is not None:
        lines.append(
            f"velocity loop at q0: lambda_max(M^-1 K) = {check.velocity_gain_rate:.4g} 1/s"
        )
    lines.append(f"expected run time ≈ {check.expected_run_time:.2g} s ({check.expected_how})")
    lines.append(f"checked in {check.seconds:.2f} s; no run was made")
    return "\n".join(lines) + "\n"
