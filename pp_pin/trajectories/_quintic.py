"""The quintic (minimum-jerk) time law shared by `Line` and `SmoothStep`."""

from __future__ import annotations

import math

import numpy as np


def minimum_jerk(t: float, start_time: float, duration: float) -> tuple[float, float, float]:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ with τ = (t − start_time) / duration, and ṡ, s̈ in [1/s^k].

    τ is clipped to [0, 1]: s is 0 before the ramp and 1 after it, and since ṡ and s̈
    vanish at both ends the law is C² everywhere.
    """
    tau = (t - start_time) / duration
    if tau <= 0.0:
        return 0.0, 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0, 0.0
    tau2 = tau * tau
    s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = tau2 * (30.0 + tau * (-60.0 + 30.0 * tau)) / duration
    dds = tau * (60.0 + tau * (-180.0 + 120.0 * tau)) / (duration * duration)
    return s, ds, dds


def endpoints(first, second, names: tuple[str, str], owner: str) -> tuple[np.ndarray, np.ndarray]:
    """Two finite endpoints of the same shape, as 1-D float arrays; a clear error otherwise."""
    try:
        a = np.atleast_1d(np.asarray(first, dtype=float)).copy()
        b = np.atleast_1d(np.asarray(second, dtype=float)).copy()
    except (TypeError, ValueError):
        raise ValueError(
            f"{owner} {names[0]} and {names[1]} must be numbers or vectors of numbers, "
            f"got {first!r} and {second!r}"
        ) from None
    if a.ndim != 1 or b.ndim != 1:
        raise ValueError(
            f"{owner} {names[0]} and {names[1]} must be scalars or 1-D vectors, "
            f"got shapes {np.shape(first)} and {np.shape(second)}"
        )
    if a.shape != b.shape:
        raise ValueError(
            f"{owner} {names[0]} and {names[1]} must have the same shape, "
            f"got shapes {np.shape(first)} and {np.shape(second)}"
        )
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError(
            f"{owner} {names[0]} and {names[1]} must be finite, got {a.tolist()} and {b.tolist()}"
        )
    return a, b


def timing(
    start_time: float, duration: float, names: tuple[str, str], owner: str
) -> tuple[float, float]:
    """``(start_time, duration)`` [s] as floats: finite, duration > 0; a clear error otherwise."""
    values = []
    for name, value in zip(names, (start_time, duration)):
        try:
            values.append(float(value))
        except (TypeError, ValueError):
            raise ValueError(f"{owner} {name} must be a number [s], got {value!r}") from None
    start_time, duration = values
    if not math.isfinite(start_time):
        raise ValueError(f"{owner} {names[0]} must be finite, got {start_time} s")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"{owner} {names[1]} must be finite and > 0, got {duration} s")
    return start_time, duration
