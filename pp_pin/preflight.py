"""Preflight: what a run's settings imply, checked before any work; every message names its key.

Each check here needs more than one scenario key, so none of them belongs to the parsing of
one table. `pp_pin.scenario.build` calls `before_build` (with the bounds on every size a run
implies, `pp_pin.simulation.options.check_sizes`) before it loads the robot, and
`with_robot` once the tip's Jacobian at q0 is known.

- **Sensors that cannot deliver** (`check_sensors`) are refused: a control period at least
  the horizon (the controller runs once), a latency of at least the run (the controller only
  ever sees the settled f(0) + bias), dropouts that leave no sample after the first, a
  low-pass that follows less than 1 % of a change within the run, force noise (after the
  low-pass), a force bias, an encoder resolution or noise (at the tip, through the
  Jacobian at q0) as large as the envelope's band at t = 0. Degenerate ones run with one
  ``warning:`` line saying what the controller will see: a latency of at least half the
  run, a low-pass slower than the run,
  >= 50 % dropouts, a range below the desired force, a bias, noise or resolution as large
  as the envelope's final band.
- **A start-up window** past the horizon runs with a ``warning:`` line (the effort
  limits are never checked).
- **References** (`check_references`): f_d > 0 over the horizon (the tip pushes; a plane
  cannot pull); a transition (a line's or smooth step's duration, a circle's ramp, the
  breakpoints of a piecewise reference) shorter than the loop's resolution (the control
  period, or the output step in continuous time) is refused: the reference, promised C², is
  a step there, and so is a sinusoid or circle with less than two samples per period.
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ._compiled import native
from .baselines import PDPIGains
from .exceptions import InfeasibleSpecificationError, ScenarioInfeasibleError
from .simulation.options import MAX_OUTPUT_SAMPLES, SamplingOptions, SimulationOptions, check_sizes
from .trajectories import Circle, Line, Piecewise, Shifted, Sinusoid, SmoothStep, Trajectory

logger = logging.getLogger(__name__)

MAX_GRID_POINTS = 1_000_000
"""The most points a reference is sampled at by these checks."""
FILTER_FROZEN = 0.01
"""A low-pass whose step response reaches less than this within the run freezes the reading."""
DROPOUT_WARNING = 0.5


def before_build(scenario) -> None:
    """The sizes and the references of a `pp_pin.scenario.Scenario`, before any work.

    Raises:
        ScenarioInfeasibleError: The message names the key and the valid range.
    """
    simulation = scenario.simulation
    if simulation.startup_window > simulation.horizon:
        logger.warning(
            "simulation.startup_window = %g s is past the horizon %g s: the motor torque is "
            "never checked against the effort limits in this run",
            simulation.startup_window,
            simulation.horizon,
        )
    try:
        check_sizes(scenario.simulation, scenario.sampling)
        check_integrator(scenario.gains, scenario.simulation)
        if scenario.task is not None:
            check_references(scenario.task, scenario.simulation, scenario.sampling)
    except InfeasibleSpecificationError as exc:
        raise ScenarioInfeasibleError(str(exc)) from exc


def check_integrator(gains, simulation: SimulationOptions) -> None:
    """The PD-PI baseline's force integrator keeps one sample per ``integral_period``: bounded.

    Raises:
        InfeasibleSpecificationError: More than `MAX_OUTPUT_SAMPLES` samples over the horizon.
    """
    if not isinstance(gains, PDPIGains):
        return
    samples = simulation.horizon / gains.integral_period
    if samples > MAX_OUTPUT_SAMPLES:
        raise InfeasibleSpecificationError(
            f"controller.integral_period = {gains.integral_period:g} s: horizon / "
            f"integral_period = {samples:.3g} integrator samples; at most "
            f"{MAX_OUTPUT_SAMPLES:g} (valid: integral_period >= "
            f"{simulation.horizon / MAX_OUTPUT_SAMPLES:.3g} s for this horizon)"
        )


def with_robot(scenario, tip_jacobian: np.ndarray) -> None:
    """The sensors of a scenario, with the tip's Jacobian at q0 (6 x n, world-aligned).

    Raises:
        ScenarioInfeasibleError: A sensor the controller could never use; the message names
            its key.
    """
    try:
        check_sensors(
            scenario.simulation,
            scenario.sampling,
            scenario.sensors,
            scenario.task,
            tip_jacobian[:3],
        )
    except InfeasibleSpecificationError as exc:
        raise ScenarioInfeasibleError(str(exc)) from exc


def check_sensors(
    simulation: SimulationOptions,
    sampling: SamplingOptions | None,
    sensors,
    task=None,
    jacobian: np.ndarray | None = None,
) -> None:
    """Refuse sensors that cannot deliver; one ``warning`` for each degenerate setting.

    Args:
        simulation: The run's settings (its horizon).
        sampling: The sampled loop, or None (continuous time: exact measurements).
        sensors: Its `pp_pin.sensors.Sensors`, or None (exact).
        task: The `pp_pin.scenario.TaskSpec` (its envelopes and force reference), or None.
        jacobian: The tip's translational Jacobian at q0 [m/rad] (3 x n), for the encoders.

    Raises:
        InfeasibleSpecificationError: A sensor the controller could never use; the message
            names the sensor key and what the controller would see.
    """
    if sampling is None or sensors is None:
        return
    period, horizon = sampling.control_period, simulation.horizon
    samples = int(round(horizon / period))
    force = sensors.force
    if force.latency >= samples:
        raise InfeasibleSpecificationError(
            f"sensors.force.latency = {force.latency} samples ({force.latency * period:g} s) "
            f"is not shorter than the run's {samples} control samples ({horizon:g} s): the "
            "controller would only ever see the settled initial reading f(0) + bias "
            f"(valid: latency < {samples})"
        )
    if 2 * force.latency >= samples:
        logger.warning(
            "sensors.force.latency = %d samples (%g s) is at least half the run's %d samples: "
            "for its first %g s the controller sees the settled initial reading f(0) + bias",
            force.latency,
            force.latency * period,
            samples,
            force.latency * period,
        )
    gain = 1.0
    if math.isfinite(force.cutoff_frequency):
        gain = native.low_pass_gain(force.cutoff_frequency, period)
        # the share of a step the filtered reading follows within the run
        followed = -math.expm1(samples * math.log1p(-gain)) if gain < 1 else 1.0
        tau = 1 / (2 * math.pi * force.cutoff_frequency)
        where = f"sensors.force.cutoff_frequency = {force.cutoff_frequency:g} Hz"
        if followed < FILTER_FROZEN:
            raise InfeasibleSpecificationError(
                f"{where}: the low-pass's time constant {tau:.3g} s is {tau / horizon:.3g} x "
                f"the horizon, so within the run the reading follows {100 * followed:.2g} % "
                "of any change of the force: the controller would see a frozen reading "
                f"(valid: cutoff_frequency >= {_cutoff_for(FILTER_FROZEN, samples, period):.3g}"
                " Hz, or none)"
            )
        if tau > horizon:
            logger.warning(
                "%s: the low-pass's time constant %.3g s exceeds the horizon %g s: within the "
                "run the controller sees at most %.3g %% of a change of the force",
                where,
                tau,
                horizon,
                100 * followed,
            )
    _check_dropouts(force, samples, period)
    if task is not None:
        _check_against_envelopes(sensors, gain, task, jacobian, simulation)


def _cutoff_for(share: float, samples: int, period: float) -> float:
    """The cut-off [Hz] whose step response reaches ``share`` after ``samples`` samples."""
    gain = -math.expm1(math.log1p(-share) / samples)
    return -math.log1p(-gain) / (2 * math.pi * period)


def _check_dropouts(force, samples: int, period: float) -> None:
    p = force.dropout_probability
    if p < DROPOUT_WARNING:
        return
    where = f"sensors.force.dropout_probability = {p:.10g}"
    arriving = (samples - 1) * (1 - p)
    if arriving < 1:
        raise InfeasibleSpecificationError(
            f"{where}: of the run's {samples} force samples about {arriving:.2g} would arrive "
            "after the first: the controller would only ever see f(0) (valid: "
            f"dropout_probability < {1 - 1 / max(samples - 1, 1):.6g})"
        )
    sees = {
        "hold": f"the last delivered force, held {1 / (1 - p):.3g} control periods on average",
        "skip": "no new command on a missing sample: the previous torque is held "
        f"{1 / (1 - p):.3g} control periods on average",
        "stop": "nothing: the run ends at its first missing sample, on average after "
        f"{period / p:.3g} s",
    }[force.dropout_policy]
    logger.warning(
        "%s: %.3g %% of the force samples are missing (about %.3g of %d arrive); with "
        "dropout_policy = %s the controller sees %s",
        where,
        100 * p,
        arriving + 1,
        samples,
        force.dropout_policy,
        sees,
    )


def _bands(envelope) -> tuple[float, float]:
    """The width (1 + M) rho of an envelope's band at t = 0 and at t -> inf [its unit]."""
    return (1 + envelope.overshoot) * envelope.rho0, (1 + envelope.overshoot) * envelope.rho_inf


def _check_reading(
    key: str, value: float, unit: str, scale: float, what: str, error_unit: str, envelopes
) -> None:
    """A reading's error, ``scale`` x ``value`` [the envelopes' unit], against their bands.

    At least the narrowest band at t = 0: refused (the envelope is infeasible from the
    start); at least its final band: a warning (the measured error leaves the envelope once
    it shrinks).
    """
    start, final = min(_bands(e)[0] for e in envelopes), min(_bands(e)[1] for e in envelopes)
    error = scale * value
    if error >= start:
        raise InfeasibleSpecificationError(
            f"{key} = {value:g} {unit}: {what} {error:.3g} {error_unit}, as much as the "
            f"envelope's band (1 + M) rho0 = {start:.3g} {error_unit} at t = 0: the measured "
            "error would leave its envelope "
            f"from the start (valid: {key} < {start / scale:.3g} {unit}, and below "
            f"{final / scale:.3g} {unit} to hold the final band)"
        )
    if error >= final:
        logger.warning(
            "%s = %g %s: %s %.3g %s, as much as the envelope's final band (1 + M) rho_inf = "
            "%.3g %s: the measured error will leave its envelope once it has shrunk (below "
            "%.3g %s it would not)",
            key,
            value,
            unit,
            what,
            error,
            error_unit,
            final,
            error_unit,
            final / scale,
            unit,
        )


def _check_against_envelopes(sensors, gain: float, task, jacobian, simulation) -> None:
    """Noise, resolution and range against the envelopes the readings are held in."""
    force, encoders = sensors.force, sensors.encoders
    # white noise through y_k = y_k-1 + a (x_k - y_k-1): its standard deviation
    _check_reading(
        "sensors.force.noise_std",
        force.noise_std,
        "N",
        native.filtered_noise_std(1.0, gain),
        "the force reading's noise after the low-pass is",
        "N",
        (task.force_envelope,),
    )
    _check_reading(
        "sensors.force.bias",
        abs(force.bias),
        "N (in magnitude)",
        1.0,
        "the force reading's offset is",
        "N",
        (task.force_envelope,),
    )
    desired = _sample(task.force, simulation, "task.force")[:, 0]
    if force.range < desired[0]:
        raise InfeasibleSpecificationError(
            f"sensors.force.range = {force.range:g} N is below the desired force at t = 0, "
            f"{desired[0]:.6g} N: the reading could never reach f_d (valid: range > "
            f"{float(np.max(desired)):.6g} N, the peak of f_d)"
        )
    peak = float(np.max(desired))
    if force.range < peak:
        logger.warning(
            "sensors.force.range = %g N is below the desired force's peak %.6g N: the "
            "controller sees at most %g N while f_d asks for more",
            force.range,
            peak,
            force.range,
        )
    if jacobian is None:
        return
    gain_m = float(np.linalg.norm(jacobian, 2))  # [m/rad]: the most a joint error moves the tip
    for key, share in (("resolution", 0.5), ("noise_std", 1.0)):  # the error: half a step
        _check_reading(
            f"sensors.encoders.{key}",
            getattr(encoders, key),
            "rad",
            share * gain_m,
            "the tip error it makes at q0 is up to",
            "m",
            task.position_envelopes,
        )


def _grid(simulation: SimulationOptions) -> np.ndarray:
    step = max(1e-3, simulation.horizon / MAX_GRID_POINTS)
    return np.linspace(0.0, simulation.horizon, int(math.ceil(simulation.horizon / step)) + 1)


def _sample(trajectory: Trajectory, simulation: SimulationOptions, key: str) -> np.ndarray:
    """The reference and its derivatives on the check grid; refused if they overflow."""
    try:
        return trajectory.sample(_grid(simulation))
    except (OverflowError, FloatingPointError):
        raise InfeasibleSpecificationError(
            f"{key}: the reference overflows a float on [0, horizon]"
        ) from None


def check_references(task, simulation: SimulationOptions, sampling: SamplingOptions | None) -> None:
    """f_d > 0 over the horizon; no transition shorter than the resolution, no aliasing.

    Args:
        task: The `pp_pin.scenario.TaskSpec`.
        simulation: The run's settings (horizon, output_dt).
        sampling: The sampled loop (its control period is the resolution), or None.

    Raises:
        InfeasibleSpecificationError: f_d(t) <= 0 somewhere on [0, horizon], a reference
            that is not finite, a transition shorter than the resolution, or a frequency
            above the resolution's Nyquist frequency.
    """
    resolution, what = (
        (simulation.output_dt, "output step")
        if sampling is None
        else (sampling.control_period, "control period")
    )
    for key, trajectory in (("task.position", task.position), ("task.force", task.force)):
        frequency = _frequency(trajectory)
        if frequency * resolution > math.pi:
            raise InfeasibleSpecificationError(
                f"{key}.frequency = {frequency:g} rad/s: its period {2 * math.pi / frequency:.3g}"
                f" s is less than two {what}s ({resolution:g} s): the controller would see the "
                f"reference aliased (valid: frequency <= {math.pi / resolution:.6g} rad/s, or a "
                f"shorter {what})"
            )
    times = _grid(simulation)
    fd = _sample(task.force, simulation, "task.force")[:, 0]
    if not np.all(np.isfinite(fd)):
        i = int(np.flatnonzero(~np.isfinite(fd))[0])
        raise InfeasibleSpecificationError(
            f"task.force: f_d(t) = {fd[i]} N at t = {times[i]:.6g} s; it must be finite"
        )
    if fd.min() <= 0:
        i = int(np.argmin(fd))
        raise InfeasibleSpecificationError(
            f"task.force: f_d must be > 0 (the tip pushes on the plane; a plane cannot pull), "
            f"but f_d({times[i]:.6g} s) = {fd[i]:.6g} N"
        )
    position = _sample(task.position, simulation, "task.position")
    if not np.all(np.isfinite(position)):
        raise InfeasibleSpecificationError(
            "task.position: the desired position is not finite on [0, horizon]"
        )
    for key, trajectory in (("task.position", task.position), ("task.force", task.force)):
        for name, value in _transitions(trajectory):
            if 0 < value < resolution:
                raise InfeasibleSpecificationError(
                    f"{key}.{name} = {value:g} s is shorter than the {what} {resolution:g} s: "
                    "at that resolution the reference is a step, which a controller that "
                    "needs its first two derivatives cannot follow (valid: at least "
                    f"{resolution:g} s, or a shorter {what})"
                )


def _transitions(trajectory: Trajectory) -> list[tuple[str, float]]:
    """The (key, duration [s]) of a reference's transitions."""
    if isinstance(trajectory, Shifted):
        return _transitions(trajectory.base)
    if isinstance(trajectory, (Line, SmoothStep)):
        return [("duration", trajectory.duration)]
    if isinstance(trajectory, Circle):
        return [("ramp_time", trajectory.ramp_time)]
    if isinstance(trajectory, Piecewise) and len(trajectory.times) > 1:
        return [("times", float(np.min(np.diff(trajectory.times))))]
    return []


def _frequency(trajectory: Trajectory) -> float:
    if isinstance(trajectory, Shifted):
        return _frequency(trajectory.base)
    if isinstance(trajectory, (Circle, Sinusoid)):
        return abs(trajectory.frequency)
    return 0.0
