"""Every cycle of a deployment, recorded into preallocated arrays."""

from __future__ import annotations

import numpy as np

PHASES = ("approach", "task", "retreat")
"""The phases of a deployment, in order (the ``phase`` array holds their index)."""


class CycleLog:
    """One row per control cycle: the state, the force, the commands and the task signals.

    Args:
        nv: Joints.
        errors: The enveloped errors' count.
        capacity: The most cycles the run can take.
    """

    VECTORS = ("q", "dq", "u", "u_command", "u_law", "p", "p_d", "e", "rho", "xi")

    def __init__(self, nv: int, errors: int, capacity: int):
        width = {"q": nv, "dq": nv, "u": nv, "u_command": nv, "u_law": nv, "p": 3, "p_d": 3}
        self.rows: dict[str, np.ndarray] = {}
        for name in self.VECTORS:
            self.rows[name] = np.full((capacity, width.get(name, errors)), np.nan)
        for name in ("robot_t", "f", "f_raw", "f_d", "cycle_time", "period", "rate_limited"):
            self.rows[name] = np.full(capacity, np.nan)
        self.rows["phase"] = np.zeros(capacity, dtype=np.int8)
        self.n = 0
        self.capacity = capacity

    @property
    def full(self) -> bool:
        """Every row is used."""
        return self.n >= self.capacity

    def add(self, **values) -> None:
        """Record one cycle (the names of `rows`; the others stay NaN)."""
        k = self.n
        rows = self.rows
        for name, value in values.items():
            rows[name][k] = value
        self.n = k + 1

    def set_last(self, **values) -> None:
        """Complete the last recorded cycle."""
        for name, value in values.items():
            self.rows[name][self.n - 1] = value

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded rows."""
        return {name: rows[: self.n].copy() for name, rows in self.rows.items()}
