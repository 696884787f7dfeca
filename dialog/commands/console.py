"""``tourguide console``: type as the guide and see the chair's replies and actions."""

from __future__ import annotations

import argparse
import sys
import tempfile

from ...robot.body import TextBody
from ..console import HELP, Console
from ..session import Session
from ..text_stages import text_config, text_stage_plugins


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--body", choices=["text", "sim"], default="text", help="the chair (default: text)"
    )
    parser.add_argument(
        "--world", default="care_home", help="built-in world name or world.yaml (sim body)"
    )
    parser.add_argument(
        "--mode", choices=["tour", "navigation"], default="tour", help="starting mode"
    )
    parser.add_argument("--map", metavar="DIR", help="map bundle to load for navigation mode")
    parser.add_argument(
        "--realtime", action="store_true", help="pace the loop to wall time (sim body)"
    )
    parser.add_argument(
        "--bundle-dir", metavar="DIR", help="where the tour's map bundle is written"
    )


def build(args: argparse.Namespace) -> Console:
    config = args.config
    config["dialog"]["start_mode"] = args.mode
    config["dialog"]["bundle_dir"] = args.bundle_dir or tempfile.mkdtemp(
        prefix="tourguide-console-"
    )
    if args.body == "sim":
        from ..sim_console import build_sim_console

        return build_sim_console(config, args.world, realtime=args.realtime)
    config = text_config(config)
    body = TextBody()
    guide, plugins = text_stage_plugins(body)
    session = Session(config, body, extra_plugins=plugins)
    if args.map:
        from ...robot.semantic_map import load_bundle

        session.dialog.semantic_maps = load_bundle(args.map)
    return Console(session, text_guide=guide)


def run(args: argparse.Namespace) -> int:
    console = build(args)
    interactive = sys.stdin.isatty()
    if interactive:
        print(HELP.splitlines()[0])
        print("Type :help for console commands, :quit to leave.")
    try:
        while not console.done:
            try:
                line = input("guide> ") if interactive else sys.stdin.readline()
            except EOFError:
                break
            if not interactive:
                if line == "":
                    break
                print(f"guide> {line.rstrip()}")
            for out in console.handle(line):
                print(out)
    finally:
        console.session.close()
    return 0
