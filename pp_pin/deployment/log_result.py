"""A deployment's cycles as a pp_pin result: the arrays, metrics and scenario of a run.

The arrays are those of a sampled simulation, one row per control cycle on one time grid:
t = 0 at the contact where the envelopes were bound (the approach at t < 0, the retreat
after the task; t = 0 at the first cycle when no contact was found). The task's signals
(``e``, ``rho``, ``xi``, ``lower``, ``upper``) are NaN outside the task; ``p_d`` is the
measured tip and ``f_d`` the contact force sought during the approach, 0 during the
retreat. ``u`` is the torque sent (zero in a dry run), ``u_command`` the controller's
torque (as in a simulated run), ``u_limited`` the same after the rate limit; ``u_drive`` is
zero: the robot adds its own gravity and friction compensation, which pp_pin does not see
(``tau_J``, the measured joint torques, include them). Also per cycle: ``phase`` (the
index in `PHASES`), ``f_raw`` (the normal force before the filter), ``cycle_time`` (the
loop's compute time from ``readOnce`` to ``writeOnce``) [s], ``period`` (libfranka's) [s],
``rate_limited``.
"""

from __future__ import annotations

import copy

import numpy as np

from ..simulation import SimulationResult
from ..simulation.run_record import STEADY_STATE_WINDOW, peaks
from ..simulation.verdict import decide
from .cycle_log import PHASES
from .session import TASK, Session


def result_of(session: Session, host: str) -> SimulationResult:
    """The result of a session that ran (its verdict decided by `verdict.decide`)."""
    rows = session.log.arrays()
    n = len(rows["robot_t"])
    origin = 0 if session.contact_index is None else session.contact_index
    t = rows["robot_t"] - rows["robot_t"][origin] if n else np.zeros(0)
    task = rows["phase"] == TASK
    arrays = {
        "t": t,
        "q": rows["q"],
        "dq": rows["dq"],
        "u": rows["u"],
        "u_command": rows["u_command"],
        "u_limited": rows["u_limited"],
        "u_drive": np.zeros_like(rows["u"]),
        "p": rows["p"],
        "f": rows["f"],
        "f_raw": rows["f_raw"],
        "penetration": np.full(n, np.nan),
        "phase": rows["phase"],
        "cycle_time": rows["cycle_time"],
        "period": rows["period"],
        "rate_limited": rows["rate_limited"],
    }
    p_d = rows["p"].copy()
    f_d = np.where(rows["phase"] < TASK, session.contact_spec.plane.initial_force, 0.0)
    e, rho, xi = rows["e"], rows["rho"], rows["xi"]
    lower, upper = np.full_like(e, np.nan), np.full_like(e, np.nan)
    if session.task is not None and task.any():
        p_d[task] = session.task.position.sample(t[task])
        f_d[task] = session.task.force.sample(t[task])[:, 0]
    if session.monitor is not None and task.any():  # the envelopes were bound
        envelopes = session.monitor.envelopes
        lower[task] = envelopes.lower * rho[task]
        upper[task] = envelopes.upper * rho[task]
    arrays.update(p_d=p_d, f_d=f_d, e=e, rho=rho, xi=xi, lower=lower, upper=upper)
    arrays.update(step_t=t, step_q=rows["q"], step_dq=rows["dq"], step_xi=xi, step_f=rows["f"])
    arrays.update(consistent_t=t, consistent_u=rows["u"], consistent_drive=arrays["u_drive"])
    crossings = list(session.limits.crossings.values())
    ended = session.ended if session.ended != ("finished", "") else None
    status, message = decide(ended, session.violation, session.contact_lost_at, crossings)
    metrics = _metrics(session, arrays, task, status, message, host)
    return SimulationResult(arrays, metrics, _scenario_as_run(session, arrays))


def _metrics(
    session: Session, arrays: dict, task: np.ndarray, status: str, message: str, host: str
) -> dict:
    t, scenario, limits = arrays["t"], session.scenario, session.limits
    contact_q = _contact_q(session, arrays)
    names = list(session.setup.task.error_names)  # the arrays have their columns always
    cycle = arrays["cycle_time"]
    phases = {name: int(np.count_nonzero(arrays["phase"] == i)) for i, name in enumerate(PHASES)}
    metrics = {
        "scenario": scenario.name,
        "mode": "robot",
        "robot": host,
        "dry_run": session.options.dry_run,
        "status": status,
        "message": message,
        "t_end": float(t[task][-1]) if task.any() else 0.0,
        "horizon": session.horizon,
        "inside_envelope": False if status == "envelope_violated" else None,
        "first_violation": None,
        "errors": names,
        "min_normal_force": float(np.min(arrays["f"][task])) if task.any() else None,
        "contact_lost": session.contact_lost_at is not None,
        "contact_lost_at": session.contact_lost_at,
        "peak_torque": peaks(t, arrays["u"]),
        "peak_command": peaks(t, arrays["u_command"]),
        "effort_limit": limits.effort.tolist(),
        "limit_policy": scenario.simulation.limits,
        **limits.metrics(),
        "drive_profile": session.setup.simulator.drives.profile.name,
        "gravity_compensation": "drive",
        "steady_state_error": None,
        "n_samples": len(t),
        "cycles_per_phase": phases,
        "n_rate_limited": int(np.nansum(arrays["rate_limited"])),
        "cycle_time_s": {
            "mean": float(np.nanmean(cycle)) if cycle.size else None,
            "p99": float(np.nanpercentile(cycle, 99)) if cycle.size else None,
            "max": float(np.nanmax(cycle)) if cycle.size else None,
        },
        "contact_switch_time_s": session.switch_time,
        "plane_point": None if session.plane is None else session.plane.point.tolist(),
        "plane_normal": session.normal.tolist(),
        "contact_q": None if contact_q is None else contact_q.tolist(),
        "error_recovery": session.recovered,
        "warnings": [],
        "solver": {"method": "robot (libfranka torque control, 1 kHz)"},
    }
    if session.monitor is not None:
        monitor, violation = session.monitor, session.violation
        final = task & (t >= t[task][-1] - STEADY_STATE_WINDOW)
        metrics.update(
            inside_envelope=violation is None and status != "envelope_violated",
            first_violation=None if violation is None else violation._asdict(),
            xi_max=dict(zip(names, monitor.max_xi.tolist())),
            xi_min=dict(zip(names, monitor.min_xi.tolist())),
            min_margin=dict(zip(names, monitor.min_margin.tolist())),
            steady_state_error=dict(zip(names, np.abs(arrays["e"][final]).max(0).tolist())),
            steady_state_window=[float(t[final][0]), float(t[final][-1])],
        )
    return metrics


def _contact_q(session: Session, arrays: dict) -> np.ndarray | None:
    """The joints [rad] where the approach found the surface (None: it did not)."""
    return None if session.contact_index is None else arrays["q"][session.contact_index]


def _scenario_as_run(session: Session, arrays: dict) -> dict | None:
    """The scenario with the plane where the approach found it and q0 at the contact.

    Run in pp_pin's simulator, it is the deployment's simulated twin (`pp_pin.deployment.twin`).
    """
    source = session.scenario.source
    if source is None:
        return None
    data = copy.deepcopy(source)
    if session.plane is not None:
        plane = data["contact"]["plane"]
        plane.pop("initial_force", None)
        plane["point"] = session.plane.point.tolist()
        data["robot"]["q0"] = _contact_q(session, arrays).tolist()
    return data
