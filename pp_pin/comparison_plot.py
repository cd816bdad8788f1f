"""The overlay figure of a controller comparison."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ._text import plain_label
from .plotting import DPI


def plot_comparison(
    runs: list[tuple[dict, object, np.ndarray]], path: str | Path, title: str = ""
) -> Path:
    """Position error ‖e_p‖ (log), force error e_f and normal force f vs t, one line each.

    Args:
        runs: What `pp_pin.comparison.compare` returns.
        path: The PNG file to write.
        title: The figure's title.
    """
    fig = Figure(figsize=(10.0, 8.0), layout="constrained")
    position, force_error, force = fig.subplots(3, 1, sharex=True)
    for row, result, errors in runs:
        label = f"{row['controller']} ({row['status']})"
        t, norm, e_f = errors[:, 0], errors[:, 1], errors[:, 2]
        position.semilogy(t, np.maximum(norm, 1e-12), label=label)  # log axis: 0 at 1e-12
        force_error.plot(t, e_f, label=label)
        force.plot(t, result["f"], label=label)
    if runs:
        t, e_f = runs[0][2][:, 0], runs[0][2][:, 2]
        desired = force.plot(t, runs[0][1]["f"] - e_f, "k--", linewidth=1, label="$f_d$")
        force.legend(handles=desired, loc="lower right")
    position.set_ylabel("‖e_p‖ along the plane [m]")
    force_error.set_ylabel("e_f = f − f_d [N]")
    force.set_ylabel("normal force f [N]")
    force.set_xlabel("t [s]")
    position.legend(loc="upper right")  # one legend: the lines have the same colours below
    for ax in (position, force_error, force):
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(plain_label(title))
    path = Path(path)
    fig.savefig(path, dpi=DPI)
    return path
