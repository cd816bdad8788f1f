"""``pp-pin view``: replay a result in the browser."""

from __future__ import annotations

import argparse
import sys

from .._signals import Terminated
from . import _arguments as arg
from ._common import EXIT_OK
from ._replay import add_replay_arguments, record


def _view(args: argparse.Namespace) -> int:
    import time

    from ..visualization import MeshcatServer

    recording = record(args)
    with MeshcatServer() as server:
        server.send(recording.commands)
        print(server.web_url, flush=True)
        print(
            "pp-pin: serving on 127.0.0.1 only; open the URL above (Ctrl-C stops)",
            file=sys.stderr,
            flush=True,
        )
        try:
            if args.duration is None:
                while True:
                    time.sleep(1.0)
            else:
                time.sleep(args.duration)
        except (KeyboardInterrupt, Terminated):  # the ways to stop serving: exit 0
            pass
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    view = commands.add_parser(
        "view",
        help="replay a result in the browser (local meshcat server)",
        description="Replay a result with meshcat: robot, plane, desired path, tip trace "
        "and force arrow, with a time slider. Starts a meshcat server on 127.0.0.1, prints "
        "its URL and serves until Ctrl-C, SIGTERM or SIGHUP (or --duration), exit code 0; the "
        "server stops with it (and by itself if pp-pin view is killed).",
    )
    add_replay_arguments(view)
    view.add_argument(
        "--duration",
        type=arg.duration(0, 1e7),
        help="serve this long [s] (or with a unit: 30s, 500ms) and exit (default: until "
        "Ctrl-C, SIGTERM or SIGHUP)",
    )
    view.set_defaults(handler=_view)
