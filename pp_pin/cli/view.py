"""``pp-pin view``: replay a result in the browser."""

from __future__ import annotations

import argparse
import sys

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
        if args.duration is None:
            while True:  # until a signal: 128 + its number, the server stopped
                time.sleep(1.0)
        time.sleep(args.duration)
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    view = commands.add_parser(
        "view",
        help="replay a result in the browser (local meshcat server)",
        description="Replay a result with meshcat: robot, plane, desired path, tip trace "
        "and force arrow, with a time slider. Starts a meshcat server on 127.0.0.1, prints "
        "its URL and serves until Ctrl-C, SIGTERM or SIGHUP (exit code 128 + the signal: 130 for "
        "Ctrl-C) or for --duration (exit code 0); the server stops with it (and by itself if "
        "pp-pin view is killed).",
    )
    add_replay_arguments(view)
    view.add_argument(
        "--duration",
        type=arg.duration(0, 1e7),
        help="serve this long [s] (or with a unit: 30s, 500ms) and exit (default: until "
        "Ctrl-C, SIGTERM or SIGHUP)",
    )
    # loaded while a signal ends pp-pin at once: trimesh (through pinocchio.visualize)
    # swallows a KeyboardInterrupt raised while it imports
    view.set_defaults(
        handler=_view, imports=lambda args: ("pp_pin.visualization", "pinocchio.visualize")
    )
