"""``pp-pin twin``: a robot log's simulated twin and the overlay of both."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import EXIT_OK, add_force_option

OVERLAY = "twin.png"


def _twin(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from ..deployment import plot_twin, simulated_twin
    from ..deployment.twin import twin_summary
    from ..exceptions import ResultDirectoryError
    from ..simulation import SimulationResult
    from ..simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE

    directory = Path(args.log)
    if not directory.is_dir():
        raise ResultDirectoryError(f"{directory} is not a directory (write one with `deploy`)")
    log = SimulationResult.load(directory)
    output = OutputDirectory(args.out, args.force, kind="run")
    with output.claimed((RESULT_FILE, METRICS_FILE, SCENARIO_FILE, OVERLAY)):
        twin = simulated_twin(log)
        with output.transaction() as staging:
            twin.write(staging)
            plot_twin(log, twin, staging / OVERLAY)
    print(json.dumps(twin_summary(log, twin), indent=2))
    print(f"wrote {output.path}", file=sys.stderr)
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    twin = commands.add_parser(
        "twin",
        help="simulate a robot log's twin and overlay both",
        description="Run the scenario of a `pp-pin deploy` log (the plane where the approach "
        "found it, q0 at the contact) in pp_pin's simulator; write its result and twin.png "
        "(the robot's task over the twin's: errors, envelopes, force) into DIR, and print "
        "both runs' headline metrics and the largest force gap [N] as JSON.",
    )
    twin.add_argument("log", help="a directory written by `pp-pin deploy`")
    twin.add_argument("--out", required=True, type=arg.path, help="output directory")
    add_force_option(twin)
    twin.set_defaults(
        handler=_twin, imports=lambda args: ("pp_pin.deployment", "pp_pin.simulation")
    )
