"""Run several controllers on one scenario (same task, plant and initial state) and tabulate."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import analysis
from .exceptions import ScenarioError
from .scenario import BASELINES, Scenario, build, with_overrides
from .simulation import SimulationResult

CONTROLLERS = ("ppc", *BASELINES)
SETTLING_FRACTION = 0.02  # settling band: 2 % of the initial error
FINAL_WINDOW = 1.0  # [s] the final errors are the largest over the run's last second
COLUMNS = (
    ("controller", "controller"),
    ("model_information", "model information"),
    ("status", "status"),
    ("t_end", "t_end [s]"),
    ("rms_position", "RMS ‖e_p‖ [m]"),
    ("peak_position", "peak ‖e_p‖ [m]"),
    ("overshoot_position", "overshoot e_p [m]"),
    ("settling_position", "settling e_p [s]"),
    ("final_position", "max ‖e_p‖, last 1 s [m]"),
    ("rms_force", "RMS e_f [N]"),
    ("peak_force", "peak |e_f| [N]"),
    ("overshoot_force", "overshoot e_f [N]"),
    ("settling_force", "settling e_f [s]"),
    ("final_force", "max |e_f|, last 1 s [N]"),
    ("min_normal_force", "min f [N]"),
    ("contact_lost", "contact lost"),
    ("peak_torque", "peak motor |τ| [N m]"),
    ("peak_torque_late", "peak motor |τ| after 0.05 s [N m]"),
    ("max_reversal_share", "max reversal share (rings > 10 %)"),
    ("peak_command_rate", "peak command rate [N m/s]"),
    ("wall_time_s", "wall [s]"),
)
"""(key, Markdown header) of each column of the comparison table, in order."""

NARROW = (
    ("controller", "controller"),
    ("status", "status"),
    ("rms_position", "RMS ‖e_p‖\n[m]"),
    ("final_position", "‖e_p‖ last\n1 s [m]"),
    ("rms_force", "RMS e_f\n[N]"),
    ("final_force", "|e_f| last\n1 s [N]"),
    ("peak_torque", "peak motor\n|τ| [N m]"),
)
"""The columns `terminal_table` shows: what fits an 80-column terminal."""

FORMATS = ("markdown", "csv", "json")


def with_stiffness_scale(scenario: Scenario, factor: float) -> Scenario:
    """The scenario with its contact stiffness k multiplied by ``factor`` (> 0).

    A plane placed by ``initial_force`` is placed again for the stiffer law, so f(0) and
    q0 stay the same.
    """
    if not (math.isfinite(factor) and factor > 0):
        raise ScenarioError(f"--stiffness-scale must be finite and > 0, got {factor!r}")
    if scenario.contact is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [contact] to make stiffer")
    law = scenario.contact.normal_law
    stiffer = dataclasses.replace(law, stiffness_coefficient=law.stiffness_coefficient * factor)
    return _changed(
        scenario,
        {"contact.normal_force.stiffness": stiffer.stiffness_coefficient},
        contact=dataclasses.replace(scenario.contact, normal_law=stiffer),
    )


def for_controller(scenario: Scenario, kind: str) -> Scenario:
    """The scenario run by controller ``kind``.

    The scenario's own gains serve its own controller type; a baseline the scenario does not
    configure gets its default gains (tuned for the paper arm) and the drives' gravity
    compensation off (it adds g(q) of the nominal model itself); the PPC needs a scenario
    whose controller is the PPC.
    """
    if kind not in CONTROLLERS:
        raise ScenarioError(f"unknown controller {kind!r}; valid: {', '.join(CONTROLLERS)}")
    if kind == scenario.controller:
        return scenario
    if kind == "ppc":
        raise ScenarioError(
            f"the PPC takes its gains from the scenario, whose controller is "
            f"{scenario.controller!r}: compare a scenario with [controller] type = 'ppc'"
        )
    gains = BASELINES[kind].paper_arm()  # what the parser gives a [controller] of just the type
    overrides: dict = {"controller": {"type": kind}}
    fields: dict = {"controller": kind, "gains": gains}
    actuators = scenario.actuators
    if actuators is not None and actuators.gravity_compensation != "none":
        # a baseline adds the nominal model's g(q) itself: the drive's would count it twice
        overrides["actuators.gravity_compensation"] = "none"
        fields["actuators"] = dataclasses.replace(actuators, gravity_compensation="none")
    return _changed(scenario, overrides, **fields)


def _changed(scenario: Scenario, overrides: dict, **fields) -> Scenario:
    """The scenario with ``overrides`` on its TOML source, else with ``fields`` replaced.

    Overriding the source keeps it, so that a saved result replays the run; a scenario made
    in Python has none.
    """
    if scenario.source is not None:
        return with_overrides(scenario, overrides)
    return dataclasses.replace(scenario, **fields)


def _errors(setup, result: SimulationResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tangent position error norm ‖e_p‖ [m], per-axis e_p [m] and e_f [N] on the grid."""
    a = result.arrays
    e = np.array(
        [setup.task.errors(t, p, f)[[0, 1, -1]] for t, p, f in zip(a["t"], a["p"], a["f"])]
    )
    return np.linalg.norm(e[:, :2], axis=1), e[:, :2], e[:, 2]


def _settling(t: np.ndarray, e: np.ndarray) -> float | None:
    """Settling time into 2 % of |e(0)| (of the peak |e| if e(0) = 0) [s]; None: not settled."""
    size = abs(e[0]) or np.abs(e).max()
    return analysis.settling_time(t, e, SETTLING_FRACTION * size) if size > 0 else float(t[0])


def _smoothness(figures: dict | None) -> dict:
    """The worst joint's reversal share and command rate [N m/s] (sampled runs; else None)."""
    if not figures or not figures.get("checked"):
        return {"max_reversal_share": None, "peak_command_rate": None}
    return {
        "max_reversal_share": max(figures["max_reversal_share"]),
        "peak_command_rate": max(figures["peak_rate"]),
    }


def summarise(
    kind: str,
    model_information: tuple[str, ...] | None,
    result: SimulationResult,
    errors: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> dict:
    """One row of the comparison table (see `COLUMNS`).

    Args:
        kind: Controller type.
        model_information: What model information the controller uses (None: not stated).
        result: Its run.
        errors: ‖e_p‖ [m], e_p per tangent axis [m] and e_f [N] on the output grid.
    """
    t = result["t"]
    norm, axes, force = errors
    m = result.metrics
    motor = m["peak_torque"]  # the motor torque (command + compensation)
    late = motor.get("after_0.05s")
    row = {
        "controller": kind,
        "model_information": "not stated"
        if model_information is None
        else "+".join(model_information) or "none",
        "status": m["status"],
        "t_end": m["t_end"],
        "min_normal_force": m["min_normal_force"],
        "contact_lost": m["contact_lost"],
        "peak_torque": max(motor["all"]) if motor["all"] else None,
        "peak_torque_late": max(late) if late else None,
        "wall_time_s": m["wall_time_s"],
        **_smoothness(m.get("smoothness")),
    }
    if t.size < 2:
        return row
    final = t >= t[-1] - FINAL_WINDOW
    row.update(
        rms_position=analysis.rms(t, norm),
        peak_position=analysis.peak(t, norm),
        overshoot_position=max(analysis.overshoot(t, axes[:, i]) for i in range(2)),
        settling_position=_settling(t, norm),
        final_position=float(norm[final].max()),
        rms_force=analysis.rms(t, force),
        peak_force=analysis.peak(t, force),
        overshoot_force=analysis.overshoot(t, force),
        settling_force=_settling(t, force),
        final_force=float(np.abs(force[final]).max()),
    )
    return row


def compare(
    scenario: Scenario,
    controllers: tuple[str, ...] = CONTROLLERS,
    progress: Callable[[str], Callable[[float], None] | None] | None = None,
) -> list[tuple[dict, SimulationResult, np.ndarray]]:
    """Run each controller on the scenario from its q0, q̇0.

    Args:
        scenario: The scenario (its task, plant, initial state and simulation settings).
        controllers: Controller types, from `CONTROLLERS`.
        progress: Given a controller type, returns a callback of the reached time [s].

    Returns:
        Per controller: its table row, its result and its errors (‖e_p‖ [m], e_f [N]) on
        the grid.
    """
    variants = [for_controller(scenario, kind) for kind in controllers]  # all checked first
    if scenario.task is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [task] to compare on")
    runs = []
    for kind, variant in zip(controllers, variants):
        setup = build(variant)
        callback = progress(kind) if progress is not None else None
        result = setup.simulator.run(variant.q0, variant.dq0, callback)
        model_information = getattr(setup.controller, "model_information", None)
        errors = _errors(setup, result)
        row = summarise(kind, model_information, result, errors)
        runs.append((row, result, np.column_stack([result["t"], errors[0], errors[2]])))
    return runs


def _cell(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def markdown(rows: list[dict], title: str = "") -> str:
    """The table as Markdown (— where a value does not exist, e.g. not settled)."""
    lines = [f"{title}\n"] if title else []
    headers = (header.replace("|", "\\|") for _, header in COLUMNS)  # a | ends a cell
    lines.append("| " + " | ".join(headers) + " |")
    lines.append("|" + "---|" * len(COLUMNS))
    for row in rows:
        lines.append("| " + " | ".join(_cell(row.get(key)) for key, _ in COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def write_markdown(rows: list[dict], path: str | Path, title: str = "") -> Path:
    """Write `markdown` to ``path``."""
    path = Path(path)
    path.write_text(markdown(rows, title))
    return path


def write_csv(rows: list[dict], path: str | Path) -> Path:
    """The table as CSV, one column per key of `COLUMNS` (empty where a value does not exist)."""
    path = Path(path)
    with path.open("w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=[key for key, _ in COLUMNS])
        writer.writeheader()
        for row in rows:
            writer.writerow({key: "" if row.get(key) is None else row[key] for key, _ in COLUMNS})
    return path


def write_json(rows: list[dict], path: str | Path) -> Path:
    """The table as JSON: a list of rows, each with every key of `COLUMNS` (null: none)."""
    path = Path(path)
    path.write_text(json.dumps([{k: row.get(k) for k, _ in COLUMNS} for row in rows], indent=1))
    return path


def write_table(rows: list[dict], out: Path, fmt: str, title: str = "") -> Path:
    """The full table in ``out`` as ``comparison.md``, ``.csv`` or ``.json`` (see `FORMATS`)."""
    if fmt == "markdown":
        return write_markdown(rows, out / "comparison.md", f"**{title}**" if title else "")
    if fmt == "csv":
        return write_csv(rows, out / "comparison.csv")
    if fmt == "json":
        return write_json(rows, out / "comparison.json")
    raise ScenarioError(f"unknown table format {fmt!r}; valid: {', '.join(FORMATS)}")


def terminal_table(rows: list[dict], title: str = "", width: int = 80) -> str:
    """The `NARROW` columns as a text table at most ``width`` characters wide (rich)."""
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    table = Table(title=Text(title), title_justify="left", box=None, padding=(0, 1, 0, 0))
    for key, header in NARROW:
        text = key in ("controller", "status")
        table.add_column(Text(header), justify="left" if text else "right")
    for row in rows:
        table.add_row(*(Text(_cell(row.get(key))) for key, _ in NARROW))
    buffer = io.StringIO()
    Console(file=buffer, width=width, color_system=None, force_terminal=False).print(table)
    return "".join(line.rstrip() + "\n" for line in buffer.getvalue().splitlines())
