"""Simulation results: the arrays of a run, its metrics, and their files."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

RESULT_FILE = "result.npz"
METRICS_FILE = "metrics.json"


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

    Grid arrays (first axis: time): ``t`` [s], ``q`` [rad], ``dq`` [rad/s], ``u`` (raw
    controller output at the sample) [N m], ``u_consistent`` (inverse dynamics of the
    recorded motion) [N m], ``p`` (tip, world) [m], ``f`` (normal force) [N], ``p_d`` [m],
    ``f_d`` [N], ``penetration`` [m]; with a task also ``e``, ``rho``, ``xi``, ``lower``,
    ``upper`` (one column per enveloped error, names in ``metrics["errors"]``).
    Per accepted step: ``step_t`` [s], ``step_xi``, ``step_f`` [N].

    Attributes:
        arrays: Name → array.
        metrics: JSON-serialisable summary (see `pp_pin.simulation.Simulator`).
    """

    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def save(self, directory: str | Path) -> Path:
        """Write ``result.npz`` and ``metrics.json`` into ``directory`` (created)."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(directory / RESULT_FILE, **self.arrays)
        text = json.dumps(_finite_or_null(self.metrics), indent=2, allow_nan=False)
        (directory / METRICS_FILE).write_text(text + "\n")
        return directory

    @classmethod
    def load(cls, directory: str | Path) -> SimulationResult:
        """Read a result written by `save`."""
        directory = Path(directory)
        with np.load(directory / RESULT_FILE) as data:
            arrays = {k: data[k] for k in data.files}
        return cls(arrays, json.loads((directory / METRICS_FILE).read_text()))
