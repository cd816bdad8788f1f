"""What ``view`` and ``export-html`` share: a result's recorded scene."""

from __future__ import annotations

import argparse

from . import _arguments as arg


def record(args: argparse.Namespace):
    """The result's scene recorded for meshcat (`pp_pin.visualization.record_scene`)."""
    from ..visualization import load_replay, record_scene

    return record_scene(load_replay(args.result, args.geometry), args.fps)


def add_replay_arguments(command: argparse.ArgumentParser) -> None:
    command.add_argument("result", help="directory written by `pp-pin run`")
    command.add_argument(
        "--geometry",
        choices=("visual", "collision"),
        default="visual",
        help="the URDF's visual meshes, or its collision geometry (smaller; default: visual)",
    )
    command.add_argument(
        "--fps",
        type=arg.number(0, 1000),
        default=30.0,
        help="animation frames per simulated second, up to 1000 (default: 30)",
    )
