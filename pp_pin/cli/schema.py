"""``pp-pin schema``: the JSON Schema of scenario files."""

from __future__ import annotations

import argparse

from ..exceptions import PPPinError
from ._common import EXIT_OK


def _schema(args: argparse.Namespace) -> int:
    from ..scenario.docs import json_schema_text, markdown

    if args.markdown:
        if args.campaign:
            raise PPPinError("--markdown documents scenario files; drop --campaign")
        print(markdown(), end="")
        return EXIT_OK
    if args.campaign:
        from ..sweep.sweep import CampaignFile

        print(json_schema_text(CampaignFile), end="")
    else:
        print(json_schema_text(), end="")
    return EXIT_OK


def add_parser(commands) -> None:
    """Add the command to ``commands`` (the subparsers of ``pp-pin``)."""
    schema = commands.add_parser(
        "schema",
        help="print the JSON Schema of scenario files (or the docs page)",
        description="Print the JSON Schema of scenario files, the one schema the loader "
        "checks them with; save it and name it on a scenario's first line "
        "(#:schema path/to/scenario.json) for completion and checks in TOML editors.",
    )
    schema.add_argument("--campaign", action="store_true", help="of campaign files instead")
    schema.add_argument(
        "--markdown", action="store_true", help="print docs/scenarios.md (Markdown) instead"
    )
    schema.set_defaults(handler=_schema, imports=lambda args: ("pp_pin.scenario.docs",))
