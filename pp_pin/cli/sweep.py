"""``pp-pin sweep`` and ``pp-pin campaign``: many variations of a scenario, one table."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from .._signals import Terminated
from . import _arguments as arg
from ._common import (
    EXIT_OK,
    EXIT_RUN_FAILED,
    SAMPLES,
    WORKERS,
    add_force_option,
)


def _sweep(args: argparse.Namespace) -> int:
    from ..sweep import Sweep, load_campaign, parse_parameter

    parameters = tuple(parse_parameter(text) for text in args.set or ())
    if args.command == "campaign":
        campaign = load_campaign(args.campaign)
        replaced = {p.key for p in parameters}
        kept = tuple(p for p in campaign.parameters if p.key not in replaced)
        sweep = dataclasses.replace(
            campaign,
            parameters=kept + parameters,
            samples=campaign.samples if args.samples is None else args.samples,
            seed=campaign.seed if args.seed is None else args.seed,
        )
    else:
        sweep = Sweep(args.scenario, parameters, args.random, args.seed or 0, name=args.scenario)
    return _run_sweep(sweep, args)


def _run_sweep(sweep, args: argparse.Namespace) -> int:
    from .._progress import Progress
    from ..sweep import run_sweep
    from ..sweep.sweep import SPEC_FILE

    total = len(sweep.variations())
    progress = Progress(sweep.name, total, unit="runs", decimals=0)
    try:
        outcome = run_sweep(
            sweep,
            args.out,
            args.workers,
            args.scheduler,
            args.keep_results,
            args.table,
            progress,
            args.force,
        )
    except (KeyboardInterrupt, Terminated):
        progress.close()
        record = args.out / SPEC_FILE
        if record.is_file():  # written by run_sweep for the runs that finished
            runs = json.loads(record.read_text())
            print(
                f"pp-pin: sweep interrupted: {runs['runs']} of {runs['planned']} runs "
                f"finished; wrote {args.out / args.table}",
                file=sys.stderr,
            )
        raise
    finally:
        progress.close()
    rows = outcome.rows
    failed = ("error", "crashed")
    summary = {
        "runs": len(rows),
        "held": sum(bool(r.get("holds")) for r in rows),
        "failed": sum(not r.get("holds") and r.get("status") not in failed for r in rows),
        "errors": sum(r.get("status") == "error" for r in rows),
        "crashed": sum(r.get("status") == "crashed" for r in rows),
        "wall_time_s": round(outcome.wall_time_s, 2),
        "table": str(outcome.table),
        "plot": str(outcome.plot),
    }
    print(json.dumps(summary, indent=2))
    broken = [r for r in rows if r.get("status") in failed]
    if broken:
        print(
            f"pp-pin: {len(broken)} of {len(rows)} runs did not run to a verdict (status error "
            f"or crashed in {outcome.table}); the first: {broken[0].get('message', '')}",
            file=sys.stderr,
        )
    return EXIT_RUN_FAILED if broken else EXIT_OK


_SWEEP_HELP = """\
Each --set KEY=SPEC varies one dotted scenario key (e.g. contact.friction.mu):
  v1,v2,...      these values (TOML literals: 5000, 1e-3, "power", [0.7, 0.8, 1.5];
                 a bare word is a string); --random picks one uniformly
  lo:hi:N        a grid of N evenly spaced values; lo:hi:N:log: logarithmically spaced
  lo:hi          (--random only) uniform on [lo, hi]; lo:hi:log: log-uniform
Without --random the runs are every combination (grid). Writes OUT/runs.csv (one row per
run: the set values, status, holds, inside_envelope, first violation, xi_max/xi_min/
min_margin per signal, min normal force, contact_lost, peak torques, wall time, ...),
OUT/summary.png and OUT/sweep.json; each row is appended to OUT/runs.jsonl as its run
finishes. A run that fails is a row with status "error" and its message, a worker process
that dies a row with status "crashed" naming the signal. Ctrl-C or SIGTERM stops the
workers and writes the table of the runs that finished. Exit code 0 when every run ran,
1 when some rows are errors or crashes, 2 for a bad scenario, key or spec, 130/143 when
interrupted."""


def _add_run_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--out", required=True, type=arg.path, help="output directory")
    command.add_argument(
        "--seed", type=arg.integer(0, 2**63 - 1), help="seed of the random samples (default 0)"
    )
    command.add_argument(
        "--workers", type=WORKERS, help="parallel local processes (default: os.cpu_count())"
    )
    command.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a dask.distributed scheduler (tcp://host:port), or 'local' to start a "
        "LocalCluster of --workers processes (needs pip install 'pp-pin[dask]')",
    )
    command.add_argument(
        "--keep-results", action="store_true", help="also keep each run's files in OUT/runs/NNNN"
    )
    command.add_argument(
        "--table", default="runs.csv", help="table name in OUT: .csv, or .parquet (pyarrow)"
    )
    add_force_option(command)
    command.set_defaults(
        handler=_sweep,
        imports=lambda args: ("pp_pin.sweep", "pp_pin.scenario", "matplotlib.figure"),
    )


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    sweep = commands.add_parser(
        "sweep",
        help="run many variations of a scenario in parallel; one table of metrics",
        description="Run variations of a scenario in parallel and tabulate their metrics.",
        epilog=_SWEEP_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sweep.add_argument("scenario", help="bundled scenario name (see `pp-pin list`) or TOML file")
    sweep.add_argument(
        "--set", action="append", required=True, metavar="KEY=SPEC", help="a swept key"
    )
    sweep.add_argument("--random", type=SAMPLES, metavar="N", help="N seeded random samples")
    _add_run_options(sweep)
    campaign = commands.add_parser(
        "campaign",
        help="run a bundled or file-defined sweep (e.g. robustness)",
        description="Run a campaign: a sweep defined in a TOML file (bundled: "
        "pp_pin/scenarios/campaigns/NAME.toml).",
        epilog=_SWEEP_HELP + "\n--set here replaces the campaign's spec of that key or adds one.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    campaign.add_argument("campaign", help="campaign name (e.g. robustness) or TOML file")
    campaign.add_argument("--set", action="append", metavar="KEY=SPEC", help="a swept key")
    campaign.add_argument("--samples", type=SAMPLES, help="override the number of random samples")
    _add_run_options(campaign)
