"""``pp-pin list``: the bundled scenarios."""

from __future__ import annotations

import argparse

from ._common import EXIT_OK


def _list(args: argparse.Namespace) -> int:
    from ..scenario import list_scenarios, load_scenario

    for name in list_scenarios():
        print(f"{name:20s} {load_scenario(name).description}")
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    listing = commands.add_parser(
        "list", help="list the bundled scenarios", description="List the bundled scenarios."
    )
    listing.set_defaults(handler=_list, imports=lambda args: ("pp_pin.scenario",))
