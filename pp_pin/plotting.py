"""The paper's Figures 4–7 drawn from a `SimulationResult` and written as PNG files.

Equivalents of Bechlioulis, Doulgeri & Rovithakis (2010), Figs. 4–7: position/force
tracking, the errors inside their performance envelopes, the trace on the plane and the
input torques. Only the object-oriented matplotlib API is used (`matplotlib.figure.Figure`,
no ``pyplot``), so nothing needs a display and no global figure state is kept.

Example:
    >>> from pp_pin.plotting import plot_result
    >>> plot_result(SimulationResult.load("run"), "run/figures")  # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .simulation import SimulationResult

STEADY_STATE_START = 1.0
"""Start of the steady-state zoom of Fig. 5 [s] (earlier for runs shorter than 4 s)."""
TORQUE_SETTLING_TIME = 0.05
"""The torque panel of Fig. 7 limits its y-range to the samples after this time [s]."""
DPI = 120
"""Resolution of the written PNG files [dots per inch]."""

_VIOLATION_STYLE = {"color": "red", "linestyle": ":", "linewidth": 1.5}


def _violation(result: SimulationResult) -> dict | None:
    return result.metrics.get("first_violation")


def _title(fig: Figure, result: SimulationResult, text: str) -> None:
    """Set the figure title, saying when and where the envelope was first left."""
    v = _violation(result)
    if v is not None:
        text += (
            f"\nenvelope violated: $\\xi_{{{v['signal']}}}$ = {v['xi']:.3g} at t = {v['t']:.4g} s"
        )
    fig.suptitle(text)


def _mark_violation(result: SimulationResult, axes: list[Axes]) -> None:
    """Draw a vertical line at the first envelope violation on each of ``axes``."""
    v = _violation(result)
    for ax in axes if v is not None else []:
        ax.axvline(v["t"], label="violation", **_VIOLATION_STYLE)


def _finite_range(values: np.ndarray) -> tuple[float, float] | None:
    """Min and max of the finite entries of ``values``, or None if there are none."""
    finite = values[np.isfinite(values)]
    return (float(finite.min()), float(finite.max())) if finite.size else None


def _padded(lo: float, hi: float, pad: float = 0.1) -> tuple[float, float]:
    """The interval [lo, hi] widened by ``pad`` of its width (or of its size if empty)."""
    width = (hi - lo) or abs(hi) or 1.0
    return lo - pad * width, hi + pad * width


def _unit(name: str) -> str:
    """The unit of an error by its name: f in N, orientation rx, ry, rz in rad, else m."""
    if name == "f":
        return "N"
    return "rad" if name in ("rx", "ry", "rz") else "m"


def figure_tracking(result: SimulationResult) -> Figure:
    """Fig. 4: x(t), y(t) [m] and f(t) [N] (solid) with x_d, y_d, f_d (dashed).

    Args:
        result: The simulation result; the desired curves are drawn when it has a task.

    Returns:
        The figure (three stacked panels sharing the time axis [s]).
    """
    a = result.arrays
    fig = Figure(figsize=(7.0, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    p_d, f_d = a.get("p_d"), a.get("f_d")
    signals = [
        (a["p"][:, 0], None if p_d is None else p_d[:, 0], "x", "[m]"),
        (a["p"][:, 1], None if p_d is None else p_d[:, 1], "y", "[m]"),
        (a["f"], f_d, "f", "[N]"),
    ]
    for ax, (actual, desired, name, unit) in zip(axes, signals, strict=True):
        ax.plot(a["t"], actual, label=f"${name}$")
        if desired is not None:
            ax.plot(a["t"], desired, "--", label=f"${name}_d$")
        ax.set_ylabel(f"${name}$ {unit}")
        ax.grid(True, alpha=0.3)
    _mark_violation(result, list(axes))
    for ax in axes:
        ax.legend(loc="best")
    axes[-1].set_xlabel("t [s]")
    _title(fig, result, "Fig. 4 – position and force tracking")
    return fig


def _zoom_start(t: np.ndarray) -> float:
    """Start of the steady-state zoom [s]: 1 s, or the last 75 % of a run shorter than 4 s."""
    return min(STEADY_STATE_START, t[0] + 0.25 * (t[-1] - t[0]))


def figure_errors(result: SimulationResult) -> Figure:
    """Fig. 5: each error (solid) with its envelope bounds (dashed), full run and steady state.

    The right column zooms on t ≥ 1 s (the last 75 % of shorter runs) with y-limits set by
    the bounds at the end of the run, so the final band (e.g. 1e-6 m) is visible.

    Args:
        result: The simulation result; without a task the figure only says so.

    Returns:
        The figure (one row per error: position [m], orientation [rad], force [N]).
    """
    a, names = result.arrays, result.metrics.get("errors") or []
    if not names or "e" not in a:
        fig = Figure(figsize=(6.0, 2.5), layout="constrained")
        ax = fig.add_subplot()
        ax.set_axis_off()
        ax.text(0.5, 0.5, "no task: no enveloped errors to plot", ha="center", va="center")
        _title(fig, result, "Fig. 5 – errors and performance envelopes")
        return fig
    t = a["t"]
    zoom = t >= _zoom_start(t)
    fig = Figure(figsize=(11.0, 1.0 + 2.4 * len(names)), layout="constrained")
    axes = fig.subplots(len(names), 2, sharex="col", squeeze=False)
    for i, name in enumerate(names):
        e, lower, upper = a["e"][:, i], a["lower"][:, i], a["upper"][:, i]
        for ax, rows in ((axes[i, 0], slice(None)), (axes[i, 1], zoom)):
            ax.plot(t[rows], e[rows], label=f"$e_{{{name}}}$")
            ax.plot(t[rows], lower[rows], "k--", linewidth=1, label="bounds")
            ax.plot(t[rows], upper[rows], "k--", linewidth=1)
            ax.set_ylabel(f"$e_{{{name}}}$ [{_unit(name)}]")
            ax.grid(True, alpha=0.3)
        end = _finite_range(np.concatenate([lower[zoom][-1:], upper[zoom][-1:], e[zoom][-1:]]))
        if end is not None:
            axes[i, 1].set_ylim(*_padded(*end, pad=0.25))
        axes[i, 1].ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)
    _mark_violation(result, list(axes.flat))
    axes[0, 0].set_title("whole run")
    axes[0, 1].set_title(f"steady state, t ≥ {t[zoom][0]:.3g} s" if zoom.any() else "")
    axes[0, 0].legend(loc="best")
    for ax, rows in ((axes[-1, 0], slice(None)), (axes[-1, 1], zoom)):
        ax.set_xlabel("t [s]")
        if t[rows].size > 1:
            ax.set_xlim(t[rows][0], t[rows][-1])
    _title(fig, result, "Fig. 5 – errors and performance envelopes")
    return fig


def figure_trace(result: SimulationResult) -> Figure:
    """Fig. 6: the trace of the tip on the plane, actual (solid) and desired (dashed).

    Args:
        result: The simulation result; the desired trace is drawn when it has a task.

    Returns:
        The figure (x [m] against y [m], equal aspect).
    """
    a = result.arrays
    fig = Figure(figsize=(6.5, 6.0), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(a["p"][:, 0], a["p"][:, 1], label="actual")
    if "p_d" in a:
        ax.plot(a["p_d"][:, 0], a["p_d"][:, 1], "--", label="desired")
    ax.plot(a["p"][:1, 0], a["p"][:1, 1], "o", color="C0", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    _title(fig, result, "Fig. 6 – trace on the plane")
    return fig


def figure_torques(result: SimulationResult) -> Figure:
    """Fig. 7: the input torques [N m] against time [s].

    The main panel shows the torque consistent with the recorded motion (inverse dynamics),
    its y-range limited to t ≥ 0.05 s, with a note on the clipped start-up peak. The second
    panel shows |u| of the raw controller output at the output samples on a log scale (rows
    with NaN, i.e. samples outside the controller's domain, are skipped).

    Args:
        result: The simulation result.

    Returns:
        The figure (two stacked panels sharing the time axis).
    """
    a = result.arrays
    raw, t_raw = a["u"], a["t"]
    if "consistent_u" in a and len(a["consistent_u"]):  # at the accepted steps: finer
        t, u, where = a["consistent_t"], a["consistent_u"], "at the accepted steps"
    else:
        t, u, where = a["t"], a["u_consistent"], "on the output grid"
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    main, log = fig.subplots(2, 1, sharex=True, height_ratios=[3, 2])
    for j in range(u.shape[1]):
        main.plot(t, u[:, j], label=f"$u_{j + 1}$")
    late = _finite_range(u[t >= TORQUE_SETTLING_TIME])
    peak = _finite_range(np.abs(u[t < TORQUE_SETTLING_TIME]))
    if late is not None:
        main.set_ylim(*_padded(*late))
        if peak is not None and peak[1] > max(abs(late[0]), abs(late[1])):
            main.text(
                0.99,
                0.02,
                f"start-up spike clipped: peak |u| = {peak[1]:.4g} N m "
                f"before t = {TORQUE_SETTLING_TIME:g} s",
                transform=main.transAxes,
                ha="right",
                va="bottom",
                fontsize=9,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"},
            )
    main.set_ylabel("u [N m]")
    main.set_title(f"torque consistent with the recorded motion (inverse dynamics {where})")
    finite = np.isfinite(raw).all(axis=1)
    magnitude = np.abs(raw[finite])
    _mark_violation(result, [main, log])
    if (magnitude > 0).any():
        for j in range(raw.shape[1]):
            log.plot(
                t_raw[finite],
                np.where(magnitude[:, j] > 0, magnitude[:, j], np.nan),
                label=f"$|u_{j + 1}|$",
            )
        log.set_yscale("log")
    else:
        log.text(0.5, 0.5, "no finite nonzero sample", transform=log.transAxes, ha="center")
    skipped = int((~finite).sum())
    log.set_title(
        "|u| raw controller output at the output samples"
        + (f" ({skipped} NaN samples skipped)" if skipped else "")
    )
    log.set_ylabel("|u| [N m]")
    log.set_xlabel("t [s]")
    for ax in (main, log):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", ncols=4)
    _title(fig, result, "Fig. 7 – input torques")
    return fig


FIGURES = {
    "fig4_tracking.png": figure_tracking,
    "fig5_errors.png": figure_errors,
    "fig6_trace.png": figure_trace,
    "fig7_torques.png": figure_torques,
}
"""File name → the function drawing that figure."""


def plot_result(result: SimulationResult, directory: str | Path) -> list[Path]:
    """Write fig4_tracking.png, fig5_errors.png, fig6_trace.png, fig7_torques.png.

    Args:
        result: The simulation result.
        directory: Where to write the files (created if missing).

    Returns:
        The paths of the four PNG files, in figure order.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, draw in FIGURES.items():
        path = directory / name
        draw(result).savefig(path, dpi=DPI)
        paths.append(path)
    return paths
