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
