"""Work in a forked child: both pieces run, a failed child's piece runs again here, and no
child outlives the call, whatever ends it."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from pp_pin import _forked


@pytest.fixture
def forking(monkeypatch):
    """`in_parallel` forks whatever the machine's load."""
    monkeypatch.setattr(_forked, "a_cpu_is_idle", lambda: True)


def writer(path: Path):
    """A piece of work that writes the pid of the process that ran it to ``path``."""
    return lambda: path.write_text(str(os.getpid()))


@pytest.mark.parametrize(("running", "cpus", "idle"), [(1, 2, True), (2, 2, False), (3, 4, True)])
def test_a_cpu_is_idle_when_fewer_processes_run_than_there_are_cpus(
    tmp_path, monkeypatch, running, cpus, idle
):
    loadavg = tmp_path / "loadavg"
    loadavg.write_text(f"3.10 2.50 2.00 {running}/140 22123\n")
    monkeypatch.setattr(_forked, "LOADAVG", loadavg)
    monkeypatch.setattr(_forked.sys, "platform", "linux")
    monkeypatch.setattr(_forked.os, "sched_getaffinity", lambda pid: set(range(cpus)))
    assert _forked.a_cpu_is_idle() is idle


def test_without_the_kernel_s_count_no_cpu_is_idle(tmp_path, monkeypatch):
    monkeypatch.setattr(_forked, "LOADAVG", tmp_path / "missing")
    assert _forked.a_cpu_is_idle() is False


def test_the_second_piece_runs_in_a_child(tmp_path, forking):
    here, there = tmp_path / "here", tmp_path / "there"
    _forked.in_parallel(writer(here), writer(there))
    assert int(here.read_text()) == os.getpid()
    assert int(there.read_text()) not in (os.getpid(), 0)


def test_without_a_spare_cpu_both_run_here_in_order(tmp_path, monkeypatch):
    monkeypatch.setattr(_forked, "a_cpu_is_idle", lambda: False)
    order = []
    _forked.in_parallel(lambda: order.append("here"), lambda: order.append("there"))
    assert order == ["here", "there"]


@pytest.mark.parametrize("failure", ["exception", "segfault"])
def test_a_failed_child_s_piece_runs_again_here(tmp_path, forking, failure):
    parent, there = os.getpid(), tmp_path / "there"

    def fails_in_the_child():
        if os.getpid() != parent:
            if failure == "segfault":
                os.kill(os.getpid(), signal.SIGSEGV)
            raise RuntimeError("the child's piece failed")
        writer(there)()

    _forked.in_parallel(lambda: None, fails_in_the_child)
    assert int(there.read_text()) == parent


def test_an_error_of_the_second_piece_is_raised_here(forking):
    def fails():
        raise ValueError("bad figure")

    with pytest.raises(ValueError, match="bad figure"):
        _forked.in_parallel(lambda: None, fails)


def test_the_child_is_killed_and_reaped_when_the_parent_stops(tmp_path, forking):
    started = tmp_path / "started"

    def hangs():
        writer(started)()
        time.sleep(600)

    def stops_once_the_child_runs():
        while not started.exists() or not started.read_text():
            time.sleep(0.01)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _forked.in_parallel(stops_once_the_child_runs, hangs)
    with pytest.raises(ProcessLookupError):  # killed and reaped: not even a zombie
        os.kill(int(started.read_text()), 0)


def test_the_child_runs_none_of_the_caller_s_finally_blocks(tmp_path, forking):
    log = tmp_path / "finally"
    try:
        _forked.in_parallel(lambda: None, lambda: None)
    finally:
        with log.open("a") as file:
            file.write(f"{os.getpid()}\n")
    assert log.read_text().split() == [str(os.getpid())]


# --- Ahead: a child that prepares while this process computes the job's input ---------------


def test_the_job_runs_in_the_child_after_its_preparation(tmp_path, forking):
    prepared, done = tmp_path / "prepared", tmp_path / "done"

    def job(data):
        assert data == {"input": [1, 2]}  # sent after the fork
        assert prepared.exists()
        writer(done)()

    with _forked.Ahead(writer(prepared), job) as ahead:
        data = {"input": [1, 2]}
        ahead.run(data)
    assert int(prepared.read_text()) == int(done.read_text()) not in (os.getpid(), 0)


def test_without_a_spare_cpu_the_job_runs_here(tmp_path, monkeypatch):
    monkeypatch.setattr(_forked, "a_cpu_is_idle", lambda: False)
    done = tmp_path / "done"
    with _forked.Ahead(lambda: None, lambda data: writer(done)()) as ahead:
        ahead.run(None)
    assert int(done.read_text()) == os.getpid()


@pytest.mark.parametrize("failure", ["job", "preparation", "segfault"])
def test_a_failed_child_s_job_runs_again_here(tmp_path, forking, failure):
    parent, done = os.getpid(), tmp_path / "done"

    def prepare():
        if failure == "preparation":
            raise ImportError("no matplotlib")

    def job(data):
        if os.getpid() != parent:
            if failure == "segfault":
                os.kill(os.getpid(), signal.SIGSEGV)
            raise RuntimeError("the child's job failed")
        writer(done)()

    with _forked.Ahead(prepare, job) as ahead:
        ahead.run(None)
    assert int(done.read_text()) == parent


def test_an_error_of_the_job_is_raised_here(forking):
    def fails(data):
        raise ValueError(f"bad figure {data}")

    with pytest.raises(ValueError, match="bad figure 7"), _forked.Ahead(lambda: None, fails) as a:
        a.run(7)


@pytest.mark.parametrize("when", ["preparing", "running"])
def test_the_child_is_killed_and_reaped_when_the_block_ends_early(tmp_path, forking, when):
    started = tmp_path / "started"

    def hangs(*data):
        writer(started)()
        time.sleep(600)

    def stop_once_the_child_runs():
        while not started.exists() or not started.read_text():
            time.sleep(0.01)
        raise KeyboardInterrupt

    prepare = hangs if when == "preparing" else (lambda: None)
    with pytest.raises(KeyboardInterrupt), _forked.Ahead(prepare, hangs) as ahead:
        if when == "running":  # a Ctrl-C while this process waits for the child
            threading.Thread(target=_interrupt_once, args=(started,), daemon=True).start()
            ahead.run(None)
        stop_once_the_child_runs()
    with pytest.raises(ProcessLookupError):  # killed and reaped: not even a zombie
        os.kill(int(started.read_text()), 0)


def _interrupt_once(started: Path) -> None:
    while not started.exists() or not started.read_text():
        time.sleep(0.01)
    signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)


def test_a_child_never_sent_a_job_ends_at_the_block_s_end(tmp_path, forking):
    ran = tmp_path / "ran"
    with _forked.Ahead(lambda: None, lambda data: writer(ran)()) as ahead:
        pid = ahead.pid
    assert pid is not None and not ran.exists()
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


@pytest.mark.parametrize("kind", ["in_parallel", "ahead"])
def test_a_ctrl_c_just_after_the_child_was_reaped_is_the_ctrl_c(forking, monkeypatch, kind):
    """The wait returned (the child reaped), then the signal's exception: no ESRCH instead."""
    waitpid = os.waitpid
    calls = []

    def reaped_then_interrupted(pid, options):
        calls.append(pid)
        result = waitpid(pid, options)
        if len(calls) == 1:
            raise KeyboardInterrupt
        return result

    monkeypatch.setattr(_forked.os, "waitpid", reaped_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        if kind == "in_parallel":
            _forked.in_parallel(lambda: None, lambda: None)
        else:
            with _forked.Ahead(lambda: None, lambda data: None) as ahead:
                ahead.run(None)
