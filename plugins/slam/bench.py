"""SLAM benchmark functions for ``tourguide bench`` (registered in ``sim/bench.py``).

- :func:`relations_benchmark` (STANDALONE): runs SLAM through the log body on the public logs
  of Kümmerle et al. 2009 in ``../shared/data/slam`` and scores the trajectory against the
  relations files (mean translational error m, rotational error deg), with the speed (log
  duration / processing time, wall and process CPU) and the per-frame and per-node update
  times (median, p99, ms; nodes also in CPU time).
  ``quick`` runs only the MIT CSAIL log.
- :func:`tour_slam_metrics` (TOUR_METRICS): on a finished simulated tour, the absolute
  trajectory error (RMSE after rigid alignment) of SLAM's poses and, beside it, of the raw
  odometry (``slam_ate_rmse_m``, ``odom_ate_rmse_m``), and the occupancy grid compared with
  the world's true map: the fraction of true wall cells seen from the path that the SLAM grid
  reproduces within 0.1 m, and the fraction of SLAM wall cells with no true wall within 0.1 m;
  also the plug-in's per-frame and per-node update times (median, p99, ms).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...config import default_config
from ...robot.messages import Pose2D
from .evaluation import align_rigid, ate_rmse, read_relations, score_relations

__all__ = ["relations_benchmark", "tour_slam_metrics", "data_dir", "LOGS"]

#: short name → (log file, relations file) in ../shared/data/slam
LOGS = {
    "aces": ("aces.orig.bag", "aces.relations"),
    "fr079": ("fr079.orig.bag", "fr079.relations"),
    "mit": ("mit-csail.clf", "mit-csail.relations"),
}


def data_dir() -> Path:
    """``../shared/data`` relative to the repository root (the folder with pyproject.toml)."""
    here = Path(__file__).resolve()
    root = next((p for p in here.parents if (p / "pyproject.toml").exists()), here.parents[2])
    return root.parent / "shared" / "data"


def relations_benchmark(quick: bool = False) -> dict[str, float]:
    from ...dialog.commands.slam import run_log

    folder = data_dir() / "slam"
    if not folder.is_dir():
        return {"slam_relations_skipped": 1.0}
    out: dict[str, float] = {}
    names = ["mit"] if quick else list(LOGS)
    for name in names:
        log, rel = LOGS[name]
        # the relations relate scan origins (they come from aligned scans): score the lidar's
        # poses; the base_link figure is kept beside it (they differ only when the log's mount
        # is not identity: Freiburg 79's laser sits 0.04 m ahead)
        s = run_log(folder / log, default_config(), pose_frame="laser")
        relations = read_relations(folder / rel)
        traj = s["trajectory"]
        mount = s.get("lidar_mount")
        inv = Pose2D(*mount).inverse() if mount else Pose2D(0.0, 0.0, 0.0)
        times = np.array([t for t, _p in traj])
        poses = np.array([p.as_tuple() for _t, p in traj])
        score = score_relations(times, poses, relations).as_dict()
        base = np.array([p.compose(inv).as_tuple() for _t, p in traj])
        base_score = score_relations(times, base, relations).as_dict()
        out[f"slam_{name}_trans_mean_m"] = score["trans_mean_m"]
        out[f"slam_{name}_rot_mean_deg"] = score["rot_mean_deg"]
        out[f"slam_{name}_trans_mean_base_m"] = base_score["trans_mean_m"]
        out[f"slam_{name}_relations"] = score["matched"]
        out[f"slam_{name}_speed_x"] = s["speed_ratio"]
        out[f"slam_{name}_speed_cpu_x"] = s["speed_ratio_cpu"]
        out[f"slam_{name}_node_ms_median"] = s["node_update_median_ms"]
        out[f"slam_{name}_node_ms_p99"] = s["node_update_p99_ms"]
        out[f"slam_{name}_node_cpu_ms_median"] = s["node_update_cpu_median_ms"]
        out[f"slam_{name}_node_cpu_ms_p99"] = s["node_update_cpu_p99_ms"]
        out[f"slam_{name}_loop_closures"] = float(s["loop_closures"])
        ft = np.array(s["plugin"].stats.frame_times) * 1e3
        out[f"slam_{name}_frame_ms_median"] = float(np.median(ft))
        out[f"slam_{name}_frame_ms_p99"] = float(np.percentile(ft, 99))
    return out


def _walls_seen(grid, path_xy: np.ndarray, reach: float = 8.0) -> np.ndarray:
    """World-frame centres of occupied cells bordering free space within ``reach`` of the path."""
    from scipy import ndimage
    from scipy.spatial import cKDTree

    occ = grid.occupied()
    free = grid.free()
    border = occ & ndimage.binary_dilation(free)
    pts = grid.cell_to_world(np.argwhere(border))
    if len(pts) == 0 or len(path_xy) == 0:
        return pts
    d, _ = cKDTree(path_xy[:: max(1, len(path_xy) // 2000)]).query(pts)
    return pts[d <= reach]


def tour_slam_metrics(run) -> dict[str, float]:
    from scipy.spatial import cKDTree

    gt = run.groundtruth
    out: dict[str, float] = {}
    if not gt or not run.estimated:
        return out
    true_t = {round(r["t"], 3): r for r in gt}
    pairs = [(e, true_t[round(e[0], 3)]) for e in run.estimated if round(e[0], 3) in true_t]
    if len(pairs) < 2:
        return out
    est = np.array([[e[1], e[2]] for e, _r in pairs])
    ref = np.array([[r["x"], r["y"]] for _e, r in pairs])
    odo = np.array([r["odom"][:2] for _e, r in pairs])
    key = "slam_ate_rmse_m" if run.estimate_source == "slam" else "estimate_ate_rmse_m"
    out[key] = ate_rmse(est, ref)
    out["odom_ate_rmse_m"] = ate_rmse(odo, ref)
    session = getattr(run, "session", None)
    pm = getattr(session, "pm", None)
    if pm is None or run.estimate_source != "slam":
        return out
    plugin = pm.get_plugin("tourguide.slam")
    stats = getattr(plugin, "stats", None)
    if stats is not None and stats.frame_times and stats.node_times:
        ft = np.array(stats.frame_times) * 1e3
        nt = np.array(stats.node_times) * 1e3
        out["slam_frame_ms_median"] = float(np.median(ft))
        out["slam_frame_ms_p99"] = float(np.percentile(ft, 99))
        out["slam_node_ms_median"] = float(np.median(nt))
        out["slam_node_ms_p99"] = float(np.percentile(nt, 99))
        if stats.node_cpu_times:
            nc = np.array(stats.node_cpu_times) * 1e3
            out["slam_node_cpu_ms_median"] = float(np.median(nc))
            out["slam_node_cpu_ms_p99"] = float(np.percentile(nc, 99))
        out["slam_loop_closures"] = float(stats.loop_closures)
    grid = pm.hook.tourguide_slam_grid(floor=None)
    if grid is None:
        return out
    rot, off = align_rigid(est, ref)
    slam_walls = grid.cell_to_world(np.argwhere(grid.occupied())) @ rot.T + off
    true_walls = _walls_seen(run.world.grid, ref)
    if len(slam_walls) == 0 or len(true_walls) == 0:
        return out
    d_true, _ = cKDTree(slam_walls).query(true_walls)
    d_slam, _ = cKDTree(run.world.grid.cell_to_world(np.argwhere(run.world.grid.occupied()))).query(
        slam_walls
    )
    out["slam_walls_reproduced"] = float(np.mean(d_true <= 0.1))
    out["slam_walls_false"] = float(np.mean(d_slam > 0.1))
    return out
