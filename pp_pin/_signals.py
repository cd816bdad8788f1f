"""Signals as exceptions, and short sections that no signal interrupts.

``pp-pin`` turns SIGTERM and SIGHUP into `Terminated` (as Python turns SIGINT into
`KeyboardInterrupt`), so that ``finally`` blocks and context managers run: a meshcat server
is stopped, a sweep's workers are stopped and its table written, a half-written result
directory is removed. A stop is remembered: if code that catches every exception swallows
it, the next `raise_if_stopped` (a long loop's every step) raises it again.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""The signals that stop ``pp-pin`` cleanly; `deferred` holds them back."""


class Terminated(BaseException):
    """The process received SIGTERM or SIGHUP (a BaseException, like KeyboardInterrupt).

    Attributes:
        signum: The signal number.
    """

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


def exit_code(stop: BaseException) -> int:
    """The exit code of a process stopped by ``stop`` (a `Terminated` or a KeyboardInterrupt)."""
    return 128 + (stop.signum if isinstance(stop, Terminated) else signal.SIGINT)


def signal_name(stop: BaseException) -> str:
    """``"SIGINT"`` for a KeyboardInterrupt, else the name of the `Terminated`'s signal."""
    return signal.Signals(stop.signum if isinstance(stop, Terminated) else signal.SIGINT).name


def _not_ignored() -> list[int]:
    """The stop signals this process does not ignore: pp-pin leaves an ignored one ignored.

    ``nohup`` ignores SIGHUP, a shell's background job SIGINT.
    """
    return [s for s in STOP_SIGNALS if signal.getsignal(s) is not signal.SIG_IGN]


_raised: list[int] = []
"""The stop signals `terminate_as_exception`'s handlers turned into an exception."""


def _stop(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _raise_stop(signum: int, _frame) -> None:
    _raised.append(signum)
    raise _stop(signum)


def raise_if_stopped() -> None:
    """Raise again a stop that a signal raised and that did not end the command.

    Code that catches every exception and goes on (the start-up code of a module being
    imported, say: numpy.random's did) swallows the exception a signal raises there; a
    long loop calls this (each progress update), so that the command stops all the same.
    Outside `terminate_as_exception` it does nothing.
    """
    if _raised:
        raise _stop(_raised[0])


def handled(stop: BaseException) -> None:
    """Say that the caller handles ``stop`` (it saves what it must, then raises it again).

    `raise_if_stopped` no longer raises it: the handler's own writing (a sweep's finished
    rows, a deployment's log) is not cut short by the stop it is handling.
    """
    if isinstance(stop, (KeyboardInterrupt, Terminated)):
        _raised.clear()


@contextlib.contextmanager
def terminate_as_exception() -> Iterator[None]:
    """Within the block, stop signals raise an exception in the main thread.

    SIGTERM and SIGHUP raise `Terminated`, SIGINT KeyboardInterrupt (an ignored one stays
    ignored); `raise_if_stopped` raises the first of them again.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise_stop) for s in _not_ignored()}
    _raised.clear()
    hook = sys.unraisablehook

    def quiet_stop(unraisable) -> None:
        # a stop raised where Python cannot raise it (a weakref callback of the import
        # machinery, a finalizer) prints nothing: the next `raise_if_stopped` raises it
        if not (isinstance(unraisable.exc_value, (KeyboardInterrupt, Terminated)) and _raised):
            hook(unraisable)

    sys.unraisablehook = quiet_stop
    try:
        yield
    finally:
        sys.unraisablehook = hook
        _raised.clear()
        for signum, handler in previous.items():
            signal.signal(signum, handler)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP back during the block; the first arrives when it ends.

    For short sections that must not be cut in two (renaming a result's files into place and
    writing its manifest). The signal is recorded by a Python handler, not masked: a
    process-directed signal may be delivered to any thread, which a mask cannot cover. In
    a thread other than the main one (where handlers cannot be set) nothing is held back.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    hold = lambda signum, _: pending.append(signum)  # noqa: E731
    previous = {s: signal.signal(s, hold) for s in _not_ignored()}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
        if pending:
            signal.raise_signal(pending[0])  # to the handler in force again


def _exit_now(signum: int, _frame) -> None:
    os.write(2, f"pp-pin: stopped by {signal.Signals(signum).name}\n".encode())
    os._exit(128 + signum)


@contextlib.contextmanager
def exit_at_once() -> Iterator[None]:
    """Within the block, SIGINT, SIGTERM and SIGHUP end the process at once: one line, 128 + n.

    For a command's start, while its modules load and before it has anything to clean up.
    An exception a signal raises there can be lost: Python only reports one raised in a
    callback of its import machinery (a module lock's), and goes on.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _exit_now) for s in _not_ignored()}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)


def exit_at_once_from_the_start() -> None:
    """From now on SIGINT, SIGTERM and SIGHUP end the process at once: one line, 128 + n.

    For the ``pp-pin`` program, as its first module loads, so that a signal before its
    command starts (`exit_at_once`, then `terminate_as_exception`) is that line too. An
    ignored one stays ignored.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    for signum in _not_ignored():
        signal.signal(signum, _exit_now)
