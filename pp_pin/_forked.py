"""Work in a forked copy of this process: two pieces at once, or a job got ready ahead.

`in_parallel`: for CPU-bound Python work whose inputs are already in memory (the figures of
a result): a fork shares them without pickling and pays no second start-up, unlike a
spawned worker (`pp_pin._pool`). `Ahead`: a child forked before the inputs exist, which
prepares (imports what its job needs) while this process computes them, then runs the job
on what it is sent (the figures of a run, while the run simulates). A child writes its own
output (files) and reports only its exit code.

The child never returns into the caller's code: whatever happens in it — success, an
exception, a signal turned into one — it ends with ``os._exit``, so that no ``finally``
block, context manager or ``atexit`` hook of the parent (removing a half-written result
directory, say) runs twice. A Ctrl-C reaches both processes (one process group); the child
dies of it silently, the parent stops as it always does. When the parent stops for any
reason while the child works, it kills and reaps the child first: no child outlives the call.
"""

from __future__ import annotations

import contextlib
import gc
import os
import pickle
import signal
import sys
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from ._signals import STOP_SIGNALS, deferred

LOADAVG = Path("/proc/loadavg")
"""The kernel's load: "0.52 0.58 0.59 2/137 22123" (2 of 137 processes running now)."""


def a_cpu_is_idle() -> bool:
    """Whether `in_parallel` forks: on Linux, when a CPU would be left for the child.

    That is when fewer processes are running or ready to run right now (the kernel's count
    in /proc/loadavg, this one included) than this process may use CPUs. On a busy machine
    a second process only adds the cost of the fork (each process copies the memory pages
    it writes) and of its own warm-up, ~10 % more CPU time, and shortens nothing.
    """
    if sys.platform != "linux":
        return False
    try:
        running = int(LOADAVG.read_text().split()[3].split("/")[0])
    except (OSError, IndexError, ValueError):  # no /proc (a container), another format
        return False
    return running < len(os.sched_getaffinity(0))


def in_parallel(here: Callable[[], None], there: Callable[[], None]) -> None:
    """Run ``here`` in this process while a forked child runs ``there``; return when both end.

    Where `a_cpu_is_idle` is false both run here, one after the other. If the child does not
    end cleanly (an exception, a crash, a signal), ``there`` runs again here, so that its
    error, if it has one, is raised in this process with its traceback.
    """
    if not a_cpu_is_idle():
        here()
        there()
        return
    pid = _fork()
    if pid == 0:
        _child(there)
    finished = False
    try:
        here()
        _, status = os.waitpid(pid, 0)
        finished = True
    finally:
        if not finished:
            _kill_and_reap(pid)
        gc.unfreeze()
    if os.waitstatus_to_exitcode(status) != 0:
        there()


class Ahead:
    """A forked child that gets ready while this process computes the job's input.

    Used as ``with Ahead(prepare, job) as ahead: ... ahead.run(data)``. On entering the block,
    when `a_cpu_is_idle`, a child is forked and runs ``prepare()`` (imports, say) while this
    process goes on. `run` sends it ``data`` (pickled) and waits while it runs
    ``job(data)``. Without a child (a busy machine, no fork), `run` runs ``job(data)`` here;
    if the child does not end cleanly, ``job(data)`` runs again here, so that its error, if
    it has one, is raised in this process with its traceback. Leaving the block without
    `run` (an exception, a signal) kills and reaps the child.
    """

    def __init__(self, prepare: Callable[[], None], job: Callable[[Any], None]):
        self.prepare, self.job = prepare, job
        self.pid: int | None = None  # the child, until it is reaped
        self.pipe: int | None = None  # the write end of the child's input
        self.forked = False  # `_fork` froze the objects: unfrozen at the block's end

    def __enter__(self) -> Ahead:
        if not a_cpu_is_idle():
            return self
        read, write = os.pipe()
        try:
            pid = _fork()
        except BaseException:
            os.close(read)
            os.close(write)
            raise
        if pid == 0:
            os.close(write)
            _child(lambda: self._prepare_then_run(read))
        os.close(read)
        self.pid, self.pipe, self.forked = pid, write, True
        return self

    def _prepare_then_run(self, read: int) -> None:
        self.prepare()
        with os.fdopen(read, "rb") as pipe:
            data = pipe.read()
        if data:  # nothing: the parent closed the pipe without a job
            self.job(pickle.loads(data))

    def run(self, data: Any) -> None:
        """Run ``job(data)``: in the child if there is one (waiting for it), else here."""
        if self.pid is None:
            self.job(data)
            return
        try:
            with os.fdopen(self._take_pipe(), "wb") as pipe:
                pipe.write(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
        except BrokenPipeError:  # the child died: its exit status says how
            pass
        _, status = os.waitpid(self.pid, 0)
        self.pid = None
        if os.waitstatus_to_exitcode(status) != 0:
            self.job(data)

    def _take_pipe(self) -> int:
        pipe, self.pipe = self.pipe, None
        return pipe

    def __exit__(self, *exc) -> None:
        if self.pipe is not None:  # never sent a job
            os.close(self._take_pipe())
        if self.pid is not None:  # a job never sent, or the wait for it cut short
            _kill_and_reap(self.pid)
            self.pid = None
        if self.forked:
            gc.unfreeze()
            self.forked = False


def _fork() -> int:
    """`os.fork`, the output buffers flushed and the objects frozen (the parent unfreezes)."""
    sys.stdout.flush()  # else the child's copy of the buffers would write them again
    sys.stderr.flush()
    gc.freeze()  # no collection in either process touches (and copies) the shared objects
    try:
        with warnings.catch_warnings():
            # Python ≥ 3.12 warns about fork with threads (numpy's BLAS pool): the child
            # runs only its piece and ends with os._exit; OpenBLAS re-creates its pool
            warnings.simplefilter("ignore", DeprecationWarning)
            return os.fork()
    except BaseException:
        gc.unfreeze()
        raise


def _child(work: Callable[[], None]) -> NoReturn:
    """In a forked child: ``work()`` with the stop signals at their default, then exit.

    The exit code is 0 if ``work`` returned, 1 if it raised (the parent runs it again).
    """
    code = 1
    try:
        for signum in STOP_SIGNALS:
            signal.signal(signum, signal.SIG_DFL)
        work()
        code = 0
    except BaseException:  # reported by the work's run in the parent
        pass
    finally:
        with contextlib.suppress(BaseException):  # a closed pipe, a second signal
            sys.stdout.flush()
            sys.stderr.flush()
        os._exit(code)


def _kill_and_reap(pid: int) -> None:
    """Kill and reap the child, unless a wait that a signal then cut short reaped it."""
    with deferred():  # a second Ctrl-C does not leave the child behind
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)
