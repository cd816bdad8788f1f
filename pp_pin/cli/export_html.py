"""``pp-pin export-html``: one HTML file that replays a result offline."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import EXIT_OK, write_file
from ._replay import add_replay_arguments, record


def _export_html(args: argparse.Namespace) -> int:
    from ..visualization import static_html

    recording = record(args)
    name = Path(args.result).resolve().name
    write_file(args.out, static_html(recording.commands, f"pp_pin: {name}"))
    print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.2f} MB)", file=sys.stderr)
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    export = commands.add_parser(
        "export-html",
        help="write one self-contained HTML file that replays a result offline",
        description="Write one HTML file (viewer and scene inside, no server, no internet) "
        "that replays a result written by `run`.",
    )
    add_replay_arguments(export)
    export.add_argument("-o", "--out", required=True, type=arg.path, help="the HTML file to write")
    export.set_defaults(
        handler=_export_html, imports=lambda args: ("pp_pin.visualization", "pinocchio.visualize")
    )
