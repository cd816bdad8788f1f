"""The one progress helper: a single updating bar on stderr when it is a terminal."""

from __future__ import annotations

import sys
import time

WIDTH = 30  # characters of the bar


class Progress:
    """Draws ``label [####------]  40% 1.600 / 4 s`` on an interactive stderr.

    The line is redrawn in place (carriage return) at most ten times a second, and drawn
    once more, with the last value, by `close`. When stderr is not a terminal (a log file,
    a pipe, CI) nothing is written: no carriage returns end up in logs.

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
        self._last = -float("inf")
        self._value: float | None = None
        self._width = 0

    def __call__(self, value: float) -> None:
        self._value = value
        now = time.monotonic()
        if self.enabled and now - self._last > 0.1:
            self._last = now
            self._draw(value)

    def _draw(self, value: float) -> None:
        fraction = min(max(value / self.total, 0.0), 1.0) if self.total > 0 else 1.0
        filled = round(fraction * WIDTH)
        line = (
            f"{self.label} [{'#' * filled}{'-' * (WIDTH - filled)}] {fraction:4.0%} "
            f"{value:.{self.decimals}f} / {self.total:g} {self.unit}"
        )
        # pad over a longer previous line
        sys.stderr.write("\r" + line.ljust(self._width))
        sys.stderr.flush()
        self._width = len(line)

    def close(self) -> None:
        """Draw the last value and end the line."""
        if self.enabled and self._value is not None:
            self._draw(self._value)
            sys.stderr.write("\n")
            sys.stderr.flush()
