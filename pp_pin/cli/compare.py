"""``pp-pin compare``: the PPC and the baselines on one scenario, one table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import EXIT_OK, HORIZON, add_force_option, simulation_overrides


def _compare(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from .._progress import Progress
    from ..comparison import CONTROLLERS, compare, terminal_table, with_stiffness_scale, write_table
    from ..comparison_plot import plot_comparison
    from ..exceptions import UsageError
    from ..scenario import load_scenario

    scenario = load_scenario(args.scenario, simulation_overrides(args, ("horizon",)))
    if args.stiffness_scale != 1.0:
        scenario = with_stiffness_scale(scenario, args.stiffness_scale)
    try:
        controllers = arg.names(CONTROLLERS)(args.controllers)
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"--controllers: {exc}") from None
    out = Path(args.out)
    output = OutputDirectory(out, args.force, kind="compare")
    with output.claimed((*_comparison_files(args.format), *controllers)):
        bars: list[Progress] = []

        def progress(kind: str) -> Progress:
            for bar in bars:  # one bar at a time (rich draws one live display)
                bar.close()
            bars.append(Progress(f"{scenario.name}/{kind}", scenario.simulation.horizon))
            return bars[-1]

        try:
            runs = compare(scenario, controllers, progress)
        finally:
            for bar in bars:
                bar.close()
        rows = [row for row, _, _ in runs]
        title = (
            f"{scenario.name}, contact stiffness x{args.stiffness_scale:g}, "
            f"horizon {scenario.simulation.horizon:g} s"
        )
        with output.transaction() as staging:  # the table, the plot and a run per controller
            for row, result, _ in runs:
                result.save(staging / row["controller"])
            names = [write_table(rows, staging, fmt, title).name for fmt in args.format]
            names.append(plot_comparison(runs, staging / "comparison.png", title).name)
    print(terminal_table(rows, title), end="")
    for name in names:
        print(f"wrote {out / name}", file=sys.stderr)
    return EXIT_OK


def _comparison_files(formats: list[str]) -> list[str]:
    """The files `pp-pin compare` writes in its directory for the table ``formats``."""
    suffix = {"markdown": "md", "csv": "csv", "json": "json"}
    return [*(f"comparison.{suffix[fmt]}" for fmt in formats), "comparison.png"]


def _formats(text: str) -> list[str]:
    from ..comparison import FORMATS

    formats = [f.strip() for f in text.split(",") if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise argparse.ArgumentTypeError(
            f"expected formats among {', '.join(FORMATS)}, got {text!r}"
        )
    return formats


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    comparison = commands.add_parser(
        "compare",
        help="run the PPC and baseline controllers on a scenario and tabulate them",
        description="Run each controller on the scenario (same task, plant and initial "
        "state); print the main columns, write the full table (DIR/comparison.md and "
        ".csv, or --format), DIR/comparison.png and each run's result files in "
        "DIR/CONTROLLER/. "
        "Exit code 0 once they are written: each run's status is in the table.",
    )
    comparison.add_argument("scenario", help="bundled scenario name or TOML file (type = 'ppc')")
    comparison.add_argument(
        "--controllers",
        default="ppc,pd_pi,impedance",
        help="comma-separated controller types (default: ppc,pd_pi,impedance)",
    )
    comparison.add_argument(
        "--stiffness-scale",
        type=arg.number(0),
        default=1.0,
        help="multiply the contact stiffness k by this factor (default 1)",
    )
    comparison.add_argument("--horizon", type=HORIZON, help="override the simulated time [s]")
    comparison.add_argument("--out", required=True, type=arg.path, help="output directory")
    add_force_option(comparison)
    comparison.add_argument(
        "--format",
        type=_formats,
        default=["markdown", "csv"],
        help="formats of the full table in DIR, comma-separated: markdown (comparison.md), "
        "csv, json (default: markdown,csv); the terminal shows its main columns",
    )
    comparison.set_defaults(
        handler=_compare,
        imports=lambda args: ("pp_pin.comparison", "pp_pin.comparison_plot", "pp_pin.scenario"),
    )
