"""The sweep's summary figure: where the envelope holds over the swept parameters."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .._text import plain_label

OUTCOMES = {"holds": "tab:green", "fails": "tab:red", "error": "0.5"}


def _axis(values: list, log: bool) -> tuple[np.ndarray, list[str] | None, bool]:
    """Positions of the values on an axis, category labels (or None), log scale."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        x = np.array(values, dtype=float)
        return x, None, bool(log and np.all(x > 0))
    labels = sorted({str(v) for v in values})
    return np.array([labels.index(str(v)) for v in values], dtype=float), labels, False


def _outcome(row: dict) -> str:
    if row.get("status") in ("error", "crashed"):
        return "error"
    return "holds" if row.get("holds") else "fails"


def _smallest_margin(row: dict) -> float:
    margins = [v for k, v in row.items() if k.startswith("min_margin_") and v is not None]
    return min(margins) if margins else math.nan


def plot_summary(
    rows: list[dict],
    keys: list[str],
    path: Path,
    title: str = "",
    log_keys: frozenset[str] = frozenset(),
) -> Path:
    """Draw the outcome of every run over the swept keys and save it as PNG.

    One key: the smallest envelope margin min(ξ − lower, upper − ξ) over the run [-]
    against the key. More keys: every pair of keys, one panel each; where several runs
    share a point (a grid over more than two keys) the colour is the fraction that held.
    ``log_keys`` are drawn on log axes.
    """
    import matplotlib
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    keys = [k for k in keys if len({str(r.get(k)) for r in rows}) > 1] or keys[:1]
    held = np.array([_outcome(r) == "holds" for r in rows], dtype=float)
    if len(keys) == 1:
        fig = Figure(figsize=(6, 4))
        ax = fig.subplots()
        x, labels, log = _axis([r.get(keys[0]) for r in rows], keys[0] in log_keys)
        margin = np.array([_smallest_margin(r) for r in rows])
        for outcome, colour in OUTCOMES.items():
            mask = np.array([_outcome(r) == outcome for r in rows])
            y = np.where(np.isfinite(margin[mask]), margin[mask], 1.0)
            ax.scatter(
                x[mask], y, c=colour, label=outcome, marker="x" if outcome == "error" else "o"
            )
        ax.set_yscale("log")
        ax.set_ylabel("smallest envelope margin (ξ units; errors at 1)")
        _label_axis(ax, "x", keys[0], labels, log)
        ax.legend()
    else:
        n = len(keys) - 1
        fig = Figure(figsize=(3.2 * n + 1, 3.0 * n + 0.6))
        grid = fig.subplots(n, n, squeeze=False)
        for i in range(n):
            for j in range(n):
                ax = grid[i][j]
                if j > i:
                    ax.set_visible(False)
                    continue
                xkey, ykey = keys[j], keys[i + 1]
                x, xlabels, xlog = _axis([r.get(xkey) for r in rows], xkey in log_keys)
                y, ylabels, ylog = _axis([r.get(ykey) for r in rows], ykey in log_keys)
                points: dict[tuple[float, float], list[float]] = {}
                for xi, yi, h in zip(x, y, held):
                    points.setdefault((xi, yi), []).append(h)
                px, py = np.array(list(points)).T
                fraction = np.array([np.mean(v) for v in points.values()])
                ax.scatter(
                    px,
                    py,
                    c=fraction,
                    cmap="RdYlGn",
                    vmin=0,
                    vmax=1,
                    s=28,
                    edgecolors="k",
                    linewidths=0.3,
                )
                _label_axis(ax, "x", xkey if i == n - 1 else "", xlabels, xlog)
                _label_axis(ax, "y", ykey if j == 0 else "", ylabels, ylog)
        cmap = matplotlib.colormaps["RdYlGn"]
        handles = [
            Line2D([], [], marker="o", ls="", color=cmap(v), label=label)
            for label, v in (("all held", 1.0), ("half held", 0.5), ("none held", 0.0))
        ]
        fig.legend(handles=handles, loc="upper right")
    total = f"{int(held.sum())} of {len(rows)} runs held"
    fig.suptitle(f"{plain_label(title)}: {total}" if title else total)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    return path


def _label_axis(ax, which: str, key: str, labels: list[str] | None, log: bool) -> None:
    set_label, set_scale = (
        (ax.set_xlabel, ax.set_xscale) if which == "x" else (ax.set_ylabel, ax.set_yscale)
    )
    set_label(key, fontsize=8)
    if log:
        set_scale("log")
    if labels is not None:
        (ax.set_xticks if which == "x" else ax.set_yticks)(range(len(labels)), labels)
