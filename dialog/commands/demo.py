"""``tourguide demo``: the main job — a simulated narrated tour of a built-in world.

Runs the built-in tour through the whole program (simulated chair and guide, tracking,
following, SLAM, dialog, segmentation) on the embedded defaults, prints the dialog and a
summary, and writes the run folder (transcript, metrics, trajectories, map bundle) to ``-o``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-o", "--out", default="runs/demo", metavar="DIR", help="run folder (default: runs/demo)"
    )
    parser.add_argument(
        "--world", choices=["care_home", "office"], default="care_home", help="built-in world"
    )
    parser.add_argument("--seed", type=int, help="seed (default: the tour's)")
    parser.add_argument("--max-time", type=float, help="stop after this much simulated time (s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args: argparse.Namespace) -> int:
    from ...sim.scenario import run_tour
    from ...sim.tour import load_tour

    out = Path(args.out)
    tour = load_tour(args.world)
    print(f"tourguide demo: the {args.world} tour ({tour.name}); writing {out}/")
    result = run_tour(
        tour,
        args.config,
        seed=args.seed,
        progress=not args.no_progress,
        out_dir=out,
        max_time=args.max_time,
    )
    for line in result.session.transcript:
        print(line.format())
    dialog = result.session.dialog
    places = sorted({t.label for t in dialog.tags if t.kind == "place"})
    objects = sorted({t.label for t in dialog.tags if t.kind == "object"})
    print()
    print(
        f"tour {'completed' if result.completed else 'NOT completed'} in {result.sim_time:.0f} s of simulated "
        f"time ({result.wall_time:.0f} s wall, {result.sim_time / max(result.wall_time, 1e-9):.1f}x real time)"
    )
    print(f"places learned ({len(places)}): {', '.join(places) or '-'}")
    print(f"objects learned ({len(objects)}): {', '.join(objects) or '-'}")
    regions = [r for m in dialog.semantic_maps for r in m.regions]
    if regions:
        print(
            f"map bundle: {out / 'map'} ({len(regions)} regions, {sum(1 for r in regions if r.label)} named)"
        )
    print("metrics: " + json.dumps({k: round(v, 3) for k, v in sorted(result.metrics.items())}))
    if not result.completed:
        print(
            "note: the guide did not finish the tour within the time limit; the run folder holds "
            "what was learned (transcript, tour.json, metrics). See docs/simulator.md."
        )
    # The demo shows what the program does; an unfinished tour is reported above, not an error.
    return 0
