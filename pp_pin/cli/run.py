"""``pp-pin run``: simulate a scenario and write its result files."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import HORIZON, WORKERS, add_force_option, simulation_overrides

MAX_CHECK_RUNS = 10_000
"""The most perturbed runs of ``--check-verdict``."""


def _run(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from .._progress import Progress
    from ..plotting import FIGURES, figures_ahead
    from ..scenario import load_scenario, run_scenario
    from ..simulation import verdict
    from ..simulation.result import METRICS_FILE, RESULT_FILE, SCENARIO_FILE
    from ..verdict_check import VERDICT_CHECK_FILE

    output = OutputDirectory(args.out, args.force)
    names = (RESULT_FILE, METRICS_FILE, SCENARIO_FILE, VERDICT_CHECK_FILE, *FIGURES)
    # matplotlib is imported by a forked process while the run simulates
    ahead = contextlib.nullcontext() if args.no_figures else figures_ahead()
    with output.claimed(names), ahead as figures:
        overrides = simulation_overrides(args)
        scenario = load_scenario(args.scenario, overrides)
        progress = Progress(scenario.name, scenario.simulation.horizon)
        try:
            result = run_scenario(scenario, progress)
        finally:
            progress.close()
        result.metrics["scenario_file"] = str(_scenario_file(args.scenario))
        check = None
        if args.check_verdict:
            check = _check(args, overrides, result)
        with output.transaction() as staging:  # complete, or nothing (see pp_pin._output_dir)
            result.write(staging)  # with scenario.toml: the scenario as run
            if check is not None:
                text = json.dumps(check.to_dict(), indent=1, allow_nan=False) + "\n"
                (staging / VERDICT_CHECK_FILE).write_text(text)
            if not args.no_figures:
                figures.run((result, staging))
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
    if check is not None:
        summary["verdict_check"] = {"runs": len(check.runs), "agreeing": check.agreeing}
        print(check.table(), file=sys.stderr)
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}", file=sys.stderr)
    code = verdict.exit_code(m)  # the verdict's warning line said why when it is not 0
    return code if check is None or check.holds else verdict.EXIT_FAILED


def _check(args: argparse.Namespace, overrides: dict, result):
    """The verdict check of ``result`` (`pp_pin.verdict_check`), with its progress line."""
    from .._progress import Progress
    from ..verdict_check import check_verdict

    progress = Progress("verdict check", args.check_verdict, unit="runs", decimals=0)
    try:
        return check_verdict(
            args.scenario,
            args.check_verdict,
            overrides,
            seed=args.check_seed,
            workers=args.workers,
            nominal=result,
            progress=lambda done, _: progress(done),
        )
    finally:
        progress.close()


def _scenario_file(source: str) -> Path:
    """The TOML file `load_scenario` read for ``source`` (a path or a bundled name)."""
    from .._resources import scenario_dir

    path = Path(source)
    return (path if path.is_file() else scenario_dir() / f"{source}.toml").resolve()


RUN_IMPORTS = (
    "pp_pin.scenario",
    "pp_pin.simulation",
    "pp_pin._output_dir",
    "pp_pin.plotting",
    "pp_pin._progress",
    "pp_pin.verdict_check",
    "numpy.random",  # the sensors' draws
    "encodings.utf_8_sig",  # the TOML reader's decoding
    "email.parser",  # importlib.metadata's, for the manifest's version
)
"""What ``run`` loads before it starts, while a signal ends it at once (matplotlib, for the
figures, loads in a forked process). A signal during an import can be lost — code that a
module runs as it loads may swallow the exception the signal raises (numpy.random's did) —
so a run imports nothing once it has started, but the loader of a robot named in
example-robot-data (tests/test_signals.py checks it)."""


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
        "Ctrl-C/SIGTERM stopped it (nothing is written then). With --check-verdict N the "
        "scenario is run N more times with its arbitrary numerical choices perturbed "
        "(continuous time: rtol and atol scaled by seeded log-uniform factors in [0.5, 2]; a "
        "sampled loop: the sensors' seeds and a physics step 0.5-1x the nominal): a table "
        "of their statuses and the spread of t_end, peak torque, max |xi| and min force on "
        "stderr, DIR/verdict_check.json, and exit code 0 only if the run finished and all "
        "N agree (else 1, with a warning saying how many disagreed and how).",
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
    run.add_argument(
        "--check-verdict",
        type=arg.integer(1, MAX_CHECK_RUNS),
        metavar="N",
        help="also rerun the scenario N times with perturbed tolerances or seeds and "
        "report how many agree with its verdict",
    )
    run.add_argument(
        "--check-seed",
        type=arg.integer(0, 2**63 - 1),
        default=0,
        help="seed of --check-verdict's perturbations (default: 0)",
    )
    run.add_argument(
        "--workers", type=WORKERS, help="processes for --check-verdict (default: all cores)"
    )
    add_force_option(run)
    run.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a scenario key, e.g. contact.normal_force.stiffness=5000 (repeatable)",
    )
    run.set_defaults(handler=_run, imports=lambda args: RUN_IMPORTS)
