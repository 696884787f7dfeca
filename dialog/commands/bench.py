"""``tourguide bench [--json FILE] [--quick] [--only NAME...]``: the benchmark table.

Runs the scenario set (built-in tours and seeded procedural ones) and the standalone
benchmarks registered in ``tourguide.sim.bench``; prints one table (docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    parser.add_argument("--quick", action="store_true", help="fewer and shorter runs")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these registry entries")
    parser.add_argument("--procedural", type=int, metavar="N", help="number of procedural tours")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    from ...sim.bench import STANDALONE, TOUR_METRICS, format_table, run_bench

    if args.only:
        unknown = [n for n in args.only if n not in TOUR_METRICS and n not in STANDALONE]
        if unknown:
            known = ", ".join(sorted({*TOUR_METRICS, *STANDALONE}))
            raise UserError(f"--only: unknown {', '.join(unknown)} (known: {known})")
    results = run_bench(
        quick=args.quick,
        only=args.only,
        procedural=args.procedural,
        config=args.config,
        progress=not args.no_progress,
    )
    print(format_table(results))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
    return 0
