"""The progress bar: drawn in place on a terminal, nothing at all in a log."""

from __future__ import annotations

import io
import os
import pty
import subprocess
import sys
import threading

import pytest

from pp_pin import _progress
from pp_pin._progress import Progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.fixture()
def clock(monkeypatch):
    """A controllable time.monotonic for the progress module [s]."""
    now = [100.0]
    monkeypatch.setattr(_progress.time, "monotonic", lambda: now[0])
    return now


def test_on_a_terminal_the_bar_is_redrawn_at_most_ten_times_a_second(monkeypatch, clock):
    stderr = Terminal()
    monkeypatch.setattr(sys, "stderr", stderr)
    progress = Progress("paper", 4.0)
    progress(0.0)
    clock[0] += 0.05
    progress(0.5)  # too soon: not drawn
    clock[0] += 0.1
    progress(1.6)
    progress(2.0)  # too soon
    progress.close()  # draws the last value, 2.0
    blank, *frames = stderr.getvalue().split("\r")
    assert blank == ""
    assert frames == [
        f"paper [{'-' * 30}]   0% 0.000 / 4 s",
        "paper [############------------------]  40% 1.600 / 4 s",
        "paper [###############---------------]  50% 2.000 / 4 s\n",
    ]


def test_a_shorter_line_overwrites_a_longer_one(monkeypatch, clock):
    stderr = Terminal()
    monkeypatch.setattr(sys, "stderr", stderr)
    progress = Progress("x", 10.0)
    progress(10.0)
    clock[0] += 1.0
    progress(0.5)
    frames = stderr.getvalue().split("\r")[1:]
    assert len(frames[1]) == len(frames[0])
    assert frames[1].rstrip() == "x [##----------------------------]   5% 0.500 / 10 s"


def test_nothing_is_written_when_stderr_is_not_a_terminal(monkeypatch, clock):
    stderr = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stderr)
    progress = Progress("paper", 4.0)
    for value in (0.0, 1.0, 4.0):
        clock[0] += 1.0
        progress(value)
    progress.close()
    assert stderr.getvalue() == ""


def test_pp_pin_run_draws_the_bar_on_a_terminal(tmp_path):
    """``pp-pin run`` with its stderr on a pseudo-terminal, as in an interactive shell."""
    master, slave = pty.openpty()
    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(out)]
        + ["--horizon", "0.05", "--no-figures"],
        stdout=subprocess.PIPE,
        stderr=slave,
        text=True,
    )
    os.close(slave)
    chunks = []

    def read():
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # EIO: the child closed the terminal
                return
            if not chunk:
                return
            chunks.append(chunk)

    reader = threading.Thread(target=read)
    reader.start()
    stdout, _ = process.communicate(timeout=300)
    reader.join(timeout=60)
    os.close(master)
    assert process.returncode == 0
    text = b"".join(chunks).decode()
    # the terminal turns "\n" into "\r\n"
    lines = text.replace("\r\n", "\n").split("\n")
    bar, wrote = lines[0], lines[1]
    frames = bar.split("\r")
    assert frames[0] == "" and len(frames) >= 3, frames  # the first draw, the final one
    assert frames[1].startswith("paper [")
    assert frames[-1].rstrip() == f"paper [{'#' * 30}] 100% 0.050 / 0.05 s"
    assert wrote == f"wrote {out}"
    assert '"status": "finished"' in stdout
