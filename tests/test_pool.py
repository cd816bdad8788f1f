"""pp_pin._pool: results in completion order, a dead worker costs only its task, cleanup."""

from __future__ import annotations

import contextlib
import os
import signal
import time

import pytest

from pp_pin._pool import Crash, imap_unordered

psutil = pytest.importorskip("psutil")


def square_or_die(n: int) -> int:
    """Module level, so that spawned workers import it."""
    if n < 0:
        os.kill(os.getpid(), -n)
    if n == 1000:
        os._exit(3)
    if n == 999:
        time.sleep(600)
    if n == 7:
        raise ValueError("seven")
    return n * n


def workers_of_this_process() -> list:
    """Spawned workers (not multiprocessing's resource tracker, which lives as long as we do)."""
    commands = {p: " ".join(p.cmdline()) for p in psutil.Process().children()}
    return [p for p, c in commands.items() if "spawn_main" in c and "resource_tracker" not in c]


def test_every_task_once_with_its_result():
    outcomes = dict(imap_unordered(square_or_die, range(7), 2))  # 0..6
    assert outcomes == {n: n * n for n in range(7)}
    assert workers_of_this_process() == []


def test_a_dead_worker_costs_only_its_task():
    tasks = [2, -signal.SIGSEGV, 3, 1000, 4, -signal.SIGKILL, 5]
    outcomes = dict(imap_unordered(square_or_die, tasks, 2))
    assert outcomes == {
        2: 4,
        3: 9,
        4: 16,
        5: 25,
        -signal.SIGSEGV: Crash(-signal.SIGSEGV),
        1000: Crash(3),
        -signal.SIGKILL: Crash(-signal.SIGKILL),
    }
    assert outcomes[-signal.SIGSEGV].describe() == (
        "the worker process was killed by SIGSEGV (signal 11)"
    )
    assert outcomes[1000].describe() == "the worker process exited with code 3"
    assert workers_of_this_process() == []


def test_closing_early_stops_the_busy_workers():
    outcomes = imap_unordered(square_or_die, [2, 999, 999, 999], 2)
    with contextlib.closing(outcomes):
        assert next(outcomes) == (2, 4)
        busy = workers_of_this_process()
        assert len(busy) == 2
    for process in busy:  # stopped by SIGTERM, not left sleeping
        assert not process.is_running() or process.status() == psutil.STATUS_ZOMBIE


def test_an_exception_in_a_task_is_raised_and_the_workers_stopped():
    with pytest.raises(ValueError, match="^seven$"):
        dict(imap_unordered(square_or_die, [7, 999, 999], 2))
    assert workers_of_this_process() == []


SLOW_IMPORT = """
import os, pathlib, time
if os.getpid() != int(os.environ["POOL_PARENT"]):  # in a worker: say so, then import slowly
    pathlib.Path(os.environ["WORKER_PID_FILE"]).write_text(str(os.getpid()))
    time.sleep(1.0)

def double(n):
    return 2 * n
"""

POOL_OF_ONE = """
import os
os.environ["POOL_PARENT"] = str(os.getpid())
from pp_pin._pool import imap_unordered
import slow_import
print(sorted(imap_unordered(slow_import.double, [1, 2], 1)))
"""


def test_a_ctrl_c_while_the_first_worker_imports_prints_nothing(tmp_path):
    # a fresh interpreter: multiprocessing's resource tracker starts with its first worker
    import subprocess
    import sys

    (tmp_path / "slow_import.py").write_text(SLOW_IMPORT)
    pid_file = tmp_path / "worker.pid"
    env = {**os.environ, "WORKER_PID_FILE": str(pid_file), "PYTHONPATH": str(tmp_path)}
    command = [sys.executable, "-c", POOL_OF_ONE]
    process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not pid_file.exists() or not pid_file.read_text():
        assert time.monotonic() < deadline and process.poll() is None, process.stderr.read()
        time.sleep(0.01)
    os.kill(int(pid_file.read_text()), signal.SIGINT)  # a Ctrl-C reaches the whole group
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0 and stdout.decode() == "[(1, 2), (2, 4)]\n", stderr.decode()
    assert stderr.decode() == ""
