"""``pp-pin advise``: the tightest envelopes a sampled loop holds."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

from . import _arguments as arg
from ._common import (
    EXIT_OK,
    HORIZON,
    WORKERS,
    is_device,
    simulation_overrides,
    write_file,
)


def _advise(args: argparse.Namespace) -> int:
    from .._progress import Progress
    from ..advisor import advise_table, check_grid, expected_wall_time, markdown
    from ..exceptions import UsageError
    from ..scenario import build, load_scenario, sampled_keys, with_overrides

    check_grid(len(args.periods), len(args.overshoots), args.iterations)  # before any work
    if args.out is not None and args.out.suffix == ".json" and not is_device(args.out):
        raise UsageError(
            f"--out {args.out}: names the Markdown table; its JSON is written beside it with "
            f"the suffix .json (give e.g. {args.out.with_suffix('.md')})"
        )
    scenario = load_scenario(args.scenario, simulation_overrides(args, ("horizon",)))
    keys = {} if scenario.sampling is not None else sampled_keys(scenario.source)
    if args.force_noise is not None:
        keys["sensors.force.noise_std"] = args.force_noise
    if keys:
        scenario = with_overrides(scenario, keys)
    setup = build(scenario)
    if setup.dynamics.contact is not None:
        f0 = setup.dynamics.contact_state(scenario.q0, scenario.dq0).normal_force
        advice = setup.simulator.step_advice(scenario.q0, f0)
        print(f"step-size advice at q0, for the peak force of the run: {advice.describe()}")
        tiny = advice.tiny(min(args.periods))
        if tiny:
            print(f"warning: {tiny}", file=sys.stderr)
    task, horizon = scenario.task, scenario.simulation.horizon
    for name, envelope in (
        ("position", task.position_envelopes[0]),
        ("force", task.force_envelope),
    ):
        if envelope.decay * horizon < 3:
            left = math.exp(-envelope.decay * horizon)
            print(
                f"warning: at the horizon {horizon:g} s the {name} envelope is still "
                f"{left:.0%} of the way from rho0 to rho_inf (decay {envelope.decay:g} 1/s): "
                "the advice says little about rho_inf",
                file=sys.stderr,
            )
    cases = len(args.periods) * len(args.overshoots)
    workers = args.workers or os.cpu_count() or 1
    expected, how = expected_wall_time(
        scenario, args.periods, args.overshoots, args.iterations, workers
    )
    print(f"expected run time <= {expected:.3g} s ({how})", file=sys.stderr, flush=True)
    progress = Progress(f"advise {scenario.name}", cases, "cases", 0)
    finished = iter(range(1, cases + 1))
    try:
        table = advise_table(
            scenario,
            args.periods,
            args.overshoots,
            args.iterations,
            args.workers,
            lambda advice: progress(next(finished)),
        )
    finally:
        progress.close()
    text = markdown(table)
    print(text, end="")
    if args.out is not None:
        trials = [{**a._asdict(), "trials": [t._asdict() for t in a.trials]} for a in table]
        write_file(args.out, text)
        if is_device(args.out):  # /dev/null, a pipe: no file to put a JSON beside
            print(f"wrote {args.out} (the JSON is written beside a file only)", file=sys.stderr)
            return EXIT_OK
        write_file(args.out.with_suffix(".json"), json.dumps(trials, indent=1))
        print(f"wrote {args.out} and {args.out.with_suffix('.json')}", file=sys.stderr)
    return EXIT_OK


def _periods(text: str) -> list[float]:
    from ..advisor import parse_periods

    if text.count(",") >= arg.MAX_VALUES:
        raise argparse.ArgumentTypeError(
            f"{text.count(',') + 1} values; at most {arg.MAX_VALUES} are taken"
        )
    try:
        periods = parse_periods(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if len(set(periods)) < len(periods):
        raise argparse.ArgumentTypeError(f"a value is given twice in {text!r}")
    return periods


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    advise = commands.add_parser(
        "advise",
        help="find the tightest envelopes a sampled loop holds (bisection over runs)",
        description="For each control period and overshoot M, bisect rho_inf of the position "
        "errors (force at its loosest), then of the force error, over runs of the scenario "
        "in sampled mode with its sensors (default: typical noise) and gains. Each search "
        "starts at the scenario's own rho_inf and stays below its rho0; a range refused "
        "before any run is reported as the range's failure, not the loop's. Prints the "
        "step-size advice (and which term makes the physics step small), the expected run "
        "time, then a table of the tightest values and what fails below them.",
    )
    advise.add_argument("scenario", help="bundled scenario name or TOML file (a PPC task)")
    advise.add_argument(
        "--periods",
        type=_periods,
        default=[1e-4, 5e-4, 1e-3, 2e-3, 4e-3],
        help="control periods [s], comma-separated; 1ms or 500us also work "
        "(default: 1e-4,5e-4,1e-3,2e-3,4e-3)",
    )
    advise.add_argument(
        "--overshoots",
        type=arg.numbers(arg.number(0, 1, strict=False)),
        default=[0.0, 0.2],
        help="overshoots M in [0, 1] (default: 0,0.2)",
    )
    advise.add_argument(
        "--iterations", type=arg.integer(0, 50), default=6, help="bisection steps (default 6)"
    )
    advise.add_argument(
        "--force-noise", type=arg.number(0, strict=False), help="force sensor noise [N] (std)"
    )
    advise.add_argument("--horizon", type=HORIZON, help="override the simulated time [s]")
    advise.add_argument("--workers", type=WORKERS, help="processes (default: all cores)")
    advise.add_argument(
        "--set", action="append", metavar="KEY=VALUE", help="override a scenario key"
    )
    advise.add_argument("--out", type=arg.path, help="also write the table (Markdown) and a JSON")
    advise.set_defaults(handler=_advise, imports=lambda args: ("pp_pin.advisor", "pp_pin.scenario"))
