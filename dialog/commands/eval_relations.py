"""``tourguide eval-relations TRAJECTORY.tum FILE.relations``: the Kümmerle et al. 2009 score.

For each relation ``t1 t2 x y z roll pitch yaw`` of the relations file, the trajectory's poses
at t1 and t2 are taken (the TUM line with that timestamp, within ``--tolerance`` seconds; when
there is none, linear interpolation between the neighbouring lines, counted as
"interpolated"; ``--no-interpolate`` skips such relations instead), their relative pose in the
frame of t1 is compared with the reference: translational error = norm of the position
difference (m), rotational error = |wrapped yaw difference| (printed in degrees). Prints the
mean and standard deviation of both and the number of relations matched.
"""

from __future__ import annotations

import argparse
import json

from ...plugins.slam.evaluation import read_relations, read_tum, score_relations


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("trajectory", help="TUM trajectory: timestamp x y z qx qy qz qw")
    parser.add_argument("relations", help="relations file: t1 t2 x y z roll pitch yaw")
    parser.add_argument(
        "--tolerance",
        type=float,
        default=1e-3,
        metavar="S",
        help="timestamp match tolerance in seconds (default 0.001)",
    )
    parser.add_argument(
        "--no-interpolate",
        action="store_true",
        help="skip relations whose timestamps are not in the trajectory",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    times, poses = read_tum(args.trajectory)
    rel = read_relations(args.relations)
    score = score_relations(
        times, poses, rel, tolerance=args.tolerance, interpolate=not args.no_interpolate
    )
    d = score.as_dict()
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print(
        f"relations matched: {score.matched} of {score.total} ({score.interpolated} interpolated)"
    )
    print(f"translational error: mean {d['trans_mean_m']:.4f} m, std {d['trans_std_m']:.4f} m")
    print(f"rotational error:    mean {d['rot_mean_deg']:.3f} deg, std {d['rot_std_deg']:.3f} deg")
    return 0 if score.matched else 1
