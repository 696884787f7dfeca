"""``tourguide plugins``: list the loaded plug-ins and the hooks each implements."""

from __future__ import annotations

import argparse
import json

from ...plugins.manager import describe_plugins, make_plugin_manager


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args: argparse.Namespace) -> int:
    pm = make_plugin_manager(args.config)
    infos = describe_plugins(pm)
    if args.json:
        print(
            json.dumps(
                [{"name": i.name, "origin": i.origin, "hooks": list(i.hooks)} for i in infos],
                indent=2,
            )
        )
        return 0
    if not infos:
        print("no plug-ins loaded")
    for info in infos:
        print(f"{info.name}  [{info.origin}]")
        for hook in info.hooks:
            print(f"    {hook}")
    return 0
