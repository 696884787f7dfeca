"""The ``tourguide`` command line.

Subcommands are listed once, in ``COMMANDS``; each lives in its own module under
``tourguide.dialog.commands`` with ``add_arguments(parser)`` and ``run(args) -> int``, and is
imported only when it runs (so ``tourguide --help`` is fast). Errors that a user can fix
(bad files, missing devices) print ``tourguide: error: ...`` and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..config import ConfigError, apply_overrides, load_config

#: name → (module under tourguide.dialog.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("demo", "run the main job: a simulated narrated tour on a built-in world"),
    "console": ("console", "type as the guide and see the chair's replies and actions"),
    "transcript": ("transcript", "run scripted dialog transcripts and check the replies"),
    "parse": ("parse", "parse text with the grammars: one JSON object per input"),
    "plugins": ("plugins", "list the loaded plug-ins and the hooks each implements"),
    "listen": ("listen", "recognize speech (mic, wav:FILE, text): print intent, slots, confidence"),
    "adapt": ("adapt", "adapt the speech recognizer's acoustic model to enrollment speech"),
    "tour": ("tour", "run a tour with any speech input and body (--mic sim-audio --body sim)"),
    "sim": ("sim", "play a simulated tour headless (sim run TOUR.yaml -o RUNDIR); worlds; show"),
    "bench": ("bench", "run the scenario set and benchmarks; print one table (--json FILE)"),
    "segment": ("segment", "segment a ROS map into named regions and write a map bundle"),
    "eval-segmentation": ("eval_segmentation", "score a map bundle against ground-truth rooms"),
    "slam": ("slam", "SLAM offline on a CARMEN log or ROS 1 bag: maps and trajectory.tum"),
    "eval-relations": ("eval_relations", "score a TUM trajectory against a relations file"),
    "track": ("track", "track people offline in a ROS bag or CARMEN log; write t,id,x,y rows"),
    "navigate": ("navigate", "navigation mode from a saved map bundle: take me to the lounge"),
}


class UserError(Exception):
    """An error the user can fix; the message is printed without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tourguide",
        description="A voice-commandable wheelchair that learns a building from a narrated tour.",
    )
    parser.add_argument("--version", action="version", version=f"tourguide {__version__}")
    parser.add_argument("--config", metavar="FILE", help="TOML file overriding defaults.toml")
    parser.add_argument(
        "--set",
        metavar="SECTION.KEY=VALUE",
        action="append",
        default=[],
        help="override one configuration key (repeatable)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_module, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    return parser


def _command_parser(name: str) -> tuple[argparse.ArgumentParser, object]:
    module_name, help_text = COMMANDS[name]
    module = importlib.import_module(f"tourguide.dialog.commands.{module_name}")
    parser = argparse.ArgumentParser(prog=f"tourguide {name}", description=help_text)
    module.add_arguments(parser)
    return parser, module


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    top = build_parser()
    # Split global options from the subcommand and its own arguments.
    globals_, rest = [], []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in COMMANDS:
            rest = argv[i:]
            break
        globals_.append(arg)
        if arg in ("--config", "--set") and i + 1 < len(argv):
            globals_.append(argv[i + 1])
            i += 1
        i += 1
    ns = top.parse_args(globals_)
    if not rest:
        top.print_help()
        return 0
    name, sub_argv = rest[0], rest[1:]
    parser, module = _command_parser(name)
    args = parser.parse_args(sub_argv)
    try:
        config = load_config(ns.config)
        config = apply_overrides(config, ns.set)
        args.config = config
        return int(module.run(args) or 0)
    except (UserError, ConfigError) as exc:
        print(f"tourguide: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError, RuntimeError) as exc:
        # Format errors of our own files subclass ValueError and name the file and field.
        if type(exc).__module__.startswith("tourguide"):
            print(f"tourguide: error: {exc}", file=sys.stderr)
            return 2
        raise
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
