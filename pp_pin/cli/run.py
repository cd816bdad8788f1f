"""``pp-pin run``: simulate a scenario and write its result files."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import HORIZON, add_force_option, simulation_overrides


def _run(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from .._progress import Progress
    from ..plotting import FIGURES
    from ..scenario import load_scenario, run_scenario
    from ..simulation import verdict
    from ..simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE

    output = OutputDirectory(args.out, args.force)
    with output.claimed((RESULT_FILE, METRICS_FILE, SCENARIO_FILE, *FIGURES)):
        scenario = load_scenario(args.scenario, simulation_overrides(args))
        progress = Progress(scenario.name, scenario.simulation.horizon)
        try:
            result = run_scenario(scenario, progress)
        finally:
            progress.close()
        result.metrics["scenario_file"] = str(_scenario_file(args.scenario))
        with output.transaction() as staging:  # complete, or nothing (see pp_pin._output_dir)
            result.write(staging)  # with scenario.toml: the scenario as run
            if not args.no_figures:
                from ..plotting import plot_result

                plot_result(result, staging, parallel=True)
    out = output.path
    m = result.metrics
    summary = {
        k: m.get(k)
        for k in (
            "status",
            "t_end",
            "inside_envelope",
            "first_violation",
            "limit_crossings",
            "contact_lost",
            "min_normal_force",
            "steady_state_error",
            "wall_time_s",
            "n_rhs",
        )
    }
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}", file=sys.stderr)
    return verdict.exit_code(m)  # the verdict's warning line said why when it is not 0


def _scenario_file(source: str) -> Path:
    """The TOML file `load_scenario` read for ``source`` (a path or a bundled name)."""
    from .._resources import scenario_dir

    path = Path(source)
    return (path if path.is_file() else scenario_dir() / f"{source}.toml").resolve()


RUN_IMPORTS = ("pp_pin.scenario", "pp_pin.simulation", "pp_pin._output_dir", "matplotlib.figure")
"""What ``run`` loads before it starts (``matplotlib`` only for its figures)."""


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    run = commands.add_parser(
        "run",
        help="simulate a scenario and write its result files",
        description="Simulate a scenario; write DIR/result.npz, DIR/metrics.json, "
        "DIR/scenario.toml (the scenario as run) and the figures, then DIR/manifest.json (the "
        "directory is complete). Prints the run's headline metrics (status, t_end, "
        "envelope, limits, contact, steady-state errors, wall time) as JSON on stdout, "
        "progress and `wrote DIR` on stderr. Exit code 0 when the run finished (every "
        "envelope held, contact kept, the joints inside their position, velocity and torque "
        "limits), 1 otherwise (metrics.json says when and why), 2 for bad input, 130/143 when "
        "Ctrl-C/SIGTERM stopped it (nothing is written then).",
    )
    run.add_argument("scenario", help="bundled scenario name (see `pp-pin list`) or TOML file")
    run.add_argument("--out", required=True, type=arg.path, help="output directory")
    run.add_argument("--horizon", type=HORIZON, help="override the simulated time [s]")
    run.add_argument(
        "--rtol", type=arg.number(0, 1), help="override the integrator's relative tolerance"
    )
    run.add_argument(
        "--atol", type=arg.number(0), help="override the integrator's absolute tolerance"
    )
    run.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    add_force_option(run)
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a scenario key, e.g. contact.normal_force.stiffness=5000 (repeatable)",
    )
    run.set_defaults(
        handler=_run, imports=lambda args: RUN_IMPORTS[: 3 if args.no_figures else None]
    )
