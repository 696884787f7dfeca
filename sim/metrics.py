"""The simulator's own tour metrics (registered as "sim" in ``tourguide.sim.bench``).

All are computed from ground truth of one finished ``TourRun``; see docs/benchmarks.md.
"""

from __future__ import annotations

import numpy as np

__all__ = ["tour_metrics"]


def tour_metrics(run) -> dict[str, float]:
    """Tour time and distance, collisions, the guide's waits and gap, the estimate's drift."""
    gt = run.body.groundtruth
    guide = run.guide
    out: dict[str, float] = {
        "tour_completed": float(run.completed),
        "tour_time_s": float(
            guide.done_since() if guide.done_since() is not None else run.sim_time
        ),
        "tour_distance_m": float(run.body.distance_travelled),
        "collisions": float(len(run.body.collisions)),
        "collisions_wall": float(sum(c.what == "wall" for c in run.body.collisions)),
        "collisions_people": float(sum(c.what != "wall" for c in run.body.collisions)),
        "guide_waits": float(guide.wait_count),
        "guide_wait_time_s": float(guide.wait_time),
        "guide_announcements": float(guide.announce_count),
        "guide_make_way": float(getattr(guide, "make_way_count", 0)),
        "run_realtime_factor": float(run.sim_time / run.wall_time) if run.wall_time > 0 else 0.0,
    }
    if gt:
        xy = np.array([(r["x"], r["y"]) for r in gt if "guide" in r])
        g = np.array([(r["guide"]["x"], r["guide"]["y"]) for r in gt if "guide" in r])
        if len(g) > 1:
            out["guide_distance_m"] = float(np.sum(np.hypot(*np.diff(g, axis=0).T)))
            leading = np.array([r["guide"]["phase"] == "lead" for r in gt if "guide" in r])
            gap = np.hypot(*(g - xy).T)
            if leading.any():
                out["guide_gap_mean_m"] = float(np.mean(gap[leading]))
                out["guide_gap_max_m"] = float(np.max(gap[leading]))
    if run.estimated and gt:
        # the estimate lives in its own frame (SLAM's map = odometry frame, origin at the
        # chair's start pose): compare in the world frame, at the same time stamp
        est = run.estimated_world()
        true = {round(float(r["t"]), 3): (r["x"], r["y"]) for r in gt}
        for row in est[::-1]:
            ref = true.get(round(float(row[0]), 3))
            if ref is not None:
                out["estimate_final_error_m"] = float(np.hypot(row[1] - ref[0], row[2] - ref[1]))
                break
    return out
