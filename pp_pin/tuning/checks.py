"""The screen's checks, one function each, in the order `run_checks` runs them.

Each takes the prepared `Screen` and a candidate and returns why the candidate fails
("" when it passes); `run_checks` returns the first failure as a `ScreenResult`. The
module docstring of `pp_pin.tuning.screen` says what each check means.
"""

from __future__ import annotations

import math

import numpy as np

from ..control import PrescribedPerformanceController
from ..exceptions import InadmissibleStateError, InfeasibleSpecificationError
from ..simulation import smoothness
from .candidate import Candidate
from .linear_loop import (
    FeedbackJacobians,
    feedback_jacobians,
    gain_margin,
    loop_model,
    noise_covariance,
    spectral_radius,
    steady_state,
)
from .noise_floor import filtered_std
from .sampling_bound import SamplingBound, sampling_bound
from .screen import (
    EFFORT_SHARE,
    GROWTH_RATE,
    REQUIRED_GAIN_MARGIN,
    Screen,
    ScreenResult,
)


def range_check(screen: Screen, candidate: Candidate) -> str:
    """Every ρ∞ in (0, ρ0)."""
    for kind, choice in candidate.envelopes:
        rho0 = screen.rho0(kind)
        if not 0 < choice.rho_inf < rho0:
            return f"{kind} rho_inf {choice.rho_inf:.3g} is not in (0, rho0 = {rho0:.3g})"
    return ""


def kinematics_check(screen: Screen, candidate: Candidate) -> str:
    """The task's joint path inside the joints' limits and away from singularities."""
    return screen.path_problem


def noise_floor_check(screen: Screen, candidate: Candidate) -> str:
    """Every ρ∞ above the noise floor the sensors set."""
    rho = screen.rho_inf(candidate)
    low = np.flatnonzero(rho < screen.floor.rho_inf)
    if not low.size:
        return ""
    i = low[0]
    return (
        f"rho_{screen.names[i]} inf {rho[i]:.3g} < {screen.floor.rho_inf[i]:.3g}: the "
        f"sensors' error bound {screen.floor.bound[i]:.3g} must fit in the "
        f"{1 - screen.target:.0%} of the envelope the margin target leaves"
    )


def start_check(screen: Screen, candidate: Candidate) -> str:
    """e(0) strictly inside the envelopes, and the contact guarantee (cases A/B)."""
    return screen.start_problem(candidate)


PRELIMINARY = (
    ("range", range_check),
    ("kinematics", kinematics_check),
    ("noise floor", noise_floor_check),
    ("start", start_check),
)
"""The checks before the controller is linearised: (the failure's kind, the check)."""


def linearised(
    screen: Screen, candidate: Candidate, controller: PrescribedPerformanceController
) -> FeedbackJacobians | str:
    """The controller's feedback Jacobians on the reference velocity, its start torque in them.

    On the reference velocity (s_q = 0): the loop's local behaviour, not the start-up
    transient of an arm at rest whose q̇_r(0) is not. A string: why it cannot start.
    """

    def law(q, dq, f):
        return controller.torque(0.0, q, dq, f)

    step = 1e-4 * min(candidate.envelope("force").rho_inf, 1.0)
    try:
        on_reference = controller.signals(0.0, screen.q0, screen.dq0, screen.f0).dq_r
        jacobians = feedback_jacobians(law, screen.q0, on_reference, screen.f0, step)
        start = law(screen.q0, screen.dq0, screen.f0)
    except InadmissibleStateError as exc:
        return f"cannot start: e(0) lies on an envelope's bound ({exc})"
    return jacobians._replace(torque=start)


def run_checks(screen: Screen, candidate: Candidate) -> ScreenResult:
    """Every check in order; the first that fails is the result's kind and reason."""
    for kind, check in PRELIMINARY:
        reason = check(screen, candidate)
        if reason:
            return ScreenResult(candidate, kind, reason)
    controllers = {}
    # the loop as the envelopes end, linearised at q0, only if e(0) fits inside them
    settles = bool(np.all(np.abs(screen.e0) < screen.target * screen.rho_inf(candidate)))
    for settled in (False, True) if settles else (False,):
        try:
            controllers[settled] = screen.controller(candidate, settled)
        except InfeasibleSpecificationError as exc:
            return ScreenResult(candidate, "start", f"cannot start: {exc}")
    loops = []
    for settled, controller in controllers.items():
        jacobians = linearised(screen, candidate, controller)
        if isinstance(jacobians, str):
            return ScreenResult(candidate, "start", jacobians)
        for kind, check in TORQUE_CHECKS:
            reason = check(screen, candidate, jacobians, settled)
            if reason:
                return ScreenResult(candidate, kind, reason)
        loops.append(jacobians)
    if not screen.twin:
        return ScreenResult(candidate, "", "")
    # the velocity gain on the path, D + r I (r: the robustifying gain of (28)): at q0 as
    # the envelopes start (its bracket holds ρ_f(0)) and as they end; a task that starts
    # off its path has a start-up r that says nothing about the path: then D alone
    if settles:
        velocity_gain = np.maximum.reduce([c.velocity_gain() for c in controllers.values()])
    else:
        velocity_gain = candidate.gains().velocity_gain(screen.q0.size, 0.0)
    return loop_check(screen, candidate, loops[0], loops[-1], velocity_gain)


def torque_noise(screen: Screen, jacobians: FeedbackJacobians) -> np.ndarray:
    """The standard deviation of the torque the sensors' noise makes [N m], per joint."""
    force_std = filtered_std(screen.sensors, screen.period)
    stds = screen.stds
    nv = screen.q0.size
    return np.sqrt(
        (jacobians.K_q**2) @ (stds[:nv] ** 2)
        + (jacobians.K_dq**2) @ (stds[nv : 2 * nv] ** 2)
        + (jacobians.K_f * force_std) ** 2
    )


def torque_limit_check(
    screen: Screen, candidate: Candidate, jacobians: FeedbackJacobians, settled: bool
) -> str:
    """The torque the candidate plans, plus k σ of its noise, inside the drives' share."""
    noise = torque_noise(screen, jacobians)
    when = "as the envelopes end" if settled else "at the start"
    if screen.twin:
        planned = np.maximum(np.abs(jacobians.torque + screen.drive_torque), screen.holding_peak)
    else:
        planned = np.abs(jacobians.torque)
    need = planned + screen.k * noise
    share = EFFORT_SHARE[screen.mode]
    over = np.flatnonzero(need > share * screen.effort)
    if not over.size:
        return ""
    j = over[0]
    return (
        f"joint {screen.setup.robot.joint_names[j]!r} {when}: {planned[j]:.3g} N m "
        f"+ noise {screen.k:.1f} x {noise[j]:.3g} N m > {share:.0%} of its limit "
        f"{screen.effort[j]:.3g} N m"
    )


def rate_limit_check(
    screen: Screen, candidate: Candidate, jacobians: FeedbackJacobians, settled: bool
) -> str:
    """The torque noise's jump from one sample to the next inside the drives' rate limit."""
    jump = math.sqrt(2.0) * screen.k * torque_noise(screen, jacobians)
    over = np.flatnonzero(jump > screen.rate_step)
    if not over.size:
        return ""
    j = over[0]
    when = "as the envelopes end" if settled else "at the start"
    return (
        f"joint {screen.setup.robot.joint_names[j]!r} {when}: the torque noise moves "
        f"{jump[j]:.3g} N m per sample > the rate limit's {screen.rate_step[j]:.3g} N m"
    )


CHATTER_SIGMAS = 2.0
"""The noise's step from one sample to the next, in standard deviations, that must stay
under the reversal step of the ringing measure (`pp_pin.simulation.smoothness`): white
noise then reverses on at most about 6 % of the samples, under the 10 % that rings."""


def chatter_check(
    screen: Screen, candidate: Candidate, jacobians: FeedbackJacobians, settled: bool
) -> str:
    """The torque noise's step from sample to sample under the ringing measure's step.

    The sensors' noise through the controller's gains moves the command by √2 σ_u per
    sample (white noise); where `CHATTER_SIGMAS` of it exceed `smoothness.REVERSAL_STEP` of
    the effort limit, the command chatters (status ``ringing``) whatever the envelopes.
    """
    step = CHATTER_SIGMAS * math.sqrt(2.0) * torque_noise(screen, jacobians)
    floor = smoothness.REVERSAL_STEP * screen.effort
    over = np.flatnonzero(step > floor)
    if not over.size:
        return ""
    j = over[0]
    when = "as the envelopes end" if settled else "at the start"
    return (
        f"joint {screen.setup.robot.joint_names[j]!r} {when}: the sensors' noise moves the "
        f"command {step[j]:.3g} N m per sample ({CHATTER_SIGMAS:g} sigma) > "
        f"{smoothness.REVERSAL_STEP:.0%} of its limit {screen.effort[j]:.3g} N m: it would "
        "chatter"
    )


TORQUE_CHECKS = (
    ("torque limit", torque_limit_check),
    ("rate limit", rate_limit_check),
    ("chatter", chatter_check),
)
"""The checks of each linearised controller: (the failure's kind, the check)."""


def loop_check(
    screen: Screen,
    candidate: Candidate,
    start: FeedbackJacobians,
    settled: FeedbackJacobians,
    velocity_gain: np.ndarray,
) -> ScreenResult:
    """The linearised sampled loop at the start and settled; the predicted ρ∞ (twin).

    ``velocity_gain``: D + r I, the velocity feedback along the path (r: the
    robustifying gain at q0, the larger of start and settled; 0 when e(0) does not fit
    the settled envelopes).
    """
    radius, margin = 0.0, math.inf
    tolerance = math.exp(GROWTH_RATE * screen.period)
    models = {}
    for name, jacobians in (("start", start), ("settled", settled)):
        model = loop_model(
            screen.plant,
            jacobians,
            screen.drive_jacobians,
            screen.period,
            screen.sensors,
            screen.hold,
        )
        models[name] = model
        r = spectral_radius(model.plant + model.feedback)
        g = gain_margin(model, stable=tolerance)
        radius, margin = max(radius, r), min(margin, g)
    loop_gain, worst = screen.path_loop_gain(velocity_gain, where=True)
    path_margin, where = screen.path_margin(-velocity_gain)
    numbers = dict(
        loop_gain=loop_gain, spectral_radius=radius, gain_margin=min(margin, path_margin)
    )
    if path_margin < REQUIRED_GAIN_MARGIN:
        return ScreenResult(
            candidate,
            "loop gain",
            f"the sampled velocity loop along the path has a gain margin of "
            f"{path_margin:.3g} < {REQUIRED_GAIN_MARGIN:g} (at t = {where:.3g} s; "
            f"T_s lambda_max(M^-1 K) up to {loop_gain:.3g} at t = {worst:.3g} s)",
            **numbers,
        )
    if radius > tolerance:
        return ScreenResult(
            candidate,
            "loop gain",
            f"linearised sampled loop unstable: max |z| {radius:.6g} > {tolerance:.6g} (a "
            f"mode growing faster than {GROWTH_RATE:g} 1/s); T_s lambda_max(M^-1 K) = "
            f"{loop_gain:.3g}",
            **numbers,
        )
    if margin < REQUIRED_GAIN_MARGIN:
        return ScreenResult(
            candidate,
            "loop gain",
            f"linearised sampled loop stable (max |z| {radius:.6g}) with a gain margin of "
            f"{margin:.3g} < {REQUIRED_GAIN_MARGIN:g}; T_s lambda_max(M^-1 K) = "
            f"{loop_gain:.3g}",
            **numbers,
        )
    predicted = predicted_rho_inf(screen, candidate, models["settled"], settled)
    bound = sampling_bound_of(screen, candidate, settled)
    return ScreenResult(candidate, "", "", predicted=predicted, bound=bound, **numbers)


def predicted_rho_inf(
    screen: Screen, candidate: Candidate, model, settled: FeedbackJacobians
) -> tuple:
    """The ρ∞ each error needs by the linearised loop.

    The offset the unknown residual leaves plus k σ of the noise, over λ, and never
    below the noise floor.
    """
    nv = screen.q0.size
    drift = screen.plant.drift.copy()
    drift[nv:] = np.linalg.solve(
        screen.plant.mass, settled.torque + screen.drive_torque - screen.holding
    )
    offset = steady_state(model, drift, screen.integral)[:nv]
    errors = screen.rows[:-1] @ offset
    force = screen.plant.force_row[:nv] @ offset
    covariance = noise_covariance(model, screen.stds, screen.samples)[: 2 * nv, : 2 * nv]
    rows = np.zeros((len(screen.names), 2 * nv))
    rows[:-1, :nv] = screen.rows[:-1]
    rows[-1] = screen.plant.force_row
    spread = np.sqrt(np.maximum(np.diag(rows @ covariance @ rows.T), 0.0))
    need = (np.abs(np.append(errors, force)) + screen.k * spread) / screen.target
    return tuple(np.maximum(need, screen.floor.rho_inf).tolist())


def sampling_bound_of(
    screen: Screen, candidate: Candidate, settled: FeedbackJacobians
) -> SamplingBound:
    """The sampling-period bound (`sampling_bound`) at the candidate's settled loop.

    Its static residual: the torque that holds the arm still (the unknown payload's
    weight, the contact force) less the drives' compensation and the controller's own
    command there; its drift: the largest reference acceleration
    θ̈_r = A⁺ (Eᵀ p̈_d, 0, f̈_d/∂f) over the horizon.
    """
    rates = np.full(len(screen.names), candidate.alpha)
    rates[-1] = candidate.beta
    return sampling_bound(
        screen.plant.mass,
        -settled.K_dq,
        screen.rows,
        rates,
        screen.rho_inf(candidate),
        screen.holding - screen.drive_torque - settled.torque,
        screen.reference_acceleration,
        screen.target,
        screen.stiffness,
    )
