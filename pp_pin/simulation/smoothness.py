"""Smoothness of a sampled run: a command that rings, a torque rate, joint accelerations and jerks.

A real arm accepts a torque command that is smooth as well as bounded. Four checks, on the
samples of a sampled run from `CHECKS_FROM` on (the first periods are the controller's
start, when the command steps from the drives' hold to its first value):

**Ringing.** The command u_j of joint j *reverses* at sample k when its step
d_k = u_k − u_{k−1} exceeds `REVERSAL_STEP` of the joint's effort limit (1 % of what the
drive delivers) in the direction opposite to the last step that exceeded it: it changes
direction by steps of more than 1 %. Smaller steps count neither way, so a smooth command,
whose steps are |u̇| T_s, never reverses (a 5 N m sine at 1.5 Hz moves at most 0.05 N m
per millisecond); an oscillation of f Hz whose fast steps pass the floor reverses twice
per period, on 2 f / f_s of the samples at the sampling rate f_s, whatever its shape (a
sine, a square wave, an alternation at f_s / 2: every sample); noise reverses on up to
2/3 of the samples once its steps pass the floor, and rarely while they stay under it.
The *reversal share* is the share of reversing samples in a sliding window of
`RINGING_WINDOW`; a command rings when its share exceeds `RINGING_SHARE`: an oscillation
above f_s / 20 (50 Hz at 1 kHz, 25 Hz at 500 Hz) held for a whole window, or chatter over
a tenth of it. The window makes a transient burst (a force step that rings for 0.1 s)
count as much as a sustained limit cycle.

**Torque rate.** max_k |d_k| / T_s per joint against the drive profile's rate limit. It
fails the run only when the profile's ``rate_action`` is ``stop`` (a reflex); with
``clip`` the drive has limited the command already (`pp_pin.actuators`), and the share of
clipped samples is reported.

**Acceleration, jerk.** The joints' motion at the samples: θ̈_k = (θ̇_k − θ̇_{k−1}) / T_s,
the mean acceleration over a period, and its change per period, against the profile's
limits where it states them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..actuators import DriveLimits

REVERSAL_STEP = 0.01
"""A step counts for a reversal above this share of the joint's effort limit."""
RINGING_WINDOW = 0.1
"""[s] The sliding window of the reversal share."""
RINGING_SHARE = 0.1
"""The reversal share above which a command rings."""
CHECKS_FROM = 3
"""The checks start at this sample (and at the scenario's start-up window)."""

STATUSES = {
    "ringing": "the command oscillated from sample to sample (a limit cycle or chatter)",
    "torque_rate_exceeded": "the command changed faster than the drive accepts",
    "acceleration_limit_exceeded": "a joint accelerated faster than its drive profile allows",
    "jerk_limit_exceeded": "a joint's acceleration changed faster than its drive profile allows",
}


class SmoothnessFailure(NamedTuple):
    """The first time one smoothness check failed.

    Attributes:
        status: A key of `STATUSES`.
        t: Time [s].
        joint: The joint's name.
        figure: What was measured then (a share, [N m/s], [rad/s^2] or [rad/s^3]).
        threshold: Its threshold, in the same unit.
    """

    status: str
    t: float
    joint: str
    figure: float
    threshold: float

    def describe(self) -> str:
        """One line for humans: the joint, the figure, its threshold and the time."""
        what, unit = _FIGURES[self.status]
        if self.status == "ringing":
            return (
                f"joint {self.joint!r} command rings: it reverses on {self.figure:.0%} of the "
                f"samples of the {RINGING_WINDOW:g} s up to t = {self.t:.6g} s (threshold "
                f"{self.threshold:.0%})"
            )
        return (
            f"joint {self.joint!r} {what} {self.figure:.6g} {unit} above its limit "
            f"{self.threshold:.6g} {unit} at t = {self.t:.6g} s"
        )


_FIGURES = {
    "ringing": ("reversal share", ""),
    "torque_rate_exceeded": ("torque rate", "N m/s"),
    "acceleration_limit_exceeded": ("acceleration", "rad/s^2"),
    "jerk_limit_exceeded": ("jerk", "rad/s^3"),
}


def reversals(command: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Per sample and joint: the command changes direction there by more than ``floor``.

    Row k is True when the step into sample k, d_k = u_k − u_{k−1}, exceeds ``floor`` and
    has the opposite sign of the last step before it that exceeded ``floor`` (smaller steps
    between them, a plateau or the slow turn of an extremum, do not count either way).

    Args:
        command: One row per sample [N m].
        floor: Per joint, the step [N m] a move must exceed to count.
    """
    steps = np.diff(command, axis=0)
    flags = np.zeros(command.shape, dtype=bool)
    for j in range(steps.shape[1]):
        moves = np.flatnonzero(np.abs(steps[:, j]) > floor[j])
        signs = np.sign(steps[moves, j])
        flags[moves[1:][signs[1:] != signs[:-1]] + 1, j] = True
    return flags


def window_share(flags: np.ndarray, width: int) -> np.ndarray:
    """The share of flagged rows in each window of ``width`` rows ending at a row.

    Rows before the first full window get the share of a full window (their count over
    ``width``), so a burst at the start counts as it would later.
    """
    counts = np.cumsum(flags, axis=0, dtype=float)
    counts[width:] -= counts[:-width]
    return counts / width


def _first_over(
    figure: np.ndarray, limit: np.ndarray, times: np.ndarray, names, status, tolerance=1.0
):
    """The first (time-ordered) row where a joint's figure exceeds ``tolerance`` × its limit."""
    over = figure > limit * tolerance
    if not over.any():
        return None
    rows, joints = np.nonzero(over)
    first = np.argmin(rows)
    k, j = rows[first], joints[first]
    return SmoothnessFailure(
        status, float(times[k]), names[j], float(figure[k, j]), float(limit[j])
    )


def assess(
    times: np.ndarray,
    command: np.ndarray,
    dq: np.ndarray,
    names: Sequence[str],
    limits: DriveLimits,
    checked_from: float = 0.0,
    delivered: np.ndarray | None = None,
) -> tuple[dict, list[SmoothnessFailure]]:
    """The smoothness figures of a sampled run and the first failure of each check.

    Args:
        times: Sample times [s], uniformly spaced by T_s.
        command: The controller's command at the samples [N m] (rows with a NaN, a sample
            the controller skipped or could not compute, end what is checked).
        dq: The joints' true velocities at the samples [rad/s].
        names: The joints' names.
        limits: What the drives enforce (`pp_pin.actuators.Actuators.limits`): effort (inf:
            the reversal step scales with the command's own peak), torque rate and its
            action, acceleration and jerk.
        checked_from: The start-up window [s]: nothing is checked before it.
        delivered: The command as the drives delivered it [N m] (after a clipping rate
            limit), for its peak rate; None: the command's.

    Returns:
        The figures for ``metrics.json`` (per joint: the worst reversal share and when, the
        share over the whole checked run, the peak rate [N m/s] of the command and of what
        the drives delivered, the drive's limit, acceleration [rad/s^2] and jerk
        [rad/s^3]), and the failures.
    """
    finite = np.isfinite(command).all(axis=1) & np.isfinite(dq).all(axis=1)
    n = int(np.argmin(finite)) if not finite.all() else len(times)
    times, command, dq = times[:n], command[:n], dq[:n]
    nv = command.shape[1] if command.ndim == 2 else 0
    if n < CHECKS_FROM + 2 or nv == 0:
        return {"checked": False}, []
    period = float(times[1] - times[0])
    start = max(CHECKS_FROM, int(np.searchsorted(times, checked_from)))
    if start >= n:  # the start-up window covers the run
        return {"checked": False}, []
    checked = times[start:]
    peak = np.abs(command[start:]).max(axis=0)
    scale = np.where(np.isfinite(limits.effort), limits.effort, peak)
    floor = REVERSAL_STEP * scale
    width = max(int(round(RINGING_WINDOW / period)), 1)
    flags = reversals(command, floor)[start:]  # row i: sample start + i
    share = window_share(flags, width)
    rate = np.abs(np.diff(command, axis=0))[start - 1 :] / period
    acceleration = np.diff(dq, axis=0) / period
    jerk = np.abs(np.diff(acceleration, axis=0))[start - 2 :] / period
    acceleration = np.abs(acceleration)[start - 1 :]
    worst = share.argmax(axis=0)
    figures = {
        "checked": True,
        "joints": list(names),
        "checked_from": float(checked[0]),
        "reversal_step": floor.tolist(),
        "ringing_window": RINGING_WINDOW,
        "ringing_share": RINGING_SHARE,
        "max_reversal_share": share.max(axis=0).tolist(),
        "max_reversal_share_t": checked[worst].tolist(),
        "reversal_share": flags.mean(axis=0).tolist(),
        "peak_rate": rate.max(axis=0).tolist(),
        "torque_rate_limit": limits.torque_rate.tolist(),
        "peak_delivered_rate": (
            rate
            if delivered is None
            else np.abs(np.diff(delivered[:n], axis=0))[start - 1 :] / period
        )
        .max(axis=0)
        .tolist(),
        "peak_rate_t": checked[rate.argmax(axis=0)].tolist(),
        "peak_acceleration": acceleration.max(axis=0).tolist(),
        "peak_jerk": jerk.max(axis=0).tolist(),
    }
    failures = [
        _first_over(share, np.full(nv, RINGING_SHARE), checked, names, "ringing"),
        _first_over(
            acceleration, limits.acceleration, checked, names, "acceleration_limit_exceeded"
        ),
        _first_over(jerk, limits.jerk, checked, names, "jerk_limit_exceeded"),
    ]
    if limits.rate_action == "stop":
        # a command the drive clipped to the limit meets it to rounding
        rate_limited = "torque_rate_exceeded"
        failures.append(
            _first_over(rate, limits.torque_rate, checked, names, rate_limited, 1 + 1e-9)
        )
    return figures, [f for f in failures if f is not None]
