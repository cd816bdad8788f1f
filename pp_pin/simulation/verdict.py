"""The verdict of a run: its status, its message, its warning and its exit code, decided here.

A run is ``finished`` only when it reached its horizon, every envelope held, contact was
kept, the joints stayed inside their position and velocity limits and the drives could
deliver the torque (outside the scenario's start-up window), and, in a sampled run, the
command was smooth and inside the drive profile's rate, acceleration and jerk limits
(`smoothness`): what a real arm would have run without a reflex stopping it. Both
simulators, the CLI (exit code), sweeps (``holds``), ``pp-pin compare`` and the envelope
advisor take the verdict from here.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .._compiled import CompiledObject, native
from . import smoothness

logger = logging.getLogger(__name__)

STATUSES = {
    "finished": "reached the horizon and every check held",
    "envelope_violated": "a normalised error ξ left its envelope",
    "contact_lost": "the normal force reached 0",
    "effort_exceeded": "a joint needed more torque than its drive delivers",
    "joint_limit_exceeded": "a joint left its position limits",
    "velocity_limit_exceeded": "a joint moved faster than its velocity limit",
    "diverged": "the state ran away (a joint speed above max_speed, the tip through the "
    "surface, a non-finite torque)",
    "step_size_underflow": "the continuous-time integrator's step became too small",
    "solver_failed": "the continuous-time integrator failed",
    "sensor_dropout": "a force sample was missing under dropout_policy = stop",
    "singular_jacobian": "the sampled controller met a singular task Jacobian",
    **smoothness.STATUSES,
    "no_surface": "a robot's approach reached its end without the contact force (pp-pin deploy)",
    "robot_error": "the robot stopped the motion: a reflex or a control error (pp-pin deploy)",
    "communication_lost": "the connection to the robot was lost (pp-pin deploy)",
    "stopped": "a signal (Ctrl-C, SIGTERM, SIGHUP) stopped a robot's run (pp-pin deploy)",
}
"""Every status a run can end with, and what it means."""

LIMIT_POLICIES = ("stop", "report")
"""``stop``: a run ends at the first limit crossing; ``report``: it goes on and says so."""

_KINDS = {
    "position": ("position", "rad"),
    "velocity": ("speed", "rad/s"),
    "effort": ("torque", "N m"),
}
"""Kind -> what is measured and its unit, for the message (the status: `native.limit_status`)."""


class LimitCrossing(NamedTuple):
    """The first time a joint crossed one of its limits.

    Attributes:
        kind: ``"position"``, ``"velocity"`` or ``"effort"``.
        t: Time [s].
        joint: The joint's name.
        value: The joint's position [rad or m], speed [rad/s or m/s] or torque [N m] then.
        limit: The limit it crossed (the lower or upper position limit; the positive speed
            or torque limit).
    """

    kind: str
    t: float
    joint: str
    value: float
    limit: float

    @property
    def status(self) -> str:
        """The run's status when this is its failure."""
        return native.limit_status(self.kind)

    def describe(self) -> str:
        """One line for humans."""
        what, unit = _KINDS[self.kind]
        if self.kind == "position":
            side = "below its lower" if self.value < self.limit else "above its upper"
            return (
                f"joint {self.joint!r} {what} {self.value:.6g} {unit} {side} limit "
                f"{self.limit:.6g} {unit} at t = {self.t:.6g} s"
            )
        return (
            f"joint {self.joint!r} {what} |{self.value:.6g}| {unit} above its limit "
            f"{self.limit:.6g} {unit} at t = {self.t:.6g} s"
        )


class JointLimits(CompiledObject):
    """A run's joint limits and the first crossing of each kind.

    The checks are compiled (`native`, which the compiled loops call at every step).

    Args:
        names: The joints' names, in the order of θ.
        lower: Lower position limits [rad or m] (−inf: none, a continuous joint).
        upper: Upper position limits [rad or m] (inf: none).
        velocity: Speed limits [rad/s or m/s]; a value <= 0 (a URDF that gives none) or
            inf is no limit.
        effort: Torque limits [N m] of the motor torque (inf: none).
        startup_window: The torque is not checked before this time [s].
    """

    def __init__(
        self,
        names: Sequence[str],
        lower: np.ndarray,
        upper: np.ndarray,
        velocity: np.ndarray,
        effort: np.ndarray,
        startup_window: float = 0.0,
    ):
        self.names = tuple(names)
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        velocity = np.asarray(velocity, float)
        self.velocity = np.where(velocity > 0, velocity, np.inf)
        self.effort = np.asarray(effort, float)
        self.startup_window = float(startup_window)

    def _compile(self) -> native.JointLimits:
        """The compiled checks (they hold the first crossings; a copy starts without)."""
        return native.JointLimits(
            self.lower, self.upper, self.velocity, self.effort, self.startup_window
        )

    @property
    def crossings(self) -> dict[str, LimitCrossing]:
        """Kind → the first crossing of that kind, in the order they were found."""
        return {c.kind: c for c in map(self._crossing, self.native.crossings)}

    def clear(self) -> None:
        """Forget the crossings (a new run)."""
        self.native.clear()

    def check_state(self, t: float, q: np.ndarray, dq: np.ndarray) -> LimitCrossing | None:
        """Check positions [rad] and speeds [rad/s]; a new first crossing, or None."""
        q, dq = np.asarray(q, float), np.asarray(dq, float)
        return self._crossing(self.native.check_state(float(t), q, dq))

    def check_torque(self, t: float, u: np.ndarray) -> LimitCrossing | None:
        """Check a motor torque [N m] after the start-up window; a new first crossing."""
        return self._crossing(self.native.check_torque(float(t), np.asarray(u, float)))

    def over_effort(self, times: np.ndarray, torque: np.ndarray) -> list[bool] | None:
        """Per joint: |τ| [N m] exceeded the effort limit at a time [s] after the start-up window.

        One row of ``torque`` per time; None when no finite row is that late.
        """
        over = self.native.over_effort(np.asarray(times, float), np.asarray(torque, float))
        return None if over is None else list(over)

    def _crossing(self, found: native.LimitCrossing | None) -> LimitCrossing | None:
        if found is None:
            return None
        return LimitCrossing(found.kind, found.t, self.names[found.joint], found.value, found.limit)

    def metrics(self) -> dict:
        """The limits and their crossings (chronological), for ``metrics.json``."""
        crossings = sorted(self.crossings.values(), key=lambda c: c.t)
        return {
            "position_limits": np.column_stack([self.lower, self.upper]).tolist(),
            "velocity_limit": self.velocity.tolist(),
            "startup_window": self.startup_window,
            "limit_crossings": [c._asdict() for c in crossings],
        }


def decide(
    ended: tuple[str, str] | None,
    violation,
    contact_lost_at: float | None,
    crossings: Sequence[LimitCrossing],
    rough: Sequence[smoothness.SmoothnessFailure] = (),
) -> tuple[str, str]:
    """The status and message of a run, and one ``warning`` log line when it did not hold.

    Args:
        ended: (status, message) of what ended the run before its horizon, or None.
        violation: The first envelope violation (`pp_pin.simulation.Violation`), or None.
        contact_lost_at: When the normal force first reached 0 [s], or None.
        crossings: The first crossing of each joint limit.
        rough: The first failure of each smoothness check.

    Returns:
        The status (a key of `STATUSES`) and a message that says when and why; the message
        is empty for a finished run.
    """
    failures = [(c.t, c.status, c.describe()) for c in (*crossings, *rough)]
    if violation is not None:
        failures.append((violation.t, "envelope_violated", violation.describe()))
    if contact_lost_at is not None:
        lost = f"contact lost at t = {contact_lost_at:.6g} s"
        failures.append((contact_lost_at, "contact_lost", lost))
    failures.sort(key=lambda f: f[0])
    if ended is not None:
        status, message = ended
        others = [text for _, _, text in failures if text not in message]
        if others:
            message += "; before that: " + "; ".join(others)
    elif failures:
        status = failures[0][1]
        message = "reached the horizon, but " + "; ".join(text for _, _, text in failures)
    else:
        return "finished", ""
    logger.warning("%s: %s", status, message)
    return status, message


def holds(metrics: dict) -> bool:
    """The run finished with every check held (see `decide`)."""
    return metrics.get("status") == "finished"


EXIT_HELD, EXIT_FAILED = 0, 1


def exit_code(metrics: dict) -> int:
    """``pp-pin run``'s exit code: 0 when the run held, 1 otherwise."""
    return EXIT_HELD if holds(metrics) else EXIT_FAILED
