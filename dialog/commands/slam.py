"""``tourguide slam LOG -o DIR``: run SLAM offline on a CARMEN log or a ROS 1 bag.

The log is replayed through :class:`tourguide.robot.log_body.LogBody`; every frame goes to the
SLAM plug-in (the default one unless a plug-in overrides ``tourguide_slam_update``) with the
frame's raw scans as the scans without the guide. Writes to DIR the map of each floor
(``floor_<name>.yaml`` + ``.pgm``, ROS map_server), ``graph.json`` (the nodes) and
``trajectory.tum`` (one line per scan, with the scan's own timestamp), and prints a summary.

``--frame base`` (default) writes the robot's (base_link) poses; ``--frame laser`` writes the
pose of the first lidar's origin (base pose composed with the log's own mount transform).
The SLAM benchmark's relations were made by aligning the logged scans, so they relate scan
origins: use ``--frame laser`` to score them (it changes nothing when the mount is identity,
as in ACES and MIT CSAIL; Freiburg 79's bag mounts its laser 0.04 m ahead of base_link).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from ...plugins.manager import DEFAULT_PLUGINS, make_plugin_manager
from ...robot.body import BodyError
from ...robot.clock import VirtualClock
from ...robot.log_body import LogBody
from ...robot.messages import TrackingResult
from ..cli import UserError

SLAM_PLUGIN = "tourguide.slam"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", help="CARMEN log (.clf/.log) or ROS 1 bag (.bag)")
    parser.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--max-duration",
        type=float,
        default=None,
        metavar="S",
        help="process only the first S seconds of the log",
    )
    parser.add_argument("--scan-topic", action="append", default=None, help="bag scan topic(s)")
    parser.add_argument("--odom-topic", default="/odom", help="bag odometry topic")
    parser.add_argument(
        "--frame",
        choices=("base", "laser"),
        default="base",
        help="trajectory.tum holds the robot's poses (base) or the first lidar's (laser)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", metavar="FILE", help="also write the summary as JSON")


def run_log(
    path: str | Path,
    config: dict,
    out_dir: str | Path | None = None,
    max_duration: float | None = None,
    progress: bool = False,
    scan_topics: list[str] | None = None,
    odom_topic: str | None = "/odom",
    pose_frame: str = "base",
) -> dict:
    """Run SLAM over a log; return a summary (timings in s) and, with ``out_dir``, write the
    maps and ``trajectory.tum``. The plug-in object is under the key "plugin". The trajectory
    (under "trajectory") holds base poses, or with ``pose_frame="laser"`` the first lidar's
    origin; "lidar_mount" is that lidar's pose in the robot frame (x, y, theta)."""
    if pose_frame not in ("base", "laser"):
        raise ValueError(f"pose_frame must be 'base' or 'laser', not {pose_frame!r}")
    from ...plugins.slam.evaluation import write_tum

    issues: list[str] = []
    try:
        body = LogBody(
            path,
            max_duration=max_duration,
            scan_topics=scan_topics,
            odom_topic=odom_topic,
            on_issue=lambda i: issues.append(str(i)),
        )
    except BodyError as exc:
        raise UserError(str(exc)) from exc
    defaults = {SLAM_PLUGIN: DEFAULT_PLUGINS.get(SLAM_PLUGIN, "tourguide.plugins.slam:make_plugin")}
    pm = make_plugin_manager(config, defaults=defaults)
    clock = VirtualClock()
    pm.hook.tourguide_session_start(
        config=config, clock=clock, rng=np.random.default_rng(0), body=body
    )
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(unit="scan", file=sys.stderr, dynamic_ncols=True)
    first = last = None
    events = []
    t0 = time.perf_counter()
    c0 = time.process_time()
    try:
        while (frame := body.read()) is not None:
            clock.sleep_until(frame.time)
            first = frame.time if first is None else first
            last = frame.time
            tracking = TrackingResult(frame.time, scans_without_guide=frame.scans)
            state = pm.hook.tourguide_slam_update(frame=frame, tracking=tracking)
            if state is not None:
                events.extend(state.events)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        grids = {}
        plugin = pm.get_plugin(SLAM_PLUGIN)
        if out_dir is not None:
            grids = pm.hook.tourguide_slam_finalize(out_dir=Path(out_dir)) or {}
        elif plugin is not None and hasattr(plugin, "finish"):
            plugin.finish()  # the same final optimization, without writing files
        processing = time.perf_counter() - t0
        processing_cpu = time.process_time() - c0
        total = time.perf_counter() - t0
    finally:
        body.close()
    plugin = pm.get_plugin(SLAM_PLUGIN)
    summary: dict = {
        "log": str(path),
        "frames": body.frames_read,
        "log_duration_s": (last - first) if first is not None else 0.0,
        "processing_s": processing,
        "processing_cpu_s": processing_cpu,
        "total_s": total,
        "issues": issues,
        "events": [f"{e.time:.3f} {e.kind}: {e.message}" for e in events],
        "floors": sorted(grids),
        "plugin": plugin,
    }
    if plugin is not None and hasattr(plugin, "final_trajectory"):
        traj = plugin.final_trajectory()
        mount = body.lidars[0].pose if body.lidars else None
        summary["lidar_mount"] = None if mount is None else list(mount.as_tuple())
        if pose_frame == "laser" and mount is not None:
            traj = [(t, p.compose(mount)) for t, p in traj]
        st = plugin.stats
        nt = np.array(st.node_times) if st.node_times else np.zeros(1)
        nc = np.array(st.node_cpu_times) if st.node_cpu_times else np.zeros(1)
        summary.update(
            nodes=st.nodes,
            loop_closures=st.loop_closures,
            loop_attempts=st.loop_attempts,
            match_failures=st.match_failures,
            node_update_median_ms=float(np.median(nt) * 1e3),
            node_update_p99_ms=float(np.percentile(nt, 99) * 1e3),
            node_update_cpu_median_ms=float(np.median(nc) * 1e3),
            node_update_cpu_p99_ms=float(np.percentile(nc, 99) * 1e3),
            final=dict(st.final),
            frame_median_ms=float(np.median(st.frame_times) * 1e3) if st.frame_times else 0.0,
            trajectory=traj,
        )
        if out_dir is not None:
            write_tum(Path(out_dir) / "trajectory.tum", traj)
    dur = summary["log_duration_s"]
    summary["speed_ratio"] = dur / processing if processing > 0 else float("inf")
    summary["speed_ratio_cpu"] = dur / processing_cpu if processing_cpu > 0 else float("inf")
    return summary


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{out}: cannot create output folder: {exc.strerror}") from exc
    if not Path(args.log).exists():
        raise UserError(f"{args.log}: no such log")
    s = run_log(
        args.log,
        args.config,
        out,
        args.max_duration,
        progress=not args.no_progress,
        scan_topics=args.scan_topic,
        odom_topic=args.odom_topic,
        pose_frame=args.frame,
    )
    for issue in s["issues"][:20]:
        print(f"warning: {issue}", file=sys.stderr)
    if len(s["issues"]) > 20:
        print(f"warning: ... {len(s['issues']) - 20} more issues", file=sys.stderr)
    print(
        f"{s['frames']} scans, {s['log_duration_s']:.1f} s of log in {s['processing_s']:.1f} s "
        f"wall ({s['speed_ratio']:.1f}x real time), {s['processing_cpu_s']:.1f} s CPU "
        f"({s['speed_ratio_cpu']:.1f}x)"
    )
    if "nodes" in s:
        print(
            f"{s['nodes']} nodes, {s['loop_closures']} loop closures "
            f"({s['loop_attempts']} attempts); node update median / p99: CPU "
            f"{s['node_update_cpu_median_ms']:.1f} / {s['node_update_cpu_p99_ms']:.1f} ms, wall "
            f"{s['node_update_median_ms']:.1f} / {s['node_update_p99_ms']:.1f} ms"
        )
    for e in s["events"][:20]:
        print(f"event: {e}")
    print(f"wrote {', '.join(f'floor_{f}.yaml' for f in s['floors'])}, trajectory.tum to {out}")
    if args.json:
        keep = {k: v for k, v in s.items() if k not in ("plugin", "trajectory")}
        Path(args.json).write_text(json.dumps(keep, indent=2))
    return 0
