"""Metrics of error signals on a time grid: RMS, peak, overshoot, settling time."""

from __future__ import annotations

import numpy as np


def _signal(t: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t, e = np.asarray(t, dtype=float), np.asarray(e, dtype=float)
    if t.ndim != 1 or e.shape != t.shape:
        raise ValueError(f"t and e must be 1-D of the same length, got {t.shape} and {e.shape}")
    if t.size < 2:
        raise ValueError(f"need at least 2 samples, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(e))):
        raise ValueError("t and e must be finite (a NaN or inf sample was given)")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t, e


def rms(t: np.ndarray, e: np.ndarray) -> float:
    """Time-weighted RMS, sqrt(∫ e² dt / (t_end − t_0)) by the trapezoidal rule [unit of e].

    Args:
        t: Times [s], strictly increasing.
        e: The error at those times.
    """
    t, e = _signal(t, e)
    square = e**2
    integral = np.sum(np.diff(t) * (square[1:] + square[:-1])) / 2
    return float(np.sqrt(integral / (t[-1] - t[0])))


def peak(t: np.ndarray, e: np.ndarray) -> float:
    """The largest |e| over the samples [unit of e]."""
    return float(np.abs(_signal(t, e)[1]).max())


def overshoot(t: np.ndarray, e: np.ndarray) -> float:
    """Largest excursion of e past zero, to the side opposite to its start [unit of e].

    The side is that of the first non-zero sample; 0 if e never crosses zero (or is 0).
    """
    e = _signal(t, e)[1]
    nonzero = np.flatnonzero(e)
    if nonzero.size == 0:
        return 0.0
    side = np.sign(e[nonzero[0]])
    return float(max(0.0, (-side * e).max()))


def settling_time(t: np.ndarray, e: np.ndarray, band: float) -> float | None:
    """First time after which |e| ≤ ``band`` at every later sample [s].

    That is the sample after the last one with |e| > band (t_0 if there is none), or None
    when the last sample is still outside the band: the signal has not settled.

    Args:
        t: Times [s], strictly increasing.
        e: The error at those times.
        band: The half-width of the band [unit of e], > 0.
    """
    t, e = _signal(t, e)
    if not (np.isfinite(band) and band > 0):
        raise ValueError(f"the settling band must be finite and > 0, got {band!r}")
    outside = np.flatnonzero(np.abs(e) > band)
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == t.size - 1:
        return None
    return float(t[outside[-1] + 1])
