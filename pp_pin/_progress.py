"""The one progress helper: a rich progress bar on an interactive stderr, nothing in a log."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from ._signals import deferred, raise_if_stopped

if TYPE_CHECKING:
    from rich.progress import Progress as _RichProgress


class Progress:
    """``label ━━━━━━━━╺━━━━━━━  40% 1.600 / 4 s 0:00:02`` on stderr when it is a terminal.

    rich redraws the bar in place (at most ten times a second) and draws it once more, with
    the last value, at `close`. When stderr is not a terminal (a log file, a pipe, CI)
    nothing is written: no control characters end up in logs. A signal while the bar starts
    stops it before the signal's exception leaves: no drawing outlives the command.

    Args:
        label: What is running.
        total: The end value (e.g. the horizon [s]).
        unit: The unit printed after the total (e.g. ``"runs"``).
        decimals: Decimals of the value.
    """

    def __init__(self, label: str, total: float, unit: str = "s", decimals: int = 3):
        self.label, self.total = label, total
        self.enabled = sys.stderr.isatty()
        self._bar: _RichProgress | None = None
        if not self.enabled:
            return
        # rich only when a bar is drawn: a run in a pipe or a log does not pay its import
        from rich.console import Console
        from rich.progress import BarColumn, TaskProgressColumn, TextColumn, TimeElapsedColumn
        from rich.progress import Progress as _RichProgress

        bar = _RichProgress(
            TextColumn("{task.description}"),
            BarColumn(),
            TaskProgressColumn(),
            TextColumn(f"{{task.completed:.{decimals}f}} / {total:g} {unit}"),
            TimeElapsedColumn(),
            console=Console(file=sys.stderr),
            refresh_per_second=10,
        )
        self._task = bar.add_task(label, total=total if total > 0 else None)
        try:  # a signal while rich starts its drawing thread: the thread is stopped
            with deferred():
                bar.start()
        except BaseException:
            bar.stop()
            raise
        self._bar = bar

    def __call__(self, value: float) -> None:
        raise_if_stopped()  # a stop that a signal raised and some code swallowed
        if self._bar is not None:
            self._bar.update(self._task, completed=value)

    def close(self) -> None:
        """Draw the last value and end the line."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None
