"""``pp-pin tune``: gains and envelopes for an arm and its loop."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from . import _arguments as arg
from ._common import (
    EXIT_OK,
    HORIZON,
    WORKERS,
    add_force_option,
    overrides,
)


def _tune(args: argparse.Namespace) -> int:
    from .._output_dir import OutputDirectory
    from ..scenario import load_scenario
    from ..tuning import TuneOptions, tune

    output = OutputDirectory(args.out, args.force, kind="tune")
    with output.claimed(TUNE_FILES):
        scenario = load_scenario(args.scenario, overrides(args.set))
        corners = None
        if args.corners is not None or args.payloads is not None:
            corners = tuple(args.corners or ()) + tuple(args.payloads or ())
        options = TuneOptions(
            args.period, args.mode, args.target, args.workers, args.horizon, args.rounds,
            args.chains, corners,
        )  # fmt: skip
        command = "pp-pin tune " + " ".join(args.argv or [args.scenario])
        with output.transaction() as staging:  # everything, or nothing: see pp_pin._output_dir
            result = tune(
                scenario, options, staging, command, lambda line: print(line, file=sys.stderr)
            )
    t = result.timings
    wall = (
        f"tune wall time {t['total']:.1f} s (screen {t['screen']:.1f} s, search and "
        f"verification {t['search']:.1f} s)"
    )
    print(wall, file=sys.stderr if args.json else sys.stdout)
    name = "tuned.toml" if result.held else "best_tried.toml"
    print(f"wrote {args.out / name} and {args.out / 'report.md'}", file=sys.stderr)
    failure = ""
    if not result.held:
        from ..tuning.report import failure_summary

        failure = failure_summary(result)
        print(f"pp-pin: tuning did not hold: {failure}", file=sys.stderr)
    if args.json:
        print(json.dumps(_summary(result, args.out / name, args.out / "report.md", failure)))
    elif result.held:
        print(result.candidate.describe())
    return EXIT_OK if result.held else 1


def _summary(result, scenario: Path, report: Path, failure: str) -> dict:
    """What ``tune --json`` prints: the verdict, the files, the wall times, the values found."""
    return {
        "held": result.held,
        "scenario": str(scenario),
        "report": str(report),
        "failure": failure or None,
        "timings_s": result.timings,
        "values": (
            {k: _plain(v) for k, v in result.candidate.overrides(result.scenario.source).items()}
            if result.candidate is not None
            else None
        ),
    }


def _plain(value):
    """A value of the tuned scenario as JSON: numpy numbers and arrays as numbers and lists."""
    return value.tolist() if hasattr(value, "tolist") else value


TUNE_FILES = ("tuned.toml", "best_tried.toml", "report.md", "verification", "trials")
"""What ``pp-pin tune`` writes in its directory (``trials/`` only while it runs)."""


def _corners(text: str) -> list[str]:
    items = [v.strip() for v in text.split(",") if v.strip()]
    if len(items) > arg.MAX_VALUES:
        raise argparse.ArgumentTypeError(f"{len(items)} values; at most {arg.MAX_VALUES} are taken")
    values = []
    for item in items:
        if item in ("nominal", "mujoco", "pinocchio"):
            values.append(item)
            continue
        try:
            factor = float(item)
        except ValueError:
            factor = math.nan
        if not (math.isfinite(factor) and factor > 0):
            raise argparse.ArgumentTypeError(
                f"expected 'nominal', 'mujoco', 'pinocchio' or contact stiffness factors > 0, "
                f"got {item!r}"
            )
        values.append(f"stiffness x{factor:g}")
    twice = sorted({v for v in values if values.count(v) > 1})
    if twice:
        raise argparse.ArgumentTypeError(f"{', '.join(twice)} given twice in {text!r}")
    return values


def _payloads(text: str) -> list[str]:
    """``LO:HI`` [kg] → the payload corners at both ends of the range (LO alone: one)."""
    parts = text.split(":")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(parts) > 2 or not values or not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(
            f"expected a payload range LO:HI in kg (each >= 0), e.g. 0:1.5, got {text!r}"
        )
    if len(values) == 2 and values[0] > values[1]:
        raise argparse.ArgumentTypeError(f"the range's LO exceeds its HI in {text!r}")
    return [f"payload {v:g} kg" for v in dict.fromkeys(values)]


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    tune = commands.add_parser(
        "tune",
        help="find gains and envelopes that hold with a margin on this arm and loop",
        description="Tune the PPC of a scenario for its arm, task, sampled loop (--period), "
        "sensors, drive limits and plant perturbation: screen gain candidates (range, noise "
        "floor, contact, torque and rate limits, and in twin mode the linearised sampled loop), "
        "simulate the best in parallel to find the tightest envelopes that hold with max |xi| "
        "<= --target of every bound, a smooth command (no ringing) and no torque limit active "
        "(a clipping rate limit on at most 0.5 % of the samples), verify on every plant "
        "corner, and write OUT/tuned.toml (a scenario `pp-pin run` takes as it is), "
        "OUT/report.md and the verification run's figures. Prints the wall time. Exit code 0 "
        "when the tuned scenario held, 1 when nothing held (OUT/best_tried.toml and the report "
        "say why), 2 for bad input.",
    )
    tune.add_argument("scenario", help="bundled scenario name or TOML file (a PPC task)")
    tune.add_argument("--out", required=True, type=arg.path, help="output directory")
    add_force_option(tune)
    tune.add_argument(
        "--period",
        type=arg.duration(0, 1),
        help="control period T_s [s] or with a unit, e.g. 1ms (default: the scenario's, or 1ms)",
    )
    tune.add_argument(
        "--mode",
        choices=("twin", "model-free"),
        default="twin",
        help="twin: the simulator's plant screens and ranks the candidates; model-free: only "
        "kinematics, T_s, sensor specs and limits (default: twin)",
    )
    tune.add_argument(
        "--target",
        type=arg.number(0, 1),
        default=0.8,
        help="margin: max |xi| of every bound, < 1 (0.8)",
    )
    tune.add_argument(
        "--workers", type=WORKERS, help="processes for the simulations (default: all)"
    )
    tune.add_argument("--horizon", type=HORIZON, help="simulated time of every run [s]")
    tune.add_argument(
        "--rounds", type=arg.integer(1, 50), default=8, help="envelope-search rounds, 1-50 (8)"
    )
    tune.add_argument(
        "--chains", type=arg.integer(1, 100), default=4, help="gain sets simulated, 1-100 (4)"
    )
    tune.add_argument(
        "--corners",
        type=_corners,
        help="plant corners to verify on besides the scenario's plant: 'nominal' (without "
        "the [plant] perturbation), 'mujoco' or 'pinocchio' (the scenario's plant on that "
        "engine) and/or contact stiffness factors, e.g. nominal,mujoco,0.5,2 "
        "(default: nominal when the scenario has a [plant])",
    )
    tune.add_argument(
        "--payloads",
        type=_payloads,
        metavar="LO:HI",
        help="a payload range [kg] the tuned gains must hold over: both ends become plant "
        "corners (plant.payload, at plant.payload_offset), e.g. 0:1.5",
    )
    tune.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a scenario key")
    tune.add_argument(
        "--json",
        action="store_true",
        help="print the result as JSON on stdout (held, files, wall times, the values found); "
        "progress stays on stderr",
    )
    tune.set_defaults(
        handler=_tune,
        imports=lambda args: ("pp_pin.tuning", "pp_pin.scenario", "matplotlib.figure"),
        argv=None,
    )
