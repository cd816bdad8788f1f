"""Shared pieces of the commands: exit codes, logging, overrides, written files."""

from __future__ import annotations

import argparse
import logging
import os
import re
import stat
import sys
from pathlib import Path

from . import _arguments as arg

EXIT_OK, EXIT_RUN_FAILED, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3
"""Exit codes: done; the run (or some runs of a sweep) did not hold; bad input; a bug.

A run's exit code is its verdict's (`pp_pin.simulation.verdict.exit_code`: 0 or 1). A
command stopped by a signal exits with 128 + its number (130 for Ctrl-C, 143 for SIGTERM).
"""


class Prefixed(logging.Formatter):
    """``warning: message`` (the level in lower case, then the message), on one line.

    A Python warning (``path:line: Category: message`` and its source line) becomes
    ``warning: Category: message (file.py:line)``.
    """

    _PYTHON_WARNING = re.compile(r"(?s)^(?P<path>.*?):(?P<line>\d+): (?P<text>\w+: .*?)\n")

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage()
        found = self._PYTHON_WARNING.match(text) if record.name == "py.warnings" else None
        if found:
            text = f"{found['text']} ({Path(found['path']).name}:{found['line']})"
        return f"{record.levelname.lower()}: " + re.sub(r"\s*\n\s*", " ", text.strip())


def configure_logging() -> logging.Handler:
    """Library warnings (pp_pin's and Python's ``warnings``) on stderr as ``warning: ...``."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(Prefixed())
    handler.setLevel(logging.WARNING)
    logging.captureWarnings(True)
    for name in ("pp_pin", "py.warnings"):
        logging.getLogger(name).addHandler(handler)
    return handler


def simulation_overrides(args: argparse.Namespace, keys=("horizon", "rtol", "atol")) -> dict:
    """The ``--set`` overrides and the ``--horizon``-style flags as dotted scenario keys."""
    found = overrides(getattr(args, "set", None))
    for key in keys:
        if getattr(args, key, None) is not None:
            found[f"simulation.{key}"] = getattr(args, key)
    return found


def overrides(texts: list[str] | None) -> dict:
    from ..scenario import parse_override

    return dict(parse_override(text) for text in texts or ())


def is_device(path: Path) -> bool:
    """Whether ``path`` is something other than a regular file that exists (a device, a pipe)."""
    target = Path(os.path.realpath(path))
    return target.exists() and not target.is_dir() and not stat.S_ISREG(target.stat().st_mode)


def write_file(path: Path, text: str) -> None:
    """Write a file the user named (``-o``, ``--out FILE``); refuse a directory.

    A regular file (or a link to one) is written atomically, to a temporary name renamed;
    a device or a pipe (``/dev/null``, ``/dev/stdout``) is written to, never replaced. A
    file a pp-pin output directory lists (a result's, its manifest) is refused: writing
    it would break that directory.
    """
    from .._manifest import belongs_to, write_atomically
    from ..exceptions import ResultDirectoryError

    target = Path(os.path.realpath(path))
    if target.is_dir():
        raise ResultDirectoryError(f"{path} is a directory; give a file name")
    owner = belongs_to(target)
    if owner is not None:
        raise ResultDirectoryError(
            f"{path} is part of the pp-pin output in {owner} (its manifest.json lists it): "
            "writing it would break that directory; give a file outside it"
        )
    if is_device(target):
        with target.open("w") as handle:
            handle.write(text)
        return
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ResultDirectoryError(f"cannot create {target.parent}: {exc.strerror}") from None
    write_atomically(target, text.encode())


HORIZON = arg.duration(0)


WORKERS = arg.integer(1, arg.MAX_WORKERS)


SAMPLES = arg.integer(1, arg.MAX_COUNT)


def add_force_option(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--force",
        action="store_true",
        help="overwrite files of the same name in the output directory that pp-pin did not "
        "write (files it wrote are always replaced)",
    )


def say(text: str) -> None:
    """One line on stderr, prefixed ``pp-pin: ``."""
    print("pp-pin: " + re.sub(r"\s*\n\s*", " ", text.strip()), file=sys.stderr, flush=True)
