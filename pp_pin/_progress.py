"""The one progress helper: a single updating line on stderr when it is a terminal."""

from __future__ import annotations

import sys
import time


class Progress:
    """Prints ``label: t / horizon s`` at most ten times a second on an interactive stderr.

    Args:
        label: What is running.
        total: The end value (e.g. the horizon [s]).
        unit: The unit printed after the total (e.g. ``"runs"``).
        decimals: Decimals of the value.
    """

    def __init__(self, label: str, total: float, unit: str = "s", decimals: int = 3):
        self.label, self.total = label, total
        self.unit, self.decimals = unit, decimals
        self.enabled = sys.stderr.isatty()
        self._last = 0.0

    def __call__(self, value: float) -> None:
        now = time.monotonic()
        if self.enabled and now - self._last > 0.1:
            self._last = now
            sys.stderr.write(
                f"\r{self.label}: {value:.{self.decimals}f} / {self.total:g} {self.unit}"
            )
            sys.stderr.flush()

    def close(self) -> None:
        """End the line."""
        if self.enabled:
            sys.stderr.write("\n")
