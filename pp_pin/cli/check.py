"""``pp-pin check``: a dry run of a scenario, no simulation."""

from __future__ import annotations

import argparse
import json

from ._common import EXIT_OK, simulation_overrides


def _check(args: argparse.Namespace) -> int:
    from ..inspection import check_scenario, check_text, jsonable
    from ..scenario import load_scenario
    from ..scenario.writing import scenario_toml

    scenario = load_scenario(args.scenario, simulation_overrides(args, ()))
    check = check_scenario(scenario)
    if args.json:
        print(json.dumps(jsonable(check), indent=1))
        return EXIT_OK
    if not args.brief:
        print(scenario_toml(check.resolved, ["the scenario as resolved, every default filled in"]))
    print(check_text(check), end="")
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    check = commands.add_parser(
        "check",
        help="dry-run a scenario: plane, penetration, physics step, loop gain, expected time",
        description="Load and build a scenario without simulating it, and print the scenario "
        "as resolved (every default filled in), where the plane is placed, the static "
        "penetration at the peak desired force against the tip radius, the physics step of a "
        "sampled loop with the term that limits it and the key that relaxes it, the loop gain "
        "T_s lambda_max(M^-1 K) at q0 and the expected run time (timed on a short probe). "
        "Exit code 0, or 2 for a scenario that would be refused.",
    )
    check.add_argument("scenario", help="bundled scenario name (see `pp-pin list`) or TOML file")
    check.add_argument("--brief", action="store_true", help="leave out the resolved scenario")
    check.add_argument("--json", action="store_true", help="print the check as JSON")
    check.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set a scenario key, e.g. simulation.control_period=2e-3 (repeatable)",
    )
    check.set_defaults(
        handler=_check, imports=lambda args: ("pp_pin.inspection", "pp_pin.scenario")
    )
