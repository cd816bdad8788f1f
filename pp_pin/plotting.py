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

import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .simulation import SimulationResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ._forked import Ahead

STEADY_STATE_START = 1.0
"""Start of the steady-state zoom of Fig. 5 [s] (earlier for runs shorter than 4 s)."""
TORQUE_SETTLING_TIME = 0.05
"""The torque panel of Fig. 7 limits its y-range to the samples after this time [s]."""
DPI = 120
"""Resolution of the written PNG files [dots per inch]."""

_VIOLATION_STYLE = {"color": "red", "linestyle": ":", "linewidth": 1.5}


def _figure(**options) -> Figure:
    """A matplotlib `Figure`, matplotlib imported on the first (its import outlasts a run)."""
    from matplotlib.figure import Figure

    return Figure(**options)


def _violation(result: SimulationResult) -> dict | None:
    return result.metrics.get("first_violation")


PAPER_SCENARIO = "paper"
"""The run whose figures carry the paper's figure numbers; others are titled by their name."""
SUBTITLE_WIDTH = 80  # characters of a panel title's line (longer ones wrap)


def _title(fig: Figure, result: SimulationResult, number: int, caption: str) -> None:
    """Set the figure title, saying when and where the envelope was first left.

    The paper's run is titled by its figure number ("Fig. 4 – ..."), any other run by its
    scenario's name: its figure is not the paper's.
    """
    name = result.metrics.get("scenario")
    text = f"Fig. {number} – {caption}" if name == PAPER_SCENARIO else f"{name or 'run'}: {caption}"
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
    fig = _figure(figsize=(7.0, 7.5), layout="constrained")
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
    _title(fig, result, 4, "position and force tracking")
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
        fig = _figure(figsize=(6.0, 2.5), layout="constrained")
        ax = fig.add_subplot()
        ax.set_axis_off()
        ax.text(0.5, 0.5, "no task: no enveloped errors to plot", ha="center", va="center")
        _title(fig, result, 5, "errors and performance envelopes")
        return fig
    t = a["t"]
    zoom = t >= _zoom_start(t)
    fig = _figure(figsize=(11.0, 1.0 + 2.4 * len(names)), layout="constrained")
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
    _title(fig, result, 5, "errors and performance envelopes")
    return fig


def figure_trace(result: SimulationResult) -> Figure:
    """Fig. 6: the trace of the tip on the plane, actual (solid) and desired (dashed).

    Args:
        result: The simulation result; the desired trace is drawn when it has a task.

    Returns:
        The figure (x [m] against y [m], equal aspect).
    """
    a = result.arrays
    fig = _figure(figsize=(6.5, 6.0), layout="constrained")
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
    _title(fig, result, 6, "trace on the plane")
    return fig


def _raw_note(a: dict, motor: np.ndarray, motor_t: np.ndarray) -> str | None:
    """Why u_raw is noisy after start-up: the gain of (28) at its peak, and the motion's torque.

    None when u_raw stays within twice the motor torque (then it is not noisy) or when the
    run is shorter than the start-up time.
    """
    late = (a["t"] >= TORQUE_SETTLING_TIME) & np.isfinite(a["u_raw"]).all(axis=1)
    physical = _finite_range(np.abs(motor[motor_t >= TORQUE_SETTLING_TIME]))
    if not late.any() or physical is None or "robust_gain" not in a:
        return None
    magnitude = np.abs(a["u_raw"][late]).max(axis=1)
    i = int(np.argmax(magnitude))
    if magnitude[i] <= 2 * physical[1]:
        return None
    gain = float(a["robust_gain"][late][i])
    return (
        f"after {TORQUE_SETTLING_TIME:g} s u_raw peaks at {magnitude[i]:.3g} N m (t = "
        f"{a['t'][late][i]:.3g} s), the motor torque at {physical[1]:.3g} N m:\n"
        f"there the robustifying gain of (28) is {gain:.3g} N m s/rad and multiplies s_q of\n"
        "the solver's states, i.e. integration noise. The plant's motion is unaffected:\n"
        "the motor torque above is the inverse dynamics of that motion."
    )


def figure_torques(result: SimulationResult) -> Figure:
    """Fig. 7: the motor torques [N m] against time [s], and the controller's output.

    The main panel shows the motor torque τ (the command plus the drives' compensation;
    in continuous time the inverse dynamics of the recorded motion at the accepted steps),
    its y-range limited to t ≥ 0.05 s, with a note on the clipped start-up peak, and the
    drives' compensation dashed when they add one. The second panel shows, on a log scale,
    |u_raw| (continuous time: the raw output of (27)–(28) at the output samples, with a note
    on why it is noisy) or |u_command| (a sampled loop: the command the drives received);
    rows with NaN (samples outside the controller's domain) are skipped.

    Args:
        result: The simulation result.

    Returns:
        The figure (two stacked panels sharing the time axis).
    """
    a = result.arrays
    sampled = "u_raw" not in a
    raw_name = "u_command" if sampled else "u_raw"
    raw, t_raw = a[raw_name], a["t"]
    if "consistent_u" in a and len(a["consistent_u"]):  # at the accepted steps: finer
        t, u, where = a["consistent_t"], a["consistent_u"], "at the accepted steps"
        drive = a.get("consistent_drive")
    else:
        t, u, where = a["t"], a["u"], "on the output grid"
        drive = a.get("u_drive")
    if sampled:
        where = "held over each control period, after the drives' limits"
    fig = _figure(figsize=(8.0, 8.0), layout="constrained")
    main, log = fig.subplots(2, 1, sharex=True, height_ratios=[3, 2])
    for j in range(u.shape[1]):
        main.plot(t, u[:, j], color=f"C{j}", label=f"$\\tau_{j + 1}$")
    compensated = drive is not None and len(drive) == len(t) and np.any(drive)
    if compensated:
        for j in range(u.shape[1]):
            main.plot(t, drive[:, j], "--", color=f"C{j}", linewidth=0.8)
        main.plot([], [], "k--", linewidth=0.8, label="drives' compensation")
    late = _finite_range(u[t >= TORQUE_SETTLING_TIME])
    peak = _finite_range(np.abs(u[t < TORQUE_SETTLING_TIME]))
    if late is not None:
        main.set_ylim(*_padded(*late))
        if peak is not None and peak[1] > max(abs(late[0]), abs(late[1])):
            main.text(
                0.99,
                0.02,
                f"start-up spike clipped: peak |τ| = {peak[1]:.4g} N m "
                f"before t = {TORQUE_SETTLING_TIME:g} s",
                transform=main.transAxes,
                ha="right",
                va="bottom",
                fontsize=9,
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"},
            )
    main.set_ylabel("τ [N m]")
    main.set_title(
        textwrap.fill(f"motor torque τ = command + drives' compensation ({where})", SUBTITLE_WIDTH),
        fontsize=10,
    )
    finite = np.isfinite(raw).all(axis=1)
    magnitude = np.abs(raw[finite])
    _mark_violation(result, [main, log])
    if (magnitude > 0).any():
        for j in range(raw.shape[1]):
            log.plot(
                t_raw[finite],
                np.where(magnitude[:, j] > 0, magnitude[:, j], np.nan),
                label=f"$|{raw_name}_{j + 1}|$".replace("u_raw", "u^{raw}").replace(
                    "u_command", "u"
                ),
            )
        log.set_yscale("log")
    else:
        log.text(0.5, 0.5, "no finite nonzero sample", transform=log.transAxes, ha="center")
    note = None if sampled else _raw_note(a, u, t)
    if note is not None:
        log.text(
            0.99,
            0.03,
            note,
            transform=log.transAxes,
            ha="right",
            va="bottom",
            fontsize=8,
            bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"},
        )
    skipped = int((~finite).sum())
    what = (
        "|u_command|: the controller's command at the samples"
        if sampled
        else "|u_raw|: raw output of (27)–(28) at the output samples (a diagnostic)"
    )
    what += f" ({skipped} NaN samples skipped)" if skipped else ""
    log.set_title(textwrap.fill(what, SUBTITLE_WIDTH), fontsize=10)
    log.set_ylabel(f"|{raw_name}| [N m]")
    log.set_xlabel("t [s]")
    for ax in (main, log):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", ncols=4)
    _title(fig, result, 7, "input torques")
    return fig


FIGURES = {
    "fig4_tracking.png": figure_tracking,
    "fig5_errors.png": figure_errors,
    "fig6_trace.png": figure_trace,
    "fig7_torques.png": figure_torques,
}
"""File name → the function drawing that figure."""


FORKED_FIGURES = ("fig4_tracking.png", "fig7_torques.png")
"""The figures `plot_result` draws in a forked process: about half of the drawing time."""


def figures_ahead() -> Ahead:
    """A forked process that imports matplotlib while the run simulates (`pp_pin._forked`).

    ``ahead.run((result, directory))`` then draws the figures there (`plot_result`, its
    figures split again between two processes): the import no longer adds to the wall time.
    """
    from ._forked import Ahead

    return Ahead(_warm_matplotlib, _plot_job)


def _import_matplotlib() -> None:
    import matplotlib.figure  # noqa: F401


def _warm_matplotlib() -> None:
    """Import matplotlib and draw one small figure: its fonts and mathtext parser loaded."""
    import io

    fig = _figure(figsize=(1.0, 1.0), layout="constrained")
    ax = fig.add_subplot()
    ax.plot([0.0, 1.0], [0.0, 1e-6], label="$e_{x}$")
    ax.set_ylabel("$e_{x}$ [m]")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3), useMathText=True)
    ax.legend()
    fig.savefig(io.BytesIO(), format="png", dpi=DPI)


def _plot_job(job: tuple[SimulationResult, Path]) -> None:
    plot_result(*job, parallel=True)


def plot_result(
    result: SimulationResult, directory: str | Path, parallel: bool = False
) -> list[Path]:
    """Write fig4_tracking.png, fig5_errors.png, fig6_trace.png, fig7_torques.png.

    Args:
        result: The simulation result.
        directory: Where to write the files (created if missing).
        parallel: Draw `FORKED_FIGURES` in a forked copy of this process while this one
            draws the others, when a CPU is idle (on Linux; see `pp_pin._forked`): the
            same files in about half the wall time of drawing them.

    Returns:
        The paths of the four PNG files, in figure order.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = [directory / name for name in FIGURES]

    def draw(names: Iterable[str]) -> None:
        for name in names:
            FIGURES[name](result).savefig(directory / name, dpi=DPI)

    if parallel:
        _import_matplotlib()  # once, before the fork, not in each process

        from ._forked import in_parallel

        here = [name for name in FIGURES if name not in FORKED_FIGURES]
        in_parallel(lambda: draw(here), lambda: draw(FORKED_FIGURES))
    else:
        draw(FIGURES)
    return paths
