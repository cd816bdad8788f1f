"""Simulation results: the arrays of a run, its metrics, and their files."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import tomli_w

from .._manifest import check_complete
from .._output_dir import OutputDirectory
from .._text import read_toml
from ..exceptions import ResultDirectoryError
from .result_files import check_arrays, read_arrays, read_metrics

if TYPE_CHECKING:
    from collections.abc import Sequence

    import pandas as pd

RESULT_FILE = "result.npz"
METRICS_FILE = "metrics.json"
SCENARIO_FILE = "scenario.toml"
"""The scenario as run (overrides applied, robot path resolved), written with the result."""


def _finite_or_null(value):
    """JSON has no NaN or infinity: write them as null."""
    if isinstance(value, dict):
        return {k: _finite_or_null(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_null(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass
class SimulationResult:
    """Arrays on the output grid (and per accepted step) plus the run's metrics.

    Grid arrays (first axis: time): ``t`` [s], ``q`` (joint coordinates θ) [rad], ``dq``
    [rad/s], ``u`` (the motor torque: command + the drives' compensation, after their limits
    in a sampled loop; in continuous time the inverse dynamics of the recorded motion)
    [N m], ``u_command`` (the controller's command) [N m], ``u_drive`` (the drives'
    compensation) [N m], in continuous time ``u_raw`` (the raw output of (27)–(28) at the
    recorded states, a diagnostic) [N m], ``p`` (tip, world) [m], ``f`` (normal force) [N],
    ``p_d`` [m], ``f_d`` [N], ``penetration`` [m]; with a task also ``e``, ``rho``, ``xi``,
    ``lower``, ``upper`` (one column per enveloped error, names in ``metrics["errors"]``).
    Per accepted step: ``step_t`` [s], ``step_q``, ``step_dq``, ``step_xi``, ``step_f`` [N];
    ``consistent_t`` [s], ``consistent_u`` and ``consistent_drive`` [N m]: the motor torque
    and the compensation at the accepted steps (at the samples of a sampled loop).

    Attributes:
        arrays: Name → array.
        metrics: JSON-serialisable summary (see `pp_pin.simulation.Simulator`).
        scenario: The TOML data of the scenario as run, or None (not from a scenario).
    """

    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    scenario: dict | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def to_dataframe(self, joint_names: Sequence[str] | None = None) -> pd.DataFrame:
        """The output grid as a pandas DataFrame indexed by t [s], one column per signal.

        Columns ``f``, ``e[x]``, ``p[z]``, ``q[JOINT]`` and so on: see
        `pp_pin.simulation.dataframe` for the naming. pandas is the ``examples`` extra.
        """
        from .dataframe import to_dataframe

        return to_dataframe(self, joint_names)

    def save(self, directory: str | Path, force: bool = False) -> Path:
        """Write ``result.npz``, ``metrics.json`` and ``scenario.toml`` into ``directory``.

        The directory is created. ``scenario.toml`` is written when the result has its
        scenario, so that ``pp-pin plot``, ``view`` and ``export-html`` rebuild the run.
        The protocol of `pp_pin._output_dir`: files pp_pin wrote there before are replaced
        (and stale ones removed); a file it did not write is never overwritten unless
        ``force``; the manifest that makes the directory complete is written last.
        """
        output = OutputDirectory(directory, force)
        output.check(self.file_names())
        with output.transaction() as staging:
            self.write(staging)
        return output.path

    def file_names(self) -> tuple[str, ...]:
        """The files `write` writes."""
        names = (RESULT_FILE, METRICS_FILE)
        return names if self.scenario is None else (*names, SCENARIO_FILE)

    def write(self, directory: Path) -> None:
        """Write the files of `save` into an existing (staging) directory."""
        np.savez_compressed(directory / RESULT_FILE, **self.arrays)
        text = json.dumps(_finite_or_null(self.metrics), indent=2, allow_nan=False)
        (directory / METRICS_FILE).write_text(text + "\n")
        if self.scenario is not None:
            (directory / SCENARIO_FILE).write_text(tomli_w.dumps(self.scenario))

    @classmethod
    def load(cls, directory: str | Path) -> SimulationResult:
        """Read a result written by `save`, validated (see `pp_pin.simulation.result_files`).

        Raises:
            ResultDirectoryError: The directory is incomplete, mixed or holds a corrupt or
                inconsistent file; the message names the file and what is wrong.
        """
        directory = Path(directory)
        manifest = check_complete(
            directory, (RESULT_FILE, METRICS_FILE), "write one with `pp-pin run`"
        )
        metrics = read_metrics(directory / METRICS_FILE)
        arrays = read_arrays(directory / RESULT_FILE)
        check_arrays(arrays, metrics.get("errors", []), directory / RESULT_FILE)
        scenario = None
        if SCENARIO_FILE in manifest["files"]:
            scenario = read_toml(directory / SCENARIO_FILE, ResultDirectoryError)
        return cls(arrays, metrics, scenario)
