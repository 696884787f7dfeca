"""``tourguide track LOG --topic /scan -o tracks.csv``: run the person tracker offline.

Reads a ROS 1 bag (scans of ``--topic``; odometry from any nav_msgs/Odometry topic) or a
CARMEN log (FLASER/ROBOTLASER1 lines) and writes one ``t,id,x,y`` row per track and scan:
``t`` the scan's recorded time stamp (s), ``id`` the track id, ``x``/``y`` (m) in the laser's
frame as the recording gives it (the scans are used with an identity mount: no tf is applied).
When the log carries ground truth (``leg_tracker/msg/Person`` messages, as the annotated
leg-tracking bag does) the CLEAR-MOT scores are printed too. ``--guide`` writes only the
guide; when the lock is requested models the dialog (``plugins/tracking/offline.py``).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from ...plugins.tracking.logs import LogError
from ...plugins.tracking.offline import DialogModel, track_log
from ...plugins.tracking.tracker import METHODS, TrackingParams
from ..cli import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", metavar="LOG", help="ROS 1 bag (.bag) or CARMEN log")
    parser.add_argument("--topic", default="/scan", help="laser topic of a bag (default /scan)")
    parser.add_argument("-o", "--output", metavar="CSV", help="write t,id,x,y rows here")
    parser.add_argument(
        "--method", choices=METHODS, help="tracker method (default: [tracking] method)"
    )
    parser.add_argument(
        "--guide",
        action="store_true",
        help="write only the guide, locked when the guide would say 'I am in front of you' "
        "(first annotated scan; after a loss once the annotated guide is back in front)",
    )
    parser.add_argument(
        "--reply-s",
        type=float,
        default=2.0,
        metavar="S",
        help="--guide: seconds from the chair's prompt (after a loss) to the guide's answer "
        "(default 2.0)",
    )
    parser.add_argument("--max-scans", type=int, help="stop after this many scans")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    section = dict(args.config.get("tracking", {}))
    if args.method:
        section["method"] = args.method
    params = TrackingParams.from_config({**args.config, "tracking": section})
    path = Path(args.log)
    if not path.exists():
        raise UserError(f"{path}: no such file")
    if args.reply_s < 0:
        raise UserError(f"--reply-s must be >= 0, got {args.reply_s}")
    try:
        result = track_log(
            path,
            args.topic,
            params,
            mode="guide" if args.guide else "all",
            seed=int(args.config.get("loop", {}).get("seed", 0)),
            max_scans=args.max_scans,
            dialog=DialogModel(reply_s=args.reply_s),
        )
    except LogError as exc:
        raise UserError(str(exc)) from exc
    if result.scans == 0:
        raise UserError(f"{path}: no scans read (topic {args.topic!r})")
    if args.output:
        out = Path(args.output)
        if out.parent and not out.parent.exists():
            out.parent.mkdir(parents=True)
        with out.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["t", "id", "x", "y"])
            for t, i, x, y in result.rows:
                w.writerow([f"{t:.6f}", i, f"{x:.4f}", f"{y:.4f}"])
    ms = np.asarray(result.scan_ms)
    summary: dict[str, float | str] = {
        "method": params.method,
        "mode": "guide" if args.guide else "all",
        "scans": result.scans,
        "rows": len(result.rows),
        "tracks": len({r[1] for r in result.rows}),
        "scan_ms_p50": float(np.median(ms)),
        "scan_ms_p99": float(np.percentile(ms, 99)),
    }
    if args.guide:
        summary["guide_losses"] = result.guide_losses
        summary["relocks"] = result.relocks
        summary["lock_requests"] = result.lock_requests
    if result.score is not None:
        summary.update(result.score.as_dict())
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for k, v in summary.items():
            print(f"{k:16s} {v:.4f}" if isinstance(v, float) else f"{k:16s} {v}")
        if args.output:
            print(f"wrote {len(result.rows)} rows to {args.output}", file=sys.stderr)
    return 0
