"""``tourguide segment MAP.yaml [--tags TAGS] [--method semantic|basic] -o DIR``.

Segments any ROS map_server map into regions and writes a map bundle (docs/formats.md).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ...plugins.segmentation import METHODS, SegmentationParams, segment
from ...plugins.segmentation.tagsfile import load_tags
from ...robot.mapio import load_map
from ...robot.semantic_map import save_bundle


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", metavar="MAP.yaml", help="ROS map_server YAML (+ its image)")
    parser.add_argument(
        "--tags", metavar="TAGS", help="YAML/JSON list of {label, x, y, kind} in map coordinates"
    )
    parser.add_argument(
        "--method", choices=METHODS, default=None, help="default: segmentation.method of config"
    )
    parser.add_argument("--floor", default="1", help="floor name stored in the bundle")
    parser.add_argument("-o", "--out", metavar="DIR", required=True, help="bundle folder")
    parser.add_argument("--seed", type=int, default=None, help="k-means seed (default loop.seed)")


def run(args: argparse.Namespace) -> int:
    config = args.config
    section = config.get("segmentation", {})
    method = args.method or section.get("method", "semantic")
    grid = load_map(args.map)
    tags = load_tags(args.tags) if args.tags else []
    seed = args.seed if args.seed is not None else int(config.get("loop", {}).get("seed", 0))
    t0 = time.perf_counter()
    smap = segment(
        grid,
        tags,
        method,
        args.floor,
        SegmentationParams.from_config(section),
        np.random.default_rng(seed),
    )
    elapsed = time.perf_counter() - t0
    path = save_bundle([smap], args.out)
    named = sum(1 for r in smap.regions if r.label)
    print(
        f"{len(smap.regions)} regions ({named} named), {len(smap.boundaries)} boundaries, "
        f"{method} method, {elapsed:.2f} s; bundle: {path}"
    )
    for r in smap.regions:
        print(
            f"  {r.id:3d} {r.label or '-':20s} {r.type:10s} {r.area:8.1f} m²  "
            f"neighbours {r.neighbours}"
        )
    for note in smap.notes:
        print(f"note: {note}")
    return 0
