"""The progress bar (rich): drawn in place on a terminal, nothing at all in a log."""

from __future__ import annotations

import io
import os
import pty
import re
import subprocess
import sys
import threading

from pp_pin._progress import Progress

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def test_nothing_is_written_when_stderr_is_not_a_terminal(monkeypatch):
    stderr = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stderr)
    progress = Progress("paper", 4.0)
    assert not progress.enabled
    for value in (0.0, 1.0, 4.0):
        progress(value)
    progress.close()
    assert stderr.getvalue() == ""


def test_on_a_terminal_the_last_value_is_drawn_at_close(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    stderr = Terminal()
    monkeypatch.setattr(sys, "stderr", stderr)
    progress = Progress("sweep", 8, unit="runs", decimals=0)
    progress(2)
    progress(6)
    progress.close()
    progress.close()  # twice is harmless
    text = ANSI.sub("", stderr.getvalue())
    assert "sweep" in text and "75%" in text and "6 / 8 runs" in text
    assert text.endswith("\n")


def test_a_ctrl_c_while_the_bar_starts_leaves_no_drawing_thread(monkeypatch):
    """Else rich's thread draws the bar again after pp-pin's last line ("stopped by SIGINT")."""
    import signal

    from rich.progress import Progress as RichProgress

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    start = RichProgress.start

    def start_then_ctrl_c(bar):
        start(bar)
        signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(sys, "stderr", Terminal())
    monkeypatch.setattr(RichProgress, "start", start_then_ctrl_c)
    before = set(threading.enumerate())
    try:
        Progress("paper", 4.0)
    except KeyboardInterrupt:
        pass
    else:
        raise AssertionError("the Ctrl-C was lost")
    for thread in set(threading.enumerate()) - before:  # stopped: it ends within a refresh
        thread.join(timeout=2.0)
        assert not thread.is_alive(), thread


def test_bars_one_after_the_other_on_a_terminal(monkeypatch):
    """As pp-pin compare draws one per controller: a bar closed, the next one starts."""

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(sys, "stderr", Terminal())
    for name in ("ppc", "pd_pi"):
        progress = Progress(name, 1.0)
        progress(1.0)
        progress.close()
    assert "pd_pi" in ANSI.sub("", sys.stderr.getvalue())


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
        env={**os.environ, "TERM": "xterm", "COLUMNS": "100"},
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
    text = ANSI.sub("", b"".join(chunks).decode())
    lines = [line.strip() for line in text.replace("\r", "\n").split("\n") if line.strip()]
    assert any(line.startswith("paper") and "100%" in line and "0.050 / 0.05 s" in line
               for line in lines), lines  # fmt: skip
    assert lines[-1] == f"wrote {out}"
    assert '"status": "finished"' in stdout


def test_pp_pin_run_writes_no_progress_to_a_log(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "run", "paper", "--out", str(tmp_path / "o")]
        + ["--horizon", "0.05", "--no-figures"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0
    assert done.stderr == f"wrote {tmp_path / 'o'}\n"
