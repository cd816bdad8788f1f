"""Argument checks shared by the minimum-jerk trajectories `Line` and `SmoothStep`.

The time law itself, s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, is compiled (src/native/references.cpp).
"""

from __future__ import annotations

import math

import numpy as np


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
