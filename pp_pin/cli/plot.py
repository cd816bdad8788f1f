"""``pp-pin plot``: the figures of a result directory."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import _arguments as arg
from ._common import EXIT_OK, add_force_option


def _plot(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from ..exceptions import ResultDirectoryError
    from ..plotting import FIGURES, plot_result
    from ..simulation import SimulationResult

    directory = Path(args.result)
    if not directory.is_dir():
        raise ResultDirectoryError(f"{directory} is not a directory (write one with `pp-pin run`)")
    result = SimulationResult.load(directory)  # a reader's message first, for a reader
    output = OutputDirectory(args.out or directory, args.force, kind="figures")
    with output.claimed(FIGURES):
        with output.transaction(replaces=FIGURES) as staging:  # the other files stay
            names = [path.name for path in plot_result(result, staging, parallel=True)]
    for name in names:
        print(output.path / name)
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    plot = commands.add_parser(
        "plot",
        help="draw the figures of a result directory",
        description="Draw Figs 4-7 of a result written by `run`.",
    )
    plot.add_argument("result", help="directory holding result.npz and metrics.json")
    plot.add_argument("--out", type=arg.path, help="where to write the PNGs (default: RESULT)")
    add_force_option(plot)
    plot.set_defaults(
        handler=_plot,
        imports=lambda args: ("pp_pin.plotting", "matplotlib.figure", "pp_pin.simulation"),
    )
