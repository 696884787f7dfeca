"""Tracking and following measured on the simulator (``tourguide.sim``).

- :func:`tour_metrics` (``TOUR_METRICS["tracking"]``): from one finished ``TourRun`` —
  collisions, guide losses per km, tour time relative to the guide alone, mean distance to
  the guide while following, per-scan cost of tracking + following inside the run, and
  CLEAR-MOT of the tracker against the simulator's ground truth.
- :func:`record_stretch`: play the first ``seconds`` of a tour with only the tracking and
  following stages (SLAM, segmentation and navigation do not change what the chair does in
  tour mode, so they are disabled) and keep every frame; used by the scenario tests and the
  replay timing.
- :func:`replay_timing`: tracker + follower replayed in a tight loop on a recorded stretch
  (same frames, same guide locks): the per-scan cost without the simulator and the rest of
  the program competing for the core (``STANDALONE["tracking_replay"]``).

Frames: ground truth is in the map frame; every ground-truth person is brought into the
chair's true robot frame of the same step before it is compared with the tracker's
robot-frame estimates.
"""

from __future__ import annotations

import copy
import math
import statistics
import time as _time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...robot.messages import EventKind, Pose2D
from ..following import Follower
from .clearmot import DEFAULT_GATE, ClearMot
from .tracker import PeopleTracker

__all__ = [
    "tour_metrics",
    "guide_alone_time",
    "clear_mot_on_groundtruth",
    "record_stretch",
    "Stretch",
    "replay_timing",
    "replay_benchmark",
    "SCORE_RADIUS",
    "loss_diagnosis",
    "with_guide",
]

#: people are scored within this distance (m) of the chair (the tracker's track_radius)
SCORE_RADIUS = 3.0
#: stages that do not influence the chair in tour mode (disabled for fast stretches)
TOUR_ONLY_DISABLE = ["tourguide.slam", "tourguide.segmentation", "tourguide.navigation"]


def _plugin(run, name: str):
    session = getattr(run, "session", None)
    if session is None:
        return None
    return session.pm.get_plugin(name)


def guide_alone_time(run) -> tuple[float, float]:
    """(chair tour time, guide-alone time), s, from the ground-truth log.

    The chair's tour time runs from the guide's first "follow me" (the first step in phase
    ``lead``) to the finishing line (or the end of the run). The guide walking the same
    route alone would not have spent the steps in which it waited for the chair (activity
    ``waiting``: the chair fell more than 4 m behind, or had not come close at a stop) nor
    the steps in which it walked back to the chair and announced itself again after the
    chair lost it (phases ``approach``/``announce`` after the first lead); everything else
    (walking, its scripted pauses, speaking, dwelling, answering) it would have done too.
    """
    gt = run.body.groundtruth
    dt = 1.0 / run.body.settings.rate_hz
    start = None
    lost = 0
    for rec in gt:
        g = rec.get("guide")
        if g is None:
            continue
        if start is None:
            if g["phase"] == "lead":
                start = rec["t"]
            continue
        if g["activity"] == "waiting" or g["phase"] in ("approach", "announce"):
            lost += 1
    if start is None:
        return 0.0, 0.0
    done = run.guide.done_since()
    end = done if done is not None else run.sim_time
    total = max(0.0, end - start)
    return total, max(1e-9, total - lost * dt)


def _visible(world, chair: Pose2D, mounts, xy: np.ndarray) -> bool:
    """Whether a straight line from either lidar to ``xy`` (map frame) stays in free space."""
    for m in mounts:
        s = chair.compose(m)
        if world.segment_clear(np.array([s.x, s.y]), xy, 0.02):
            return True
    return False


def clear_mot_on_groundtruth(run, radius: float = SCORE_RADIUS) -> dict[str, float]:
    """CLEAR-MOT (gate 0.75 m) of the tracker's reported people against every simulated
    person (guide, pedestrians, standing people; other wheelchairs are not people and are
    left out) within ``radius`` of the chair and in a lidar's line of sight, in the chair's
    true robot frame, one scored frame per step. Hypotheses matched to a person beyond
    ``radius`` and unmatched hypotheses beyond ``radius`` are "don't care" (the guide's
    track lives to 8 m). Also the guide alone (``mota_guide``): the tracker's guide against
    the true guide while the chair follows (any distance, in sight)."""
    tp = _plugin(run, "tourguide.tracking")
    if tp is None or not tp.log.times:
        return {}
    log = tp.log
    gt = {round(r["t"], 4): r for r in run.body.groundtruth}
    mounts = [m.pose for m in run.body.lidars]
    world = run.world
    following = _following_times(run)
    every = ClearMot(DEFAULT_GATE)
    guide_sc = ClearMot(DEFAULT_GATE)
    for t, people, gid in zip(log.times, log.people, log.guide, strict=True):
        rec = gt.get(round(t, 4))
        if rec is None:
            continue
        chair = Pose2D(rec["x"], rec["y"], rec["theta"])
        objs: dict[int, tuple[float, float]] = {}
        far: dict[int, tuple[float, float]] = {}
        agents = []
        if "guide" in rec:
            agents.append((0, rec["guide"]["x"], rec["guide"]["y"]))
        for i, p in enumerate(rec.get("people", ()), start=1):
            if p["kind"] != "wheelchair":
                agents.append((i, p["x"], p["y"]))
        for i, x, y in agents:
            local = chair.inverse_transform_points(np.array([[x, y]]))[0]
            d = float(np.hypot(*local))
            if d > 8.5 or not _visible(world, chair, mounts, np.array([x, y])):
                continue
            (objs if d <= radius else far)[i] = (float(local[0]), float(local[1]))
        hyps = {pid: (x, y) for pid, x, y in people}
        # don't-care: hypotheses beyond the radius, and those tracking a person beyond it
        keep = {}
        for pid, (x, y) in hyps.items():
            if math.hypot(x, y) > radius + 0.3:
                continue
            d_far = min((math.hypot(x - a, y - b) for a, b in far.values()), default=math.inf)
            d_in = min((math.hypot(x - a, y - b) for a, b in objs.values()), default=math.inf)
            if d_far <= DEFAULT_GATE and d_far < d_in:
                continue
            keep[pid] = (x, y)
        every.add(objs, keep)
        if t in following and 0 in (objs | far):
            g = (objs | far)[0]
            hyp = {gid: hyps[gid]} if gid is not None and gid in hyps else {}
            guide_sc.add({0: g}, hyp)
    r = every.result()
    out = {
        "mota": r.mota,
        "motp_m": r.motp,
        "id_switches": float(r.id_switches),
        "mot_misses": float(r.misses),
        "mot_false_positives": float(r.false_positives),
        "mot_objects": float(r.objects),
    }
    g = guide_sc.result()
    if g.objects:
        out.update(
            mota_guide=g.mota,
            motp_m_guide=g.motp,
            id_switches_guide=float(g.id_switches),
        )
    return out


def _following_times(run) -> set[float]:
    fp = _plugin(run, "tourguide.following")
    if fp is None:
        return set()
    return {t for t, _ms, _why in fp.log}


def tour_metrics(run) -> dict[str, float]:
    """The issue's tracking/following metrics of one finished simulated tour (see the module
    docstring and docs/tracking.md, "Simulator figures")."""
    body = run.body
    out: dict[str, float] = {}
    out["collisions"] = float(len(body.collisions))
    gt = body.groundtruth
    moving = 0
    by_t = {round(r["t"], 4): r for r in gt}
    for c in body.collisions:
        prev = by_t.get(round(c.time - body.dt, 4))
        if prev is not None and (abs(prev["v"]) > 0.02 or abs(prev["w"]) > 0.02):
            moving += 1
    out["collisions_while_moving"] = float(moving)
    session = run.session
    losses = stops = prompts = 0
    if session is not None:
        losses = sum(e.kind == EventKind.GUIDE_LOST for e in session.events)
        stops = sum(e.kind == EventKind.COLLISION_STOP for e in session.events)
        prompts = sum(e.kind == EventKind.GUIDE_HIDDEN for e in session.events)
    km = body.distance_travelled / 1000.0
    out["guide_losses"] = float(losses)
    out["guide_losses_per_km"] = losses / km if km > 0 else float("nan")
    out["collision_stops"] = float(stops)
    out["guide_hidden_prompts"] = float(prompts)  # "Please stay in view." (hidden_prompt_s)
    total, alone = guide_alone_time(run)
    out["tour_time_ratio"] = total / alone if alone > 1e-6 else float("nan")
    # the follower's frame times are the raw sums of dt (5.800000000000015), the ground
    # truth is keyed rounded: compare both rounded (raw against rounded matched 2 of 2248
    # following frames in the care home's first 60 s)
    following = {round(t, 4) for t in _following_times(run)}
    dists = [
        math.hypot(r["guide"]["x"] - r["x"], r["guide"]["y"] - r["y"])
        for r in gt
        if "guide" in r and round(r["t"], 4) in following and r["guide"]["phase"] == "lead"
    ]
    out["follow_distance_mean_m"] = float(np.mean(dists)) if dists else float("nan")
    out["follow_distance_samples"] = float(len(dists))
    tp = _plugin(run, "tourguide.tracking")
    fp = _plugin(run, "tourguide.following")
    if tp is not None and fp is not None and tp.log.ms:
        track_ms = dict(zip(tp.log.times, tp.log.ms, strict=True))
        per_scan = [track_ms.get(t, 0.0) + ms for t, ms, _why in fp.log]
        if per_scan:
            out["scan_ms_p50"] = float(np.median(per_scan))
            out["scan_ms_p99"] = float(np.percentile(per_scan, 99))
        if len(fp.cpu_ms) == len(fp.log) and per_scan:
            track_cpu = dict(zip(tp.log.times, tp.log.cpu_ms, strict=True))
            pairs = zip(fp.log, fp.cpu_ms, strict=True)
            cpu = [track_cpu.get(t, 0.0) + c for (t, _ms, _w), c in pairs]
            out["scan_cpu_ms_p50"] = float(np.median(cpu))
            out["scan_cpu_ms_p99"] = float(np.percentile(cpu, 99))
    out.update(clear_mot_on_groundtruth(run))
    return out


def loss_diagnosis(run) -> list[dict[str, Any]]:
    """Why the guide was lost, where the chair stopped for safety and where the guide had to
    wait: one record per GUIDE_LOST and COLLISION_STOP event, wall contact and waiting
    episode (``guide_waited``: >= 0.5 s, with the follower's command reasons from 5 s before
    it) of a finished run; for events — its time (s), the chair's and the
    guide's true positions (map frame, m), their distance, whether a lidar had a line of sight
    to the guide then, the guide's activity, the tracker's last guide estimate (robot frame)
    and its error against the truth, and for losses how long before the event the tracker's
    guide estimate was last within 0.5 m of the true guide (``last_good_s``: small = hidden
    guide timed out, large = the filter had latched onto something else)."""
    session = run.session
    if session is None:
        return []
    gt = run.body.groundtruth
    by_t = {round(r["t"], 4): r for r in gt}
    times = sorted(by_t)
    mounts = [m.pose for m in run.body.lidars]
    tp = _plugin(run, "tourguide.tracking")
    est: dict[float, tuple[float, float] | None] = {}
    if tp is not None:
        for t, people, gid in zip(tp.log.times, tp.log.people, tp.log.guide, strict=True):
            pos = next(((x, y) for pid, x, y in people if pid == gid), None)
            est[round(t, 4)] = pos
    out: list[dict[str, Any]] = []
    for e in session.events:
        if e.kind not in (EventKind.GUIDE_LOST, EventKind.COLLISION_STOP):
            continue
        k = int(np.searchsorted(times, round(e.time, 4)))
        rec = by_t[times[min(k, len(times) - 1)]]
        row: dict[str, Any] = {"t": round(e.time, 3), "kind": e.kind.value}
        chair = Pose2D(rec["x"], rec["y"], rec["theta"])
        row.update(chair=(rec["x"], rec["y"], rec["theta"]), v=rec["v"], w=rec["w"])
        g = rec.get("guide")
        if g is not None:
            gl = chair.inverse_transform_points(np.array([[g["x"], g["y"]]]))[0]
            row.update(
                guide=(g["x"], g["y"]),
                guide_local=(round(float(gl[0]), 2), round(float(gl[1]), 2)),
                distance=round(float(np.hypot(*gl)), 2),
                in_sight=_visible(run.world, chair, mounts, np.array([g["x"], g["y"]])),
                activity=g["activity"],
            )
        if e.kind == EventKind.GUIDE_LOST:
            row["estimate"] = (e.data.get("x"), e.data.get("y"))
            last_good = None
            for tt in reversed(times[: k + 1]):
                if e.time - tt > 10.0:
                    break
                pos, r2 = est.get(tt), by_t[tt]
                if pos is None or "guide" not in r2:
                    continue
                ch = Pose2D(r2["x"], r2["y"], r2["theta"])
                gxy = np.array([[r2["guide"]["x"], r2["guide"]["y"]]])
                gl2 = ch.inverse_transform_points(gxy)[0]
                if math.hypot(pos[0] - gl2[0], pos[1] - gl2[1]) < 0.5:
                    last_good = round(e.time - tt, 2)
                    break
            row["last_good_s"] = last_good
            # the 3 s before the loss every 0.25 s: (t, true guide x, y, estimate x, y, in sight)
            trace = []
            for tt in times[max(0, k - 120) : k + 1 : 10]:
                r2 = by_t[tt]
                if "guide" not in r2:
                    continue
                ch = Pose2D(r2["x"], r2["y"], r2["theta"])
                gxy = np.array([[r2["guide"]["x"], r2["guide"]["y"]]])
                gl2 = ch.inverse_transform_points(gxy)[0]
                pos = est.get(tt)
                trace.append(
                    [
                        tt,
                        round(float(gl2[0]), 2),
                        round(float(gl2[1]), 2),
                        None if pos is None else round(pos[0], 2),
                        None if pos is None else round(pos[1], 2),
                        _visible(run.world, ch, mounts, gxy[0]),
                    ]
                )
            row["trace"] = trace
            if g is not None and row["estimate"][0] is not None:
                row["estimate_error"] = round(
                    math.hypot(row["estimate"][0] - gl[0], row["estimate"][1] - gl[1]), 2
                )
        out.append(row)
    # where the tour time went: episodes (>= 0.5 s) of the guide waiting for the chair, with
    # the follower's command reasons from 5 s before the episode to its end
    fp = _plugin(run, "tourguide.following")
    why = [(t, r) for t, _ms, r in fp.log] if fp is not None else []
    wt = np.array([t for t, _r in why]) if why else np.zeros(0)
    start = None
    for tt in times + [math.inf]:
        g = by_t[tt].get("guide") if tt in by_t else None
        waiting = g is not None and g["activity"] == "waiting"
        if waiting and start is None:
            start = tt
        elif not waiting and start is not None:
            if tt - start >= 0.5:
                lo, hi = np.searchsorted(wt, start - 5.0), np.searchsorted(wt, tt)
                reasons: dict[str, int] = {}
                for _t, r in why[lo:hi]:
                    reasons[r] = reasons.get(r, 0) + 1
                rec = by_t[start]
                chair = (rec["x"], rec["y"], rec["theta"])
                gd = rec["guide"]
                out.append(
                    {
                        "t": round(start, 3),
                        "kind": "guide_waited",
                        "seconds": round(min(tt, times[-1]) - start, 2),
                        "chair": chair,
                        "distance": round(math.hypot(gd["x"] - chair[0], gd["y"] - chair[1]), 2),
                        "reasons": dict(sorted(reasons.items(), key=lambda kv: -kv[1])[:6]),
                    }
                )
            start = None
    for c in run.body.collisions:
        k = int(np.searchsorted(times, round(c.time, 4)))
        rec = by_t[times[min(k, len(times) - 1)]]
        out.append(
            {
                "t": round(c.time, 3),
                "kind": "contact",
                "what": str(getattr(c, "what", "")),
                "chair": (rec["x"], rec["y"], rec["theta"]),
                "v": rec["v"],
                "w": rec["w"],
                "cmd": rec["cmd"],
            }
        )
    return sorted(out, key=lambda r: r["t"])


# --------------------------------------------------------------------------- stretches


@dataclass
class Stretch:
    """A recorded stretch of a simulated tour: the TourRun-like pieces the metrics need
    (``body``, ``guide``, ``session``, ``tour``, ``sim_time``) and the frames."""

    tour: Any
    body: Any
    guide: Any
    session: Any
    seconds: float
    wall_time: float
    frames: list = field(default_factory=list)

    @property
    def world(self):
        return self.tour.world

    @property
    def sim_time(self) -> float:
        return self.body.time


def record_stretch(
    tour: Any = "care_home",
    seconds: float = 40.0,
    method: str | None = None,
    config: dict[str, Any] | None = None,
    seed: int | None = None,
    record_frames: bool = False,
) -> Stretch:
    """Play the first ``seconds`` of ``tour`` (name, path or TourScript) through a Session
    with only the tracking and following stages (and the dialog); ``method`` selects the
    tracker (None: the configuration's). Ends early 2 s after the guide's finishing line.
    Returns a Stretch that :func:`tour_metrics` accepts."""
    from ...config import default_config
    from ...sim.scenario import build_sim, sim_session
    from ...sim.tour import TourScript, load_tour

    if not isinstance(tour, TourScript):
        tour = load_tour(tour)
    cfg = copy.deepcopy(config) if config is not None else default_config()
    if method is not None:
        cfg.setdefault("tracking", {})["method"] = method
    plugins = cfg.setdefault("plugins", {})
    plugins["disable"] = sorted(set(plugins.get("disable", [])) | set(TOUR_ONLY_DISABLE))
    seed = tour.seed if seed is None else int(seed)
    body, guide = build_sim(tour, cfg, np.random.default_rng(seed))
    session = sim_session(cfg, body, guide, seed)
    tp = session.pm.get_plugin("tourguide.tracking")
    tp.record_frames = record_frames
    w0 = _time.perf_counter()
    while body.time < seconds:
        if not session.step():
            break
        done = guide.done_since()
        if done is not None and body.time >= done + 2.0:
            break
    wall = _time.perf_counter() - w0
    return Stretch(tour, body, guide, session, seconds, wall, list(tp.log.frames))


def replay_timing(stretch: Stretch, repeats: int = 5) -> dict[str, float]:
    """Replay the recorded frames through a fresh tracker and follower (same parameters,
    same guide lock times, the follower called on the frames where the session followed),
    timing tracking + following per frame; medians over ``repeats`` of the per-run p50 and
    p99 (ms), wall clock (``scan_ms_*``) and the thread's CPU time (``scan_cpu_ms_*``: what
    the stage itself costs, whatever else the machine's cores are doing)."""
    if not stretch.frames:
        raise ValueError("record_stretch(..., record_frames=True) keeps no frames otherwise")
    session = stretch.session
    tp = session.pm.get_plugin("tourguide.tracking")
    fp = session.pm.get_plugin("tourguide.following")
    locks = [t for t, ok in tp.log.locks if ok]
    follow_t = {t for t, _ms, _why in fp.log}
    p50, p99, c50, c99 = [], [], [], []
    for rep in range(repeats):
        tracker = PeopleTracker(tp.params, np.random.default_rng(rep))
        follower = Follower(fp.params, stretch.body.footprint)
        pending = list(locks)
        ms, cpu = [], []
        for frame in stretch.frames:
            odo = frame.odometry
            t0 = _time.perf_counter()
            c0 = _time.thread_time()
            res = tracker.update(frame.time, odo.pose if odo else None, tuple(frame.scans))
            if pending and frame.time >= pending[0]:
                pending.pop(0)
                tracker.lock_guide(frame.time)
            if frame.time in follow_t:
                follower.command(frame, res)
                ms.append((_time.perf_counter() - t0) * 1e3)
                cpu.append((_time.thread_time() - c0) * 1e3)
        if ms:
            p50.append(float(np.median(ms)))
            p99.append(float(np.percentile(ms, 99)))
            c50.append(float(np.median(cpu)))
            c99.append(float(np.percentile(cpu, 99)))
    return {
        "scan_ms_p50": statistics.median(p50),
        "scan_ms_p99": statistics.median(p99),
        "scan_cpu_ms_p50": statistics.median(c50),
        "scan_cpu_ms_p99": statistics.median(c99),
        "replay_frames": float(len(stretch.frames)),
    }


def replay_benchmark(quick: bool = False) -> dict[str, float]:
    """STANDALONE ``tracking_replay``: the per-scan cost of tracking + following on a
    recorded 60 s stretch of the care-home tour (30 s when ``quick``), for the thesis
    baseline (:data:`BASELINE`), the shipped defaults (``best``) and the ``cv`` method,
    median over 5 replays (3 when ``quick``)."""
    out: dict[str, float] = {}
    for cname in ("thesis", "best", "cv"):
        cfg = config_with(CONFIGS[cname])
        st = record_stretch("care_home", 30.0 if quick else 60.0, config=cfg, record_frames=True)
        r = replay_timing(st, 3 if quick else 5)
        for k in ("scan_ms_p50", "scan_ms_p99", "scan_cpu_ms_p50", "scan_cpu_ms_p99"):
            out[f"replay_{k}_{cname}"] = r[k]
    return out


# --------------------------------------------------------------------------- tour sets

#: The thesis baseline on the simulator: the tracker as published (no occlusion handling,
#: 0.4 m gate, 1 s timeout) and the follower of the second pass (seed 001's TV ratios with
#: R_GAP, 0.6 m side-gap reference, θ_BIAS 100°, RV_max 1.2, 2 m standoff, trail goal and the
#: swept footprint check, which are safety and path choices rather than tracking).
BASELINE: dict[str, dict[str, Any]] = {
    "tracking": {
        "method": "thesis",
        "guide_occlusion": False,
        "guide_gate_growth": 0.0,
        "guide_max_gate": 1.2,
        "lock_recent_s": 0.0,
        "lock_person_like": False,
        "lock_wide_half_angle_deg": 0.0,
        "lock_near_distance": 0.0,
        "guide_reach_speed": 0.0,
        "guide_coast_tau_s": 0.0,
        "guide_reacquire_new": False,
        "static_evidence": False,
    },
    "following": {
        "speed_match": False,
        "standoff_narrow": 0.0,
        "standoff": 2.0,
        "side_gap_ref": 0.6,
        "bias_deg": 100.0,
        "max_rot_vel": 1.2,
        "escape_speed": 0.0,
        "prefer_open": False,
        "side_gap_floor": 0.0,
        "turn_when_blocked": False,
        "memory_s": 0.0,
        "stop_notice_s": 0.0,
        "stop_rearm_s": 0.0,
    },
}
#: configurations compared by :func:`tour_set_benchmark` (overrides over defaults.toml)
CONFIGS: dict[str, dict[str, dict[str, Any]]] = {
    "thesis": BASELINE,
    "best": {},  # defaults.toml as shipped
    "cv": {"tracking": {"method": "cv"}},
}


def tour_set(quick: bool = False, seeds: int = 20) -> list[tuple[str, Any, float]]:
    """The stretches of the tour-set benchmark: (name, tour, seconds). Both built-in tours
    (the first 300 s; 90 s when ``quick``) and ``seeds`` procedural tours with three
    pedestrians (6 rooms; the first 120 s, 45 s when ``quick``; 2 seeds when ``quick``)."""
    from ...sim.procedural import procedural_tour

    out: list[tuple[str, Any, float]] = []
    for name in ("care_home", "office"):
        out.append((name, name, 90.0 if quick else 300.0))
    for seed in range(2 if quick else seeds):
        out.append(
            (
                f"proc{seed}",
                procedural_tour(seed, n_rooms=6, pedestrians=3),
                45.0 if quick else 120.0,
            )
        )
    return out


def config_with(overrides: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """defaults.toml with the given section overrides."""
    from ...config import default_config

    cfg = default_config()
    for section, values in overrides.items():
        cfg.setdefault(section, {}).update(values)
    return cfg


def with_guide(tour: Any, **settings: Any) -> Any:
    """``tour`` (name, path or TourScript) as a TourScript whose guide settings
    (``GuideSettings`` fields, e.g. ``speed`` in m/s) are replaced by ``settings``."""
    import dataclasses

    from ...sim.tour import TourScript, load_tour

    if not settings:
        return tour
    tour = copy.copy(tour if isinstance(tour, TourScript) else load_tour(tour))
    tour.guide = dataclasses.replace(tour.guide, **settings)
    return tour


def run_stretch_metrics(
    tour: Any,
    seconds: float,
    overrides: dict[str, dict[str, Any]],
    diagnose: bool = False,
    guide: dict[str, Any] | None = None,
    sim_seed: int = 0,
) -> dict:
    """:func:`tour_metrics` of one stretch under a configuration, plus the distance the chair
    travelled (m), the guide-alone and chair tour times (s) for pooling, the process CPU time
    of the stretch (s) and, with ``diagnose``, :func:`loss_diagnosis` under ``diagnosis``.
    ``guide``: guide settings replaced in the tour (:func:`with_guide`). ``sim_seed``: added
    to the tour's seed (0: the tour's own run; others: the same tour and configuration with
    other sensor noise, pedestrians' choices and particle draws)."""
    from ...sim.tour import TourScript, load_tour

    c0 = _time.process_time()
    tour = with_guide(tour, **(guide or {}))
    if not isinstance(tour, TourScript):
        tour = load_tour(tour)
    cfg = config_with(overrides)
    st = record_stretch(
        tour, seconds, cfg["tracking"]["method"], config=cfg, seed=tour.seed + int(sim_seed)
    )
    m = tour_metrics(st)
    total, alone = guide_alone_time(st)
    m.update(
        distance_m=float(st.body.distance_travelled),
        tour_time_s=total,
        guide_alone_s=alone,
        wall_s=st.wall_time,
        cpu_s=_time.process_time() - c0,
    )
    if diagnose:
        m["diagnosis"] = loss_diagnosis(st)
    return m


def pool(runs: list[dict[str, float]]) -> dict[str, float]:
    """Pool per-stretch metrics: collisions and losses summed, losses per km over the total
    distance, tour time ratio = total chair time / total guide-alone time, follow distance
    and per-scan times as medians of the stretches, MOTA/MOTP weighted by the number of
    ground-truth objects."""
    if not runs:
        return {}
    km = sum(r.get("distance_m", 0.0) for r in runs) / 1000.0
    losses = sum(r.get("guide_losses", 0.0) for r in runs)
    alone = sum(r.get("guide_alone_s", 0.0) for r in runs)
    objs = [r.get("mot_objects", 0.0) for r in runs]
    wsum = sum(objs) or 1.0

    def med(key: str) -> float:
        vals = [r[key] for r in runs if key in r and math.isfinite(r[key])]
        return float(np.median(vals)) if vals else float("nan")

    return {
        "stretches": float(len(runs)),
        "distance_km": km,
        "collisions": float(sum(r.get("collisions", 0.0) for r in runs)),
        "collisions_while_moving": float(sum(r.get("collisions_while_moving", 0.0) for r in runs)),
        "collision_stops": float(sum(r.get("collision_stops", 0.0) for r in runs)),
        "guide_losses": float(losses),
        "guide_losses_per_km": losses / km if km > 0 else float("nan"),
        "tour_time_ratio": sum(r.get("tour_time_s", 0.0) for r in runs) / alone
        if alone > 0
        else float("nan"),
        "tour_time_ratio_max": max(r.get("tour_time_ratio", float("nan")) for r in runs),
        "follow_distance_mean_m": med("follow_distance_mean_m"),
        "scan_ms_p50": med("scan_ms_p50"),
        "scan_ms_p99": med("scan_ms_p99"),
        "scan_cpu_ms_p50": med("scan_cpu_ms_p50"),
        "scan_cpu_ms_p99": med("scan_cpu_ms_p99"),
        "mota": sum(r.get("mota", 0.0) * w for r, w in zip(runs, objs, strict=True)) / wsum,
        "motp_m": sum(r.get("motp_m", 0.0) * w for r, w in zip(runs, objs, strict=True)) / wsum,
        "mota_guide": med("mota_guide"),
    }


def tour_set_benchmark(quick: bool = False) -> dict[str, float]:
    """STANDALONE ``tracking_tours``: tracking + following only (dialog on; SLAM,
    segmentation and navigation off) on :func:`tour_set`, for the thesis baseline and the
    shipped defaults ("best"); pooled with :func:`pool`; keys ``<metric>_<config>``.
    The full set is long (about 2 × 3000 s of simulated time; about real time on a loaded
    2-core machine); ``quick`` plays 4 short stretches."""
    out: dict[str, float] = {}
    stretches = tour_set(quick)
    for cname in ("thesis", "best"):
        runs = [run_stretch_metrics(t, s, CONFIGS[cname]) for _n, t, s in stretches]
        for k, v in pool(runs).items():
            out[f"{k}_{cname}"] = v
    return out


def _parse_sets(items: list[str]) -> dict[str, dict[str, Any]]:
    """``SECTION.KEY=VALUE`` strings (VALUE in TOML syntax) as section overrides."""
    import tomllib

    out: dict[str, dict[str, Any]] = {}
    for item in items:
        key, sep, value = item.partition("=")
        section, dot, name = key.strip().rpartition(".")
        if not sep or not dot:
            raise ValueError(f"--set {item!r}: expected SECTION.KEY=VALUE")
        try:
            parsed = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value.strip()
        out.setdefault(section, {})[name] = parsed
    return out


def _merge(a: dict[str, dict[str, Any]], b: dict[str, dict[str, Any]]) -> dict:
    out = {k: dict(v) for k, v in a.items()}
    for k, v in b.items():
        out.setdefault(k, {}).update(v)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m tourguide.plugins.tracking.simbench``: play stretches of the tour set for
    some configurations, one JSON line per (config, stretch) appended to ``--out`` (partial
    results survive an interrupted run), then the pooled table per configuration."""
    import argparse
    import json

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--configs", nargs="+", default=["thesis", "best"], choices=sorted(CONFIGS))
    ap.add_argument("--only", nargs="*", default=None, help="stretch names (care_home, proc3)")
    ap.add_argument("--seeds", type=int, default=20, help="procedural seeds")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seconds", type=float, default=None, help="override every stretch's length")
    ap.add_argument("--out", default="tracking_tours.jsonl")
    ap.add_argument(
        "--diagnose", action="store_true", help="print why each loss / safety stop happened"
    )
    ap.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="extra override on every configuration (TOML value), e.g. following.max_rot_vel=2.0",
    )
    ap.add_argument(
        "--guide-speed",
        type=float,
        default=None,
        help="the simulated guide's leading pace (m/s) in every tour (default: the tour's)",
    )
    ap.add_argument(
        "--sim-seeds",
        type=int,
        default=1,
        help="run every stretch under this many simulation seeds (tour seed + k)",
    )
    ap.add_argument(
        "--first-sim-seed",
        type=int,
        default=0,
        help="the first k of --sim-seeds (0: the tour's own seed; split a run over processes)",
    )
    args = ap.parse_args(argv)
    extra = _parse_sets(args.set)
    guide = {"speed": args.guide_speed} if args.guide_speed is not None else None
    stretches = tour_set(args.quick, args.seeds)
    if args.only:
        stretches = [s for s in stretches if s[0] in set(args.only)]
    pooled: dict[str, list[dict]] = {c: [] for c in args.configs}
    for cname in args.configs:
        runs = [
            (name, tour, seconds, k)
            for name, tour, seconds in stretches
            for k in range(args.first_sim_seed, args.first_sim_seed + args.sim_seeds)
        ]
        for name, tour, seconds, k in runs:
            secs = args.seconds if args.seconds is not None else seconds
            m = run_stretch_metrics(
                tour, secs, _merge(CONFIGS[cname], extra), args.diagnose, guide=guide, sim_seed=k
            )
            m.update(
                config=cname,
                stretch=name,
                sim_seed=k,
                seconds=secs,
                overrides=args.set,
                guide_speed=args.guide_speed,
            )
            pooled[cname].append(m)
            with open(args.out, "a") as f:
                f.write(json.dumps(m) + "\n")
            print(
                json.dumps(
                    {
                        k: m[k]
                        for k in (
                            "config",
                            "stretch",
                            "sim_seed",
                            "guide_losses",
                            "collisions",
                            "tour_time_ratio",
                            "follow_distance_mean_m",
                        )
                    }
                ),
                flush=True,
            )
            for row in m.get("diagnosis", []):
                print("   ", json.dumps(row), flush=True)
    for cname, runs in pooled.items():
        print(cname, json.dumps(pool(runs)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
