"""``tourguide transcript FILE...``: run scripted dialog transcripts and check the replies."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from ..transcript import run_transcript


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "files", nargs="+", metavar="FILE", help="transcript YAML files (docs/formats.md)"
    )
    parser.add_argument(
        "--bundle-dir", metavar="DIR", help="where tour records and maps go (default: temporary)"
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="print every turn's replies")


def run(args: argparse.Namespace) -> int:
    failed = 0
    for name in args.files:
        out = (
            Path(args.bundle_dir)
            if args.bundle_dir
            else Path(tempfile.mkdtemp(prefix="tourguide-transcript-"))
        )
        transcript, results = run_transcript(name, out / Path(name).stem)
        bad = [r for r in results if not r.ok]
        print(f"{'PASS' if not bad else 'FAIL'} {name} ({transcript.name}): {len(results)} turns")
        for r in results:
            if args.verbose and r.robot:
                print(f"    line {r.line} {r.directive}: " + " | ".join(r.robot))
            for f in r.failures:
                print(f"    line {r.line} ({r.directive}): {f}")
        failed += bool(bad)
    print(f"{len(args.files) - failed} passed, {failed} failed")
    return 1 if failed else 0
