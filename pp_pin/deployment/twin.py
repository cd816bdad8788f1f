"""A robot log's simulated twin: the same scenario, the plane where the approach found it.

The log's ``scenario.toml`` is the scenario as deployed with ``contact.plane.point`` where
the approach met the surface and ``robot.q0`` the pose there; run in pp_pin's simulator it
is the twin, whose task starts where the robot's did (t = 0 at the contact).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..exceptions import ResultDirectoryError
from ..plotting import DPI
from ..scenario import parse_scenario, run_scenario
from ..simulation import SimulationResult


def simulated_twin(log: SimulationResult | str | Path) -> SimulationResult:
    """Simulate the twin of a robot log (a result or its directory).

    Raises:
        ResultDirectoryError: The log has no scenario, or its approach found no contact.
    """
    if not isinstance(log, SimulationResult):
        log = SimulationResult.load(log)
    if log.metrics.get("mode") != "robot":
        raise ResultDirectoryError("not a robot log (its metrics.json has no mode = 'robot')")
    if log.scenario is None or log.metrics.get("plane_point") is None:
        raise ResultDirectoryError(
            "the robot log has no contact (its approach found no surface): no twin to simulate"
        )
    name = str(log.metrics.get("scenario") or "scenario")
    twin = run_scenario(parse_scenario(log.scenario, name))
    twin.metrics["twin_of"] = log.metrics.get("robot")
    return twin


def plot_twin(log: SimulationResult, twin: SimulationResult, path: str | Path) -> Path:
    """The robot's task (t >= 0) over its twin's: the tangent errors, f and f_d, e_f.

    One panel per enveloped error (its envelope from the robot's log shaded) and one of the
    normal force; written as a PNG.
    """
    from matplotlib.figure import Figure

    names = list(log.metrics.get("errors", []))
    task = log["phase"] == 1
    fig = Figure(figsize=(9.0, 2.2 * (len(names) + 1)), layout="constrained")
    axes = fig.subplots(len(names) + 1, 1, sharex=True, squeeze=False)[:, 0]
    t = log["t"][task]
    for i, name in enumerate(names):
        ax = axes[i]
        ax.fill_between(
            t, log["lower"][task, i], log["upper"][task, i], alpha=0.2, label="envelope (robot)"
        )
        ax.plot(t, log["e"][task, i], label="robot")
        ax.plot(twin["t"], twin["e"][:, i], "--", label="simulated twin")
        ax.set_ylabel(f"$e_{{{name}}}$")
        ax.grid(True, alpha=0.3)
    ax = axes[-1]
    ax.plot(t, log["f"][task], label="robot")
    ax.plot(twin["t"], twin["f"], "--", label="simulated twin")
    ax.plot(t, log["f_d"][task], "k:", label="$f_d$")
    ax.set_ylabel("f [N]")
    ax.set_xlabel("t [s] (0: the contact)")
    ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right")
    ax.legend(loc="lower right")
    fig.suptitle(
        f"{log.metrics.get('scenario')}: robot ({log.metrics.get('status')}) and its simulated "
        f"twin ({twin.metrics.get('status')})"
    )
    path = Path(path)
    fig.savefig(path, dpi=DPI)
    return path


def twin_summary(log: SimulationResult, twin: SimulationResult) -> dict:
    """The robot's and the twin's headline numbers side by side, and their force gap [N]."""
    task = log["phase"] == 1
    t, f = log["t"][task], log["f"][task]
    gap = None
    if t.size and twin["t"].size:
        gap = float(np.max(np.abs(f - np.interp(t, twin["t"], twin["f"]))))
    keys = ("status", "t_end", "inside_envelope", "steady_state_error", "min_normal_force")
    return {
        "robot": {k: log.metrics.get(k) for k in keys},
        "twin": {k: twin.metrics.get(k) for k in keys},
        "max_force_gap": gap,
    }
