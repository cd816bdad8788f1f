"""Every cycle of a deployment, recorded into preallocated arrays.

A cycle's row is written while the cycle runs and counts once `commit` ends it: a signal
that stops the loop half-way through a cycle leaves no half-written row in the log.
"""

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

    VECTORS = ("q", "dq", "u", "u_command", "u_limited", "p", "p_d", "e", "rho", "xi")

    def __init__(self, nv: int, errors: int, capacity: int):
        width = {"q": nv, "dq": nv, "u": nv, "u_command": nv, "u_limited": nv, "p": 3, "p_d": 3}
        self.rows: dict[str, np.ndarray] = {}
        for name in self.VECTORS:
            self.rows[name] = np.full((capacity, width.get(name, errors)), np.nan)
        for name in ("robot_t", "f", "f_raw", "f_d", "cycle_time", "period", "rate_limited"):
            self.rows[name] = np.full(capacity, np.nan)
        self.rows["phase"] = np.zeros(capacity, dtype=np.int8)
        self.n = 0  # the committed rows; the current cycle writes row n
        self.capacity = capacity

    @property
    def last_row(self) -> bool:
        """The current cycle's row is the last one the log holds."""
        return self.n >= self.capacity - 1

    def record(self, **values) -> None:
        """Write the current cycle's values (the names of `rows`; the others stay NaN)."""
        k, rows = self.n, self.rows
        for name, value in values.items():
            rows[name][k] = value

    def commit(self) -> None:
        """End the current cycle: its row is recorded, the next cycle writes the next row."""
        self.n += 1

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded rows."""
        return {name: rows[: self.n].copy() for name, rows in self.rows.items()}
