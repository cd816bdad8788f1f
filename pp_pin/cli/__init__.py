"""The pp-pin command line: run scenarios, list them, plot results.

One module per command (its parser and its handler together); this module puts them
under one parser and runs the chosen one with the errors and signals handled once.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import importlib
import logging
import os
import re
import signal
import sys
from typing import NoReturn

from .._signals import (
    Terminated,
    exit_at_once,
    exit_at_once_from_the_start,
    exit_code,
    signal_name,
    terminate_as_exception,
)

if os.path.basename(sys.argv[0]) == "pp-pin" or sys.argv[0] == "-m":
    # the program (its script, or ``python -m pp_pin.cli`` while the package loads), not a
    # caller that imports this module: a signal from here on is one line too
    exit_at_once_from_the_start()
from ..exceptions import PPPinError
from . import (
    advise,
    check,
    compare,
    deploy,
    export_html,
    listing,
    plot,
    robot,
    run,
    schema,
    sweep,
    tune,
    twin,
    view,
)
from ._common import EXIT_INTERNAL, EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE, configure_logging, say

__all__ = ["EXIT_INTERNAL", "EXIT_OK", "EXIT_RUN_FAILED", "EXIT_USAGE", "main", "parser"]

COMMANDS = (
    run, listing, robot, check, plot, compare, view, export_html, sweep, advise, schema, tune,
    deploy, twin,
)  # fmt: skip
"""The command modules, in the order ``pp-pin --help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """argparse, with the nearest valid names after an invalid choice ("did you mean")."""

    def error(self, message: str):
        found = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if found:
            choices = re.findall(r"'([^']*)'", found[2])
            close = difflib.get_close_matches(found[1], choices, n=3)
            if close:
                message += f"; did you mean {' or '.join(repr(c) for c in close)}?"
        super().error(message)


class _Version(argparse.Action):
    """``--version``: the installed version, looked up only when asked for (it is slow)."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, help="print the version and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        from .. import __version__

        print(f"pp-pin {__version__}")
        parser.exit()


def parser() -> argparse.ArgumentParser:
    """The argument parser of ``pp-pin``."""
    top = _Parser(prog="pp-pin", description=__doc__.splitlines()[0])
    top.add_argument("--version", action=_Version)
    commands = top.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(commands)
    top.set_defaults(imports=lambda args: ())
    return top


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``pp-pin``; returns the exit code (see `EXIT_OK` and below).

    Every error ends as one line on stderr: ``pp-pin: error: ...`` (exit 2) for bad input,
    ``pp-pin: stopped by SIGNAL`` (128 + its number) for Ctrl-C, SIGTERM or SIGHUP, and,
    as the last resort, ``pp-pin: internal error: ...`` (exit 3) for an exception that is
    a bug (``PP_PIN_TRACEBACK=1`` shows its traceback).
    """
    handler = configure_logging()
    # a path given in bytes that are not UTF-8 is printed back as those bytes
    for stream in (sys.stdout, sys.stderr):
        if stream is sys.__stdout__ or stream is sys.__stderr__:  # not a caller's own stream
            stream.reconfigure(errors="surrogateescape")
    if argv is not None:  # a caller's: it goes on
        return _run_command(argv, handler)
    try:
        code = _run_command(None, handler)
    except SystemExit as exited:  # argparse's --help, --version and usage errors
        code = exited.code if isinstance(exited.code, int) else int(exited.code is not None)
    _exit(code)


def _exit(code: int) -> NoReturn:
    """End the program's run now, its output flushed, without the interpreter's teardown.

    The teardown (≈ 0.16 s with matplotlib and Pinocchio loaded) restores the default signal
    dispositions first: a signal then would end the process without a word, after the
    command had said how it ended. Nothing of pp-pin's is left to close by now.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe, a closed stream
            stream.flush()
    os._exit(code)


def _run_command(argv: list[str] | None, handler) -> int:
    with terminate_as_exception():
        try:
            with exit_at_once():  # nothing to clean up until the command's modules are loaded
                args = parser().parse_args(argv)
                for module in args.imports(args):
                    importlib.import_module(module)
            if getattr(args, "argv", 0) is None:
                args.argv = list(sys.argv[2:] if argv is None else argv[1:])
            code = args.handler(args)
            sys.stdout.flush()  # here, so that a closed pipe is handled below
            return code
        except (KeyboardInterrupt, Terminated) as stop:
            say(f"stopped by {signal_name(stop)}")
            return exit_code(stop)
        except PPPinError as exc:
            say(f"error: {exc}")
            return EXIT_USAGE
        except BrokenPipeError:  # stdout closed by the reader (`pp-pin list | head -1`)
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + signal.SIGPIPE  # as if SIGPIPE had ended it, without a message
        except OSError as exc:
            say(f"error: {exc}")
            return EXIT_USAGE
        except Exception as exc:  # the last resort: a bug, still no traceback
            if os.environ.get("PP_PIN_TRACEBACK"):
                raise
            say(
                f"internal error: {type(exc).__name__}: {exc} (a bug in pp-pin: please report "
                "it with the command that caused it; PP_PIN_TRACEBACK=1 shows the traceback)"
            )
            return EXIT_INTERNAL
        finally:
            for name in ("pp_pin", "py.warnings"):
                logging.getLogger(name).removeHandler(handler)
            logging.captureWarnings(False)
