"""Two pieces of work at once: one here, one in a forked copy of this process.

For CPU-bound Python work whose inputs are already in memory (the figures of a run): a
fork shares them without pickling and pays no second start-up, unlike a spawned worker
(`pp_pin._pool`). The child writes its own output (files) and reports only its exit code.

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
import signal
import sys
import warnings
from collections.abc import Callable

from ._signals import STOP_SIGNALS, deferred


def can_fork() -> bool:
    """Whether `in_parallel` runs its work in two processes: on Linux, with a CPU to spare.

    A CPU is spared when the load average (the processes running or waiting to run, this
    one included) is at most the CPUs this process may use less one. On a busy machine a
    second process only adds the cost of the fork (each process copies the memory pages it
    writes) and of its own warm-up: ~15 % more CPU time for no shorter wall time.
    """
    if sys.platform != "linux":
        return False
    return os.getloadavg()[0] <= len(os.sched_getaffinity(0)) - 1


def in_parallel(here: Callable[[], None], there: Callable[[], None]) -> None:
    """Run ``here`` in this process while a forked child runs ``there``; return when both end.

    Where `can_fork` is false both run here, one after the other. If the child does not
    end cleanly (an exception, a crash, a signal), ``there`` runs again here, so that its
    error, if it has one, is raised in this process with its traceback.
    """
    if not can_fork():
        here()
        there()
        return
    sys.stdout.flush()  # else the child's copy of the buffers would write them again
    sys.stderr.flush()
    gc.freeze()  # no collection in either process touches (and copies) the shared objects
    try:
        with warnings.catch_warnings():
            # Python ≥ 3.12 warns about fork with threads (numpy's BLAS pool): the child
            # runs only ``there`` and ends with os._exit; OpenBLAS re-creates its pool
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
    except BaseException:
        gc.unfreeze()
        raise
    if pid == 0:  # the child
        code = 1
        try:
            for signum in STOP_SIGNALS:
                signal.signal(signum, signal.SIG_DFL)
            there()
            code = 0
        except BaseException:  # reported by ``there``'s run in the parent
            pass
        finally:
            with contextlib.suppress(BaseException):  # a closed pipe, a second signal
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(code)
    finished = False
    try:
        here()
        _, status = os.waitpid(pid, 0)
        finished = True
    finally:
        if not finished:
            with deferred():  # a second Ctrl-C does not leave the child behind
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
        gc.unfreeze()
    if os.waitstatus_to_exitcode(status) != 0:
        there()
