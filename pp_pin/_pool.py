"""Worker processes for many runs (sweeps, the advisor): one task at a time each.

Unlike `concurrent.futures.ProcessPoolExecutor`, whose every pending task fails with
``BrokenProcessPool`` once one worker dies, a worker that dies here (a segmentation fault
in a native library, the OOM killer) costs only the task it was running: that task's
outcome is a `Crash` naming the signal, and a new worker takes the next task.

Workers ignore SIGINT (a Ctrl-C in a terminal reaches the whole process group): the
parent alone decides; a worker starts with SIGINT blocked, so that a Ctrl-C while it
imports prints nothing. A worker whose parent died (SIGKILL, the OOM killer) exits within
`ORPHAN_POLL` seconds, whatever it was doing. When the iteration ends, normally or not
(an exception, a signal, ``close()``), the tasks not started are dropped and every
worker is stopped and joined (SIGTERM, then SIGKILL after `STOP_TIMEOUT`): none outlives
the pool, none keeps the caller's pipes open.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from multiprocessing import resource_tracker
from multiprocessing.connection import wait
from typing import Any, NamedTuple

from ._signals import deferred

STOP_TIMEOUT = 5.0
"""How long a stopped worker has to exit before it is killed [s]."""
ORPHAN_POLL = 0.5
"""How often a worker checks that its parent is alive [s]."""


class Crash(NamedTuple):
    """A worker that died while running a task.

    Attributes:
        exitcode: The worker's exit code (negative: minus the signal that killed it).
    """

    exitcode: int

    def describe(self) -> str:
        """What happened, naming the signal, e.g. "killed by SIGSEGV (signal 11)"."""
        if self.exitcode < 0:
            try:
                name = signal.Signals(-self.exitcode).name
            except ValueError:
                name = "an unknown signal"
            return f"the worker process was killed by {name} (signal {-self.exitcode})"
        return f"the worker process exited with code {self.exitcode}"


def exit_with_parent(parent: int | None = None, code: int = 1) -> None:
    """End this process within `ORPHAN_POLL` seconds of its parent's death (even by SIGKILL).

    A thread watches the parent's pid (``parent``: the pid the parent gave, which holds even
    if it died while this process was starting; None: the current parent): an orphan is
    adopted by another process.
    """
    parent = os.getppid() if parent is None else parent

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(ORPHAN_POLL)
        os._exit(code)

    threading.Thread(target=watch, daemon=True).start()


def _serve(connection, function: Callable, initializer: Callable | None, parent: int) -> None:
    """A worker's loop: receive a task, send back its result, until None or end of pipe."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # blocked by `_Worker`
    exit_with_parent(parent)
    if initializer is not None:
        initializer()
    while True:
        try:
            task = connection.recv()
        except EOFError:  # the parent is gone
            return
        if task is None:
            return
        try:
            result = function(task)
        except Exception as exc:  # raised again in the parent, as concurrent.futures does
            result = _Raised(exc)
        try:
            connection.send(result)
        except Exception as exc:  # e.g. an exception that cannot be pickled
            connection.send(_Raised(RuntimeError(f"{type(exc).__name__}: {exc}")))


class _Raised(NamedTuple):
    exception: Exception


class _Worker:
    def __init__(self, context, function: Callable, initializer: Callable | None):
        self.connection, child = context.Pipe()
        self.process = context.Process(
            target=_serve, args=(child, function, initializer, os.getpid()), daemon=True
        )
        # the child inherits the blocked SIGINT: no KeyboardInterrupt while it imports. The
        # resource tracker first: starting it unblocks SIGINT (it restores no mask)
        resource_tracker.ensure_running()
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            self.process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        child.close()
        self.task: Any = None

    def stop(self, wait_first: bool) -> None:
        if wait_first:
            try:
                self.connection.send(None)
            except OSError:
                pass
            self.process.join(STOP_TIMEOUT)
        if self.process.exitcode is None:
            self.process.terminate()
            self.process.join(STOP_TIMEOUT)
        if self.process.exitcode is None:
            self.process.kill()
            self.process.join()
        self.connection.close()
        self.process.close()


def imap_unordered(
    function: Callable,
    tasks: Iterable,
    workers: int,
    initializer: Callable | None = None,
) -> Iterator[tuple[Any, Any]]:
    """(task, ``function(task)``) pairs in completion order, or (task, `Crash`).

    An exception that ``function`` raises is raised here (the other workers are stopped).

    Args:
        function: A picklable function (module level) of one argument.
        tasks: Picklable arguments.
        workers: Processes (spawned, not forked), at most one per task.
        initializer: Run once in each worker before its first task.
    """
    context = multiprocessing.get_context("spawn")
    pending = deque(tasks)
    pool: list[_Worker] = []
    finished = False
    try:
        pool = [_Worker(context, function, initializer) for _ in range(min(workers, len(pending)))]
        while True:
            for worker in pool:
                if worker.task is None and pending:
                    worker.task = pending.popleft()
                    try:
                        worker.connection.send(worker.task)
                    except OSError:  # died idle: its sentinel is ready below
                        pass
            busy = [w for w in pool if w.task is not None]
            if not busy:
                break
            ready = set(wait([w.connection for w in busy] + [w.process.sentinel for w in busy]))
            for worker in busy:
                if worker.connection in ready or worker.process.sentinel in ready:
                    task, outcome = _outcome(worker)
                    if isinstance(outcome, _Raised):
                        raise outcome.exception
                    if isinstance(outcome, Crash) or not worker.process.is_alive():
                        pool.remove(worker)
                        worker.stop(wait_first=False)
                        if pending:
                            pool.append(_Worker(context, function, initializer))
                    yield task, outcome
        finished = True
    finally:
        with deferred():  # a second Ctrl-C does not leave workers behind
            for worker in pool:
                worker.stop(wait_first=finished)


def _outcome(worker: _Worker) -> tuple[Any, Any]:
    """The worker's task and its result, or `Crash` if the worker died."""
    task, worker.task = worker.task, None
    try:
        if worker.connection.poll():
            return task, worker.connection.recv()
    except (EOFError, OSError):
        pass
    worker.process.join()
    return task, Crash(worker.process.exitcode)
