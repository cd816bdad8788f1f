"""What a compiled run recorded, turned into a `SimulationResult`: arrays, metrics, verdict."""

from __future__ import annotations

import logging

import numpy as np

from .._compiled import native
from .monitor import EnvelopeMonitor, Violation
from .result import SimulationResult
from .verdict import decide

logger = logging.getLogger(__name__)

TORQUE_SETTLING_TIME = 0.05  # [s] peak torques are also reported after this time
STEADY_STATE_WINDOW = 1.0  # [s] the run's last part the steady-state errors are taken over
# the recorded arrays with one column per joint, coordinate or error (the others are scalars)
_VECTORS = {"q", "dq", "u", "u_raw", "u_command", "u_drive", "p", "p_d", "e", "rho", "xi"}
_VECTORS |= {"lower", "upper", "q_measured", "dq_measured", "step_q", "step_dq", "step_xi"}


def peaks(times: np.ndarray, torque: np.ndarray) -> dict:
    """Per-joint peak |τ| [N m] over the run and after `TORQUE_SETTLING_TIME` (None: none)."""

    def peak(rows: np.ndarray):
        rows = rows[np.isfinite(rows).all(axis=1)]
        return np.abs(rows).max(axis=0).tolist() if rows.size else None

    late = times >= TORQUE_SETTLING_TIME
    return {"all": peak(torque), f"after_{TORQUE_SETTLING_TIME:g}s": peak(torque[late])}


class RunRecord:
    """What a compiled continuous-time run recorded, turned into a `SimulationResult`.

    Args:
        sim: The simulator that ran.
        monitor: Its envelope monitor, or None.
        out: What `pp_pin._native.simulate_continuous` (or ``simulate_sampled``) returned.
        message: The message of how the run ended (default: the compiled loop's).
    """

    COMMAND = "u_raw"  # the name of the controller's output on the output grid

    def __init__(
        self,
        sim,
        monitor: EnvelopeMonitor | None,
        out: native.RunResult,
        message: str | None = None,
    ):
        self.sim, self.monitor, self.out = sim, monitor, out
        self.summary = out.summary
        self.message = self.summary.message if message is None else message
        self.warnings = [
            {"t": w.t, "kind": w.kind, w.field: w.value, "limit": w.limit} for w in out.warnings
        ]
        limit = getattr(sim.options, "max_retries", 0)
        for number, t in enumerate(self.summary.retries, start=1):
            self.warnings.append(
                {"t": t, "kind": "step_size_retry", "retry": number, "limit": limit}
            )
            logger.warning(
                "step size underflow at t = %.6g s: Radau restarted from there (retry %d of %d)",
                t,
                number,
                limit,
            )
        self.warnings.sort(key=lambda w: w["t"])
        self.min_force = out.min_force
        self.contact_lost_at = out.contact_lost_at
        self.violation = Violation.of(out.first_violation)
        for warning in out.warnings:
            if warning.kind == "ill_conditioned":
                logger.warning(
                    "task Jacobian ill-conditioned at t = %.6g s: condition number %.3g > %.3g",
                    warning.t,
                    warning.value,
                    warning.limit,
                )

    def ended(self) -> tuple[str, str] | None:
        """(status, message) of what ended the run before its horizon, or None."""
        summary = self.summary
        if summary.stopped_at is not None:
            crossing = self.sim.limits.crossings[summary.stopped_at]
            return crossing.status, crossing.describe()
        return None if summary.status == "finished" else (summary.status, self.message)

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded arrays: one row per output sample (or accepted step)."""
        arrays = {}
        for name in self.out.series_names:
            rows = self.out.series(name)
            arrays[name] = rows if name in _VECTORS and rows.shape[1] else rows.reshape(-1)
        return arrays

    def result(self) -> SimulationResult:
        """The arrays and metrics of the run, its verdict decided (`verdict.decide`)."""
        arrays = self.arrays()
        arrays.update(self.torques(arrays))
        crossings = list(self.sim.limits.crossings.values())
        figures, rough = self.smoothness(arrays)
        status, message = decide(
            self.ended(), self.violation, self.contact_lost_at, crossings, rough
        )
        summary = self.summary
        metrics = self.metrics(arrays, status, message, summary.t_end, summary.wall_time)
        if figures:
            metrics["smoothness"] = figures
        result = SimulationResult(arrays, metrics)
        result.scenario = self.sim.scenario_data
        return result

    def smoothness(self, arrays: dict) -> tuple[dict, list]:
        """The smoothness figures and failures (`smoothness.assess`): a sampled run's only."""
        return {}, []

    def _grid_torque(self, t: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Inverse dynamics of the recorded motion, q̈ from differentiating q̇ over ``t``."""
        if t.size < 2:  # no derivative from a single sample: undefined, one row per time
            return np.full((t.size, self.sim.dynamics.robot.nv), np.nan)
        ddq = np.gradient(dq, t, axis=0, edge_order=2 if t.size > 2 else 1)
        return self.sim.dynamics.inverse_dynamics(q, dq, ddq)

    def torques(self, arrays: dict) -> dict:
        """``u`` (motor torque) and ``u_command`` on the grid, ``consistent_*`` at the steps."""
        motor = self._grid_torque(arrays["t"], arrays["q"], arrays["dq"])
        out = self.out
        return {
            "u": motor,
            "u_command": motor - arrays["u_drive"],
            "consistent_t": out.torque_t,
            "consistent_u": out.torque_u,
            "consistent_drive": out.torque_drive,
        }

    def requested_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] and the torque [N m] the effort verdict checks: the motor torque here."""
        return arrays["consistent_t"], arrays["consistent_u"]

    def command_torque(self, arrays: dict) -> tuple[np.ndarray, np.ndarray]:
        """Times [s] and the controller's command [N m]: motor torque − compensation here."""
        return arrays["consistent_t"], arrays["consistent_u"] - arrays["consistent_drive"]

    def solver(self) -> dict:
        """The solver's settings and, in continuous time, when it was restarted [s]."""
        description = self.sim.solver_description()
        if "max_retries" in description:
            description["retries"] = list(self.summary.retries)
        return description

    def metrics(self, arrays: dict, status: str, message: str, t_end: float, wall: float) -> dict:
        """The metrics of a run from its arrays."""
        sim, monitor = self.sim, self.monitor
        t = arrays["t"]
        steps_t = arrays["consistent_t"]
        motor, drive = arrays["consistent_u"], arrays["consistent_drive"]
        limits = sim.limits
        metrics = {
            "status": status,
            "message": message,
            "t_end": float(t_end),
            "horizon": sim.options.horizon,
            "inside_envelope": None,
            "first_violation": None,
            "errors": [],
            "min_normal_force": None if sim.dynamics.contact is None else float(self.min_force),
            "contact_lost": self.contact_lost_at is not None,
            "contact_lost_at": self.contact_lost_at,
            "peak_torque": peaks(steps_t, motor),
            "peak_command": peaks(*self.command_torque(arrays)),
            "peak_drive": peaks(steps_t, drive),
            "effort_limit": limits.effort.tolist(),
            "over_effort_limit": limits.over_effort(*self.requested_torque(arrays)),
            "limit_policy": sim.options.limits,
            **limits.metrics(),
            "drive_profile": sim.drives.profile.name,
            "gravity_compensation": sim.actuators.gravity_compensation,
            "friction_compensation": sim.actuators.friction_compensation,
            "steady_state_error": None,
            "wall_time_s": wall,
            "n_rhs": sim.n_rhs,
            "n_steps": len(arrays["step_t"]) - 1,
            "n_rhs_rejected": sim.n_rejected,
            "n_samples_outside_domain": int(np.isnan(arrays[self.COMMAND]).any(axis=1).sum()),
            "max_condition_number": float(np.nanmax(arrays["condition_number"]))
            if np.isfinite(arrays.get("condition_number", [np.nan])).any()
            else None,
            "warnings": self.warnings,
            "solver": self.solver(),
        }
        if "u_raw" in arrays:
            metrics["peak_torque_raw"] = peaks(t, arrays["u_raw"])
        if monitor is not None:
            names = list(monitor.envelopes.names)
            final = t >= t[-1] - STEADY_STATE_WINDOW
            violation, out = self.violation, self.out
            metrics.update(
                errors=names,
                inside_envelope=violation is None,
                first_violation=None if violation is None else violation._asdict(),
                xi_max=dict(zip(names, out.max_xi.tolist())),
                xi_min=dict(zip(names, out.min_xi.tolist())),
                min_margin=dict(zip(names, out.min_margin.tolist())),
                steady_state_error=dict(zip(names, np.abs(arrays["e"][final]).max(0).tolist())),
                steady_state_window=[float(t[final][0]), float(t[-1])],
            )
        return metrics
