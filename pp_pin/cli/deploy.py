"""``pp-pin deploy``: run a scenario's PPC on a Franka through pylibfranka; log every cycle."""

from __future__ import annotations

import argparse
import json
import sys

from . import _arguments as arg
from ._common import HORIZON, add_force_option, simulation_overrides

SUMMARY = (
    "status",
    "message",
    "t_end",
    "inside_envelope",
    "first_violation",
    "steady_state_error",
    "min_normal_force",
    "plane_point",
    "cycles_per_phase",
    "cycle_time_s",
    "dry_run",
)


def _deploy(args: argparse.Namespace) -> int:
    from ..deployment import DeployOptions, deploy
    from ..simulation import verdict

    options = DeployOptions(
        approach_speed=args.approach_speed,
        approach_reach=args.reach,
        retreat_distance=args.retreat,
        realtime=args.realtime,
        connect_timeout=args.timeout,
        error_recovery=args.error_recovery,
        dry_run=args.dry_run,
    )
    run = deploy(
        args.scenario,
        args.robot,
        args.out,
        options,
        overrides=simulation_overrides(args, ("horizon",)),
        force=args.force,
        reraise=False,
    )
    print(json.dumps({k: run.result.metrics.get(k) for k in SUMMARY}, indent=2), flush=True)
    if run.directory is not None:
        print(f"wrote {run.directory}", file=sys.stderr)
    if run.stop is not None:
        raise run.stop  # the log is written: 128 + the signal (`pp_pin.cli.main`)
    return verdict.exit_code(run.result.metrics)


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    deploy = commands.add_parser(
        "deploy",
        help="run a scenario's controller on a Franka (pylibfranka, 1 kHz torque control)",
        description="Run SCENARIO's PPC on the Franka at HOST in three phases: a guarded "
        "move along the plane's normal until the normal force reaches "
        "contact.plane.initial_force (the plane is where it was met), the task with the "
        "envelopes bound there, and a retreat. Every cycle is logged in DIR as a result "
        "(result.npz, metrics.json, scenario.toml: the plane where it was found, the twin "
        "`pp-pin twin` simulates), which `plot`, `view` and `compare` read. Exit code 0 when "
        "the task finished inside its envelopes and the arm retreated, 1 when the run "
        "stopped (an envelope, a limit, lost contact, no surface, a robot error: the log "
        "says which), 2 for bad input (the scenario, an unreachable robot, a URDF that is "
        "not the robot's, pylibfranka missing), 128 + the signal when stopped (the log is "
        "written). Needs the franka extra: pip install 'pp-pin[franka]'.",
    )
    deploy.add_argument("scenario", help="bundled scenario name (e.g. fr3_table) or TOML file")
    deploy.add_argument(
        "--robot", required=True, metavar="HOST", help="the robot's (or simulator's) address"
    )
    deploy.add_argument("--out", type=arg.path, help="the log's directory (default: none)")
    deploy.add_argument(
        "--dry-run",
        action="store_true",
        help="run the loop and log what would be commanded, commanding zero torque",
    )
    deploy.add_argument("--horizon", type=HORIZON, help="override the task's time [s]")
    deploy.add_argument(
        "--approach-speed",
        type=arg.number(0, 0.05),
        default=0.01,
        help="speed of the guarded move to the surface [m/s] (default 0.01, at most 0.05)",
    )
    deploy.add_argument(
        "--reach",
        type=arg.number(0, 1),
        default=0.05,
        help="how far the guarded move looks for the surface [m] (default 0.05)",
    )
    deploy.add_argument(
        "--retreat",
        type=arg.number(0, 1),
        default=0.02,
        help="how far the arm leaves the surface after the task [m] (default 0.02)",
    )
    deploy.add_argument(
        "--realtime",
        choices=("auto", "enforce", "ignore"),
        default="auto",
        help="libfranka's RealtimeConfig: enforce (kEnforce, a real-time kernel: the robot), "
        "ignore (kIgnore: a simulator); auto (default): ignore for a loopback HOST",
    )
    deploy.add_argument(
        "--timeout",
        type=arg.duration(0, 600),
        default=5.0,
        help="the longest wait for the robot to answer [s] (default 5)",
    )
    deploy.add_argument(
        "--error-recovery",
        action="store_true",
        help="after a robot error (a reflex), call libfranka's automatic error recovery",
    )
    add_force_option(deploy)
    deploy.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a scenario key, e.g. sensors.force.cutoff_frequency=30 (repeatable)",
    )
    deploy.set_defaults(
        handler=_deploy, imports=lambda args: ("pp_pin.deployment", "pp_pin._output_dir")
    )
