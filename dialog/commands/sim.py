"""``tourguide sim run TOUR.yaml -o RUNDIR``: play a simulated narrated tour headless.

Also ``tourguide sim run --builtin care_home``, ``tourguide sim worlds`` (regenerate the
built-in worlds) and ``tourguide sim show WORLD -o world.png``. See docs/simulator.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    run = sub.add_parser("run", help="play a tour script and write the run folder")
    run.add_argument("tour", nargs="?", help="tour YAML file")
    run.add_argument("--builtin", choices=["care_home", "office"], help="a built-in tour")
    run.add_argument("-o", "--out", metavar="RUNDIR", required=True, help="output folder")
    run.add_argument("--seed", type=int, help="seed (default: the tour's)")
    run.add_argument("--realtime", action="store_true", help="pace the loop to wall time")
    run.add_argument("--max-time", type=float, help="stop after this much simulated time (s)")
    run.add_argument(
        "--from-stop",
        type=int,
        default=0,
        metavar="N",
        help="begin at stop N of the route (0-based; the chair at stop N-1, the guide in front)",
    )
    run.add_argument(
        "--oracle",
        action="store_true",
        help="simulator alone: a ground-truth follower instead of the dialog and stages",
    )
    run.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    worlds = sub.add_parser("worlds", help="regenerate the built-in worlds")
    worlds.add_argument("--out", help="folder (default: the package's sim/worlds)")
    show = sub.add_parser("show", help="draw a world (built-in name or world.yaml) as PNG")
    show.add_argument("world")
    show.add_argument("-o", "--out", required=True)


def run(args: argparse.Namespace) -> int:
    if args.action == "worlds":
        from ...sim.builtin_worlds import generate

        for path in generate(args.out):
            print(path)
        return 0
    if args.action == "show":
        from ...sim.render import render_world
        from ...sim.world import load_world

        render_world(load_world(args.world)).save(args.out)
        print(args.out)
        return 0
    from ...sim.scenario import run_tour
    from ...sim.tour import load_tour

    if bool(args.tour) == bool(args.builtin):
        raise UserError("give either a tour file or --builtin NAME")
    source = args.builtin or args.tour
    if args.tour and not Path(args.tour).exists():
        raise UserError(f"{args.tour}: no such tour file")
    tour = load_tour(source)
    if args.from_stop and not 0 < args.from_stop < len(tour.stops):
        raise UserError(f"--from-stop must be in 1..{len(tour.stops) - 1} for {source}")
    import signal

    def _stop(signum, frame):  # SIGTERM ends the run like Ctrl-C: the folder is written
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _stop)
    result = run_tour(
        tour,
        args.config,
        seed=args.seed,
        realtime=args.realtime,
        progress=not args.no_progress,
        out_dir=args.out,
        controller="oracle" if args.oracle else "session",
        max_time=args.max_time,
        from_stop=args.from_stop,
    )
    print(json.dumps(result.metrics, indent=2, sort_keys=True))
    if result.interrupted:
        print(f"interrupted at t = {result.sim_time:.1f} s")
    print(f"run folder: {args.out}")
    return 0 if result.completed else 1
