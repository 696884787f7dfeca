"""``tourguide eval-segmentation DIR --truth ROOMS``: score a map bundle's regions.

ROOMS is a label image of the map's size or a GeoJSON of room polygons (map coordinates);
prints the seeds' mean region IoU and Bormann et al.'s recall and precision per floor.
"""

from __future__ import annotations

import argparse
import json

from ...plugins.segmentation.evaluate import load_truth, score
from ...robot.semantic_map import load_bundle
from ..cli import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bundle", metavar="DIR", help="map bundle folder (tourguide segment -o)")
    parser.add_argument(
        "--truth", metavar="ROOMS", required=True, help="label image (PNG/PGM) or GeoJSON"
    )
    parser.add_argument("--floor", default=None, help="floor to score (default: the first)")
    parser.add_argument(
        "--min-room-cells", type=int, default=100, help="ignore truth rooms this small or smaller"
    )
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    maps = load_bundle(args.bundle)
    if not maps:
        raise UserError(f"{args.bundle}: the bundle has no floors")
    if args.floor is None:
        smap = maps[0]
    else:
        found = [m for m in maps if m.floor == args.floor]
        if not found:
            raise UserError(
                f"{args.bundle}: no floor {args.floor!r} (floors: {[m.floor for m in maps]})"
            )
        smap = found[0]
    truth = load_truth(args.truth, smap.grid, args.min_room_cells)
    result = score(smap, truth)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(
        f"floor {smap.floor}: {int(result['rooms'])} truth rooms, {int(result['regions'])} regions"
    )
    print(
        f"  mean IoU (seed 001)  {result['iou_mean']:.3f}  ({int(result['tagged_rooms'])} rooms tagged)"
    )
    print(f"  recall (Bormann)     {result['recall']:.3f}")
    print(f"  precision (Bormann)  {result['precision']:.3f}")
    return 0
