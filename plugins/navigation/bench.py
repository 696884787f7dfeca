"""Navigation benchmark (issue 8): seeded random "take me to X" requests in simulation.

For each built-in world: a map bundle is built from the world's **true** map and rooms
(``truth_semantic_map``), or a tour's bundle is loaded (``tour_bundle``; made by
``oracle_tour_bundle``; its SLAM frame anchored in the world at the tour's start pose), a
Session in navigation mode runs on a SimBody with walking pedestrians,
and ``requests`` seeded random destinations are asked for one after the other through the
dialog ("wheelchair, take me to X" → "Going to X?" → "yes"). The chair starts at the world's
start pose (MCL seeded there) and every request starts where the last one ended.

Metrics (keys prefixed ``nav_``): success (stopped inside the world's room of that name
within 1.0 m of the goal point, carried into the world frame), collisions, path ratio (driven length / shortest feasible path
from the same start, median), request-to-first-motion after the confirmation (median and
max, s), localization RMSE (m, over all frames while navigating), and the kidnapping
recovery time (s) of a separate scenario. ``python -m tourguide.plugins.navigation.bench``
prints them.
"""

from __future__ import annotations

import copy
import json
import math
import sys
import time as _time
from pathlib import Path
from typing import Any

import numpy as np

from ...config import default_config
from ...robot.messages import Pose2D, Tag, Utterance
from ...robot.semantic_map import Region, SemanticMap
from .costmap import CostMap
from .planner import cost_to_goal, extract_path, path_length, shortcut

__all__ = [
    "truth_semantic_map",
    "NavRun",
    "run_requests",
    "request_labels",
    "tour_bundle",
    "world_benchmark",
    "nav_bench",
    "from_every_room",
]


def truth_semantic_map(world) -> SemanticMap:
    """A semantic map of a simulator world from its true grid, rooms and objects."""
    regions = []
    by_name = {}
    for room in world.rooms.values():
        r = Region(
            id=room.label_id,
            label=room.name,
            type=room.type,
            centroid=room.centroid,
            area=room.area,
            goal=room.goal,
            tags=[Tag(room.name, "place", "both", "at", 0.0, Pose2D(*room.goal))],
        )
        regions.append(r)
        by_name[room.name] = r
    for obj in world.objects.values():
        room = world.room_at(*obj.position)
        name = obj.room or (room.name if room is not None else "")
        if name in by_name:
            by_name[name].objects.append(
                Tag(obj.name, "object", "both", "at", 0.0, Pose2D(*obj.position))
            )
    return SemanticMap(world.grid, world.labels.copy(), regions, "1")


class NavRun:
    """A navigation-mode Session on a SimBody in ``world`` with ``pedestrians`` walkers.

    ``maps`` (a loaded bundle, floors) replaces the true-map bundle; ``anchor`` is the pose
    of the bundle's map frame in the world (a tour's SLAM frame is anchored at the tour's
    start pose: world = anchor ∘ map). Identity for the true-map bundle."""

    def __init__(
        self,
        world,
        seed: int,
        pedestrians: int = 4,
        config: dict | None = None,
        maps: list[SemanticMap] | None = None,
        anchor: Pose2D | None = None,
    ):
        from ...dialog.session import Session
        from ...sim.body import SimBody
        from ...sim.people import Gait, Walker

        self.world = world
        cfg = copy.deepcopy(config or default_config())
        cfg["dialog"]["start_mode"] = "navigation"
        cfg["loop"]["seed"] = seed
        # navigation from a saved bundle localizes with MCL; no new SLAM map is built, and
        # the tour-time stages (segmentation, grounding of descriptions, questions) are idle:
        # the requests here name labels (the grounding plug-in trains its scene classifier
        # at its first frame, ~18 s of wall time per run, which would only slow the bench)
        off = {"tourguide.slam", "tourguide.segmentation", "tourguide.grounding"}
        off |= {"tourguide.questions"}
        cfg["plugins"]["disable"] = sorted(set(cfg["plugins"].get("disable", [])) | off)
        self.rng = np.random.default_rng(seed)
        rooms = [r for r in world.rooms.values() if r.type != "corridor"]
        agents = []
        for i in range(pedestrians):
            picks = self.rng.choice(len(rooms), size=min(3, len(rooms)), replace=False)
            route = [rooms[j].goal for j in picks]
            agents.append(
                Walker(
                    f"walker{i}",
                    route[0][0],
                    route[0][1],
                    0.0,
                    gait=Gait.random(self.rng),
                    goals=route[1:] + route[:1],
                    walk_speed=float(self.rng.uniform(0.8, 1.2)),
                    pause=3.0,
                )
            )
        self.body = SimBody.from_world(
            world, cfg, np.random.default_rng(seed + 1000), agents=agents
        )
        self.anchor = anchor if anchor is not None else Pose2D(0.0, 0.0, 0.0)
        self.maps = list(maps) if maps else [truth_semantic_map(world)]
        self.smap = self.maps[0]
        self.session = Session(cfg, self.body)
        self.session.dialog.semantic_maps = self.maps
        self.nav = self.session.pm.get_plugin("tourguide.navigation")
        self.nav.set_maps(self.maps)
        self.nav.set_initial_pose(self.to_map(world.start), floor=self.smap.floor)
        self.loc_err2: list[float] = []
        self.costmap = CostMap(world.grid, self.body.footprint)

    def place(self, world_pose: Pose2D) -> None:
        """Put the parked chair at ``world_pose`` (world frame) before its first step, the
        MCL seeded there (odometry starts at zero wherever the chair stands)."""
        self.body.pose = world_pose
        self.body._contact_pose = world_pose
        self.nav.set_initial_pose(self.to_map(world_pose), floor=self.smap.floor)

    def to_map(self, world_pose: Pose2D) -> Pose2D:
        """A world-frame pose in the bundle's map frame."""
        return self.anchor.inverse().compose(world_pose)

    def to_world(self, map_pose: Pose2D) -> Pose2D:
        """A bundle map-frame pose in the world frame."""
        return self.anchor.compose(map_pose)

    def step(self) -> tuple[int, int]:
        """One session step; returns (new collisions while the chair moved, new contacts
        while it stood still: a walker stepping into the parked chair)."""
        b = self.body
        moving = abs(b.v) > 1e-3 or abs(b.w) > 1e-3 or not b.cmd.is_stop
        n0 = len(b.collisions)
        self.session.step()
        new = len(b.collisions) - n0
        return (new, 0) if moving else (0, new)

    def shortest(self, a: tuple[float, float], b: tuple[float, float]) -> float:
        """Shortest feasible path (m) for the chair: pure distance (no wall cost) on the
        inflated true map, shortened by line of sight at the inscribed clearance."""
        cm = self.costmap
        saved = cm.params
        from dataclasses import replace

        cm.params = replace(saved, wall_weight=0.0)
        cm._cost = None
        try:
            f = cost_to_goal(cm, b)
            p = shortcut(cm, extract_path(f, a), cm.inscribed)
        finally:
            cm.params = saved
            cm._cost = None
        return path_length(p)

    def request(self, label: str, timeout: float = 240.0) -> dict[str, Any]:
        s = self.session
        start_pose = self.body.pose
        s.hear(
            Utterance(
                f"wheelchair take me to the {label}",
                "goto",
                {"label": label, "keyword": "yes"},
                1.0,
                "text",
                s.now,
                s.now,
            )
        )
        s.step()
        s.hear(Utterance("yes", "answer", {"value": "yes"}, 1.0, "text", s.now, s.now))
        confirm = s.now
        n_events = len(s.events)
        dist0 = self.body.distance_travelled
        coll0 = len(self.body.collisions)
        moving_hits = standing_hits = 0
        wall0 = _time.perf_counter()
        steps = 0
        result = "timeout"
        waits: dict[str, int] = {}  # why the chair stood still before its first motion
        while s.now - confirm < timeout:
            mh, sh = self.step()
            moving_hits += mh
            standing_hits += sh
            steps += 1
            run0 = self.nav.runs[-1] if self.nav.runs else {}
            if run0.get("first_motion") is None and s.last_command.is_stop:
                why = s.last_command.reason or "stop"
                waits[why] = waits.get(why, 0) + 1
            if s.dialog.control_state == "navigate":
                est = self.nav.pose()
                if est is not None:
                    est = self.to_world(est)
                    tp = self.body.pose
                    self.loc_err2.append((est.x - tp.x) ** 2 + (est.y - tp.y) ** 2)
            kinds = [e.kind.value for e in s.events[n_events:]]
            if "arrived" in kinds:
                result = "arrived"
                break
            if "navigation_failed" in kinds:
                result = "failed"
                break
            if s.dialog.state != "navigating" and steps > 2:
                result = "not started"
                break
        self.last_collisions = self.body.collisions[coll0:]
        for _ in range(60):  # let the chair come to rest
            mh, sh = self.step()
            moving_hits += mh
            standing_hits += sh
        # scored in the world: inside the world's room of that name, within 1 m of the goal
        # point the chair drove to (the bundle's goal carried into the world frame)
        region = self.smap.find(label)[0]
        gm = self.nav.goal or region.goal or region.centroid
        gw = self.to_world(Pose2D(float(gm[0]), float(gm[1]), 0.0))
        goal = (gw.x, gw.y)
        tp = self.body.pose
        room = self.world.room_at(tp.x, tp.y)
        inside = room is not None and room.name.lower() == label.lower()
        near = math.hypot(tp.x - goal[0], tp.y - goal[1]) <= 1.0
        run = self.nav.runs[-1] if self.nav.runs else {}
        fm = run.get("first_motion")
        shortest = self.shortest((start_pose.x, start_pose.y), goal)
        driven = self.body.distance_travelled - dist0
        return {
            "label": label,
            "result": result,
            "success": result == "arrived" and inside and near,
            "inside": inside,
            "goal_error": math.hypot(tp.x - goal[0], tp.y - goal[1]),
            "collisions": moving_hits,
            "bumped_standing": standing_hits,
            "footprint_path": bool(getattr(self.nav, "footprint_path", False)),
            "driven": driven,
            "shortest": shortest,
            "first_motion": (fm - confirm) if fm is not None else math.nan,
            "sim_time": s.now - confirm,
            "wall_time": _time.perf_counter() - wall0,
            "replans": run.get("replans", 0),
            # the reasons of the stop commands before the first motion, most frequent first
            "start_waits": sorted(waits, key=lambda k: -waits[k]),
        }


def request_labels(world, maps: list[SemanticMap]) -> tuple[list[str], list[str]]:
    """The labels of the bundle's first floor that name a room of ``world`` (the requests
    are drawn from these; scoring needs the world's room) and those that do not."""
    rooms = {r.name.lower() for r in world.rooms.values()}
    names = sorted({r.label for r in maps[0].regions if r.label})
    return [n for n in names if n.lower() in rooms], [n for n in names if n.lower() not in rooms]


def run_requests(
    world,
    n: int,
    seed: int,
    pedestrians: int = 4,
    log=None,
    maps: list[SemanticMap] | None = None,
    anchor: Pose2D | None = None,
) -> tuple[list, NavRun]:
    """``n`` seeded random requests (destination ≠ the current room) in ``world``, on the
    true-map bundle or on ``maps`` (with their ``anchor``, see NavRun)."""
    nr = NavRun(world, seed, pedestrians, maps=maps, anchor=anchor)
    rng = np.random.default_rng(seed + 7)
    names, skipped = request_labels(world, nr.maps)
    if not names:
        raise ValueError("the bundle has no region labelled with a room name of the world")
    if skipped and log is not None:
        log(f"{world.name}: bundle labels that name no world room (not requested): {skipped}")
    out = []
    for i in range(n):
        tp = nr.body.pose
        here = world.room_at(tp.x, tp.y)
        choices = [x for x in names if here is None or x.lower() != here.name.lower()]
        label = str(choices[int(rng.integers(len(choices)))])
        r = nr.request(label)
        out.append(r)
        if log is not None:
            log(
                f"{world.name} #{i}: {label:20s} {r['result']:8s} ok={r['success']} "
                f"in={r['inside']} gerr={r['goal_error']:.2f} "
                f"driven={r['driven']:.1f} short={r['shortest']:.1f} fm={r['first_motion']:.2f} "
                f"coll={r['collisions']}/{r['bumped_standing']} replans={r['replans']} "
                f"fp={r['footprint_path']} sim={r['sim_time']:.0f}s wall={r['wall_time']:.1f}s "
                + (f"waited={','.join(r['start_waits'])} " if r["first_motion"] > 0.5 else "")
                + f"loc_rmse_so_far={math.sqrt(np.mean(nr.loc_err2)) if nr.loc_err2 else math.nan:.3f}"
            )
    return out, nr


def tour_bundle(path: str | Path) -> tuple[list[SemanticMap], Pose2D, str | None]:
    """A tour's map bundle, its anchor and its world: ``path`` is the bundle folder (holding
    ``bundle.json``) or the run folder holding it as ``map/``. The anchor (the world pose of
    the SLAM frame's origin) is the tour's start pose read from the run folder's
    ``groundtruth.jsonl`` (first step: true pose ∘ odometry⁻¹); the world is its header's.
    Raises ValueError naming the file when something is missing."""
    from ...robot.semantic_map import BundleFormatError, load_bundle

    p = Path(path)
    bundle = p / "map" if (p / "map" / "bundle.json").exists() else p
    try:
        maps = load_bundle(bundle)
    except BundleFormatError as exc:
        raise ValueError(f"map bundle: {exc}") from exc
    if not maps:
        raise ValueError(f"{bundle}/bundle.json: no floors")
    gt = next(
        (
            d / "groundtruth.jsonl"
            for d in (bundle, bundle.parent)
            if (d / "groundtruth.jsonl").exists()
        ),
        None,
    )
    if gt is None:
        raise ValueError(
            f"{bundle}: no groundtruth.jsonl beside the bundle (or in its parent): the tour's "
            "start pose anchors the SLAM map in the world; give --anchor X,Y,THETA"
        )
    world_name = None
    with open(gt, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, start=1):
            rec = json.loads(line)
            if rec.get("type") == "header":
                world_name = rec.get("world")
            elif rec.get("type") == "step":
                try:
                    true = Pose2D(float(rec["x"]), float(rec["y"]), float(rec["theta"]))
                    odom = Pose2D(*(float(v) for v in rec["odom"]))
                except (KeyError, TypeError, ValueError) as exc:
                    raise ValueError(
                        f"{gt}:{lineno}: step record without x, y, theta, odom"
                    ) from exc
                return maps, true.compose(odom.inverse()), world_name
    raise ValueError(f"{gt}: no step record")


def from_every_room(
    world, label: str, pedestrians: int = 0, timeout: float = 120.0, seed: int = 1, log=None
) -> list[dict[str, Any]]:
    """One request for ``label`` from the goal point of every other room of ``world`` (true
    map), the chair facing the destination's goal (through walls: it must turn first), with
    ``pedestrians`` walkers (default none: a door or a turn that fails here fails by the
    map and the controller alone). Returns the ``NavRun.request`` records, each with its
    ``start`` room. A destination that fails from most rooms points at its door."""
    goal = world.rooms[label].goal
    out = []
    for room in world.rooms.values():
        if room.type == "corridor" or room.name == label:
            continue
        nr = NavRun(world, seed, pedestrians)
        th = math.atan2(goal[1] - room.goal[1], goal[0] - room.goal[0])
        nr.place(Pose2D(room.goal[0], room.goal[1], th))
        r = nr.request(label, timeout=timeout)
        r["start"] = room.name
        out.append(r)
        if log is not None:
            log(
                f"{room.name:22s} -> {label}: {r['result']:8s} ok={r['success']} "
                f"sim={r['sim_time']:.0f}s driven={r['driven']:.1f} short={r['shortest']:.1f} "
                f"replans={r['replans']} coll={r['collisions']}/{r['bumped_standing']}"
            )
    return out


def kidnap_recovery(world, seed: int = 3, log=None) -> float:
    """Drive toward a far room, teleport the chair 8+ m away mid-way (odometry keeps
    integrating as if nothing happened) and return the seconds until the MCL estimate is
    back within 0.3 m of the truth (inf when it never is within 60 s)."""
    nr = NavRun(world, seed, pedestrians=0)
    s = nr.session
    rooms = sorted(r.label for r in nr.smap.regions if r.type != "corridor")
    label = rooms[-1]
    s.hear(Utterance("take me", "goto", {"label": label, "keyword": "yes"}, 1.0, "text", 0, 0))
    s.step()
    s.hear(Utterance("yes", "answer", {"value": "yes"}, 1.0, "text", s.now, s.now))
    s.advance(8.0)
    # kidnap: a traversable spot at least 8 m away
    cm = nr.costmap
    free = np.argwhere(np.isfinite(cm.cost) & (cm.clearance >= 0.8))
    pts = cm.cell_to_world(free)
    d = np.hypot(pts[:, 0] - nr.body.pose.x, pts[:, 1] - nr.body.pose.y)
    cand = pts[d > 8.0]
    k = int(np.random.default_rng(seed).integers(len(cand)))
    nr.body.pose = Pose2D(float(cand[k, 0]), float(cand[k, 1]), float(nr.body.pose.theta + 1.0))
    t0 = s.now
    while s.now - t0 < 60.0:
        s.step()
        est = nr.nav.pose()
        tp = nr.body.pose
        cur = nr.nav.current
        if (
            est is not None
            and cur is not None
            and not cur.mcl.uncertain
            and math.hypot(est.x - tp.x, est.y - tp.y) < 0.3
            and s.now - t0 > 0.5
        ):
            if log:
                log(f"kidnap {world.name}: recovered after {s.now - t0:.1f} s")
            return s.now - t0
    return math.inf


def stop_to_rest(world, max_vel: float | None = None, seed: int = 5) -> float:
    """Seconds from a spoken "stop" (through the dialog) to the chair at rest (|v| < 0.01
    m/s), said while the chair drives down the hallway at its top speed; ``max_vel`` (m/s)
    overrides ``[navigation.drive] max_trans_vel`` (``people_max_vel``, 0.35 = the cap
    near people, gives the time to rest from that speed)."""
    cfg = default_config()
    if max_vel is not None:
        cfg["navigation"].setdefault("drive", {})["max_trans_vel"] = max_vel
    nr = NavRun(world, seed, pedestrians=0, config=cfg)
    s = nr.session
    far = max(
        (r for r in nr.smap.regions if r.type != "corridor"),
        key=lambda r: math.hypot(r.goal[0] - world.start.x, r.goal[1] - world.start.y),
    )
    s.hear(Utterance("take me", "goto", {"label": far.label, "keyword": "yes"}, 1, "text", 0, 0))
    s.step()
    s.hear(Utterance("yes", "answer", {"value": "yes"}, 1.0, "text", s.now, s.now))
    top = nr.nav.params.drive.max_trans_vel if max_vel is None else max_vel
    t_end = s.now + 60.0
    while s.now < t_end and nr.body.v < 0.95 * top:
        s.step()
    s.hear(Utterance("stop", "stop", {"keyword": "yes"}, 1.0, "text", s.now, s.now))
    t0 = s.now
    while s.now - t0 < 5.0:
        s.step()
        if abs(nr.body.v) < 0.01 and abs(nr.body.w) < 0.01:
            return s.now - t0
    return math.inf


def oracle_tour_bundle(
    tour: str,
    out_dir: str | Path,
    seed: int | None = None,
    max_time: float | None = None,
    log=None,
) -> Path:
    """Play the built-in ``tour`` (name or YAML) with the simulator's ground-truth follower
    (``OracleFollower``) driving the chair while the whole program (tracking, SLAM, the
    dialog with the guide's speech, segmentation at the tour's end) runs on the frames, so
    the map bundle is the one a tour produces without depending on the following stage.
    Writes ``out_dir/map`` (the bundle) and ``out_dir/groundtruth.jsonl`` (header + the
    first step: the tour's start pose, which anchors the SLAM frame). A tour the guide has not
    finished by ``max_time`` (s; the tour's own limit by default) is ended there
    (``finish_tour``: the bundle holds the places tagged so far). Returns ``out_dir``;
    ValueError when no bundle was written."""
    from ...robot.messages import VelocityCommand
    from ...sim.body import SimBody
    from ...sim.scenario import OracleFollower, build_sim, sim_session
    from ...sim.tour import load_tour

    t = load_tour(tour)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = default_config()
    seed = t.seed if seed is None else int(seed)
    cfg["dialog"]["bundle_dir"] = str(out / "map")
    cfg["loop"]["seed"] = seed
    body, guide = build_sim(t, cfg, np.random.default_rng(seed))
    st = body.settings
    oracle = OracleFollower(max_v=st.max_v, max_w=st.max_w, acc_v=st.max_acc_v, acc_w=st.max_acc_w)
    following = [False]

    def oracle_send(cmd: VelocityCommand) -> None:  # the program's command is not used
        if guide.phase in ("lead", "finish", "done"):
            following[0] = True
        own = (
            oracle.command(
                body.pose, guide, body.bumped, body.world, body.agents[1:], (body.v, body.w)
            )
            if following[0]
            else VelocityCommand.stop("oracle waits")
        )
        SimBody.send(body, own)

    body.send = oracle_send  # type: ignore[method-assign]
    session = sim_session(cfg, body, guide, seed)
    limit = t.max_time if max_time is None else float(max_time)
    wall0 = _time.perf_counter()
    next_log = 0.0
    while session.step():
        done = guide.done_since()
        if done is not None and body.time >= done + 10.0:
            break
        if body.time >= limit:
            break
        if log is not None and body.time >= next_log:
            next_log += 60.0
            log(f"tour {t.name}: t={body.time:.0f} s, wall {_time.perf_counter() - wall0:.0f} s")
    finished = guide.done_since() is not None
    if session.dialog.mode == "tour":
        # the guide did not finish in time (the oracle can stall at a tight spot): end the
        # tour here, so the bundle holds the places tagged so far
        session.dialog.finish_tour()
    session.close()
    first = body.groundtruth[0]
    with open(out / "groundtruth.jsonl", "w", encoding="utf-8") as fh:
        fh.write(
            json.dumps({"type": "header", "world": t.world.name, "tour": t.name, "seed": seed})
        )
        fh.write("\n" + json.dumps({"type": "step", **first}) + "\n")
    if log is not None:
        log(
            f"tour {t.name}: {body.time:.0f} s simulated, {_time.perf_counter() - wall0:.0f} s wall, "
            f"guide finished={finished}, collisions={len(body.collisions)}, "
            f"places={len(session.dialog.record.tags)} tags"
        )
    if not (out / "map" / "bundle.json").exists():
        raise ValueError(f"{out}/map: the tour wrote no map bundle (guide finished: {finished})")
    return out


def world_benchmark(
    name: str,
    n: int,
    seed: int = 1,
    log=None,
    maps: list[SemanticMap] | None = None,
    anchor: Pose2D | None = None,
) -> dict[str, float]:
    """The per-world figures over ``n`` requests (true-map bundle unless ``maps``)."""
    from ...sim.world import builtin_world_path, load_world

    world = load_world(builtin_world_path(name) if "/" not in name else name)
    res, nr = run_requests(world, n, seed, log=log, maps=maps, anchor=anchor)
    ok = [r["success"] for r in res]
    ratios = [r["driven"] / r["shortest"] for r in res if r["success"] and r["shortest"] > 1.0]
    fms = [r["first_motion"] for r in res if np.isfinite(r["first_motion"])]
    return {
        "nav_success": float(np.mean(ok)),
        "nav_collisions": float(sum(r["collisions"] for r in res)),
        "nav_bumped_standing": float(sum(r["bumped_standing"] for r in res)),
        "nav_path_ratio": float(np.median(ratios)) if ratios else math.nan,
        "nav_path_ratio_max": float(np.max(ratios)) if ratios else math.nan,
        "nav_first_motion_s": float(np.median(fms)) if fms else math.nan,
        "nav_first_motion_max_s": float(np.max(fms)) if fms else math.nan,
        "nav_loc_rmse_m": float(math.sqrt(np.mean(nr.loc_err2))) if nr.loc_err2 else math.nan,
        "nav_goal_error_median_m": float(np.median([r["goal_error"] for r in res])),
        "nav_requests": float(len(res)),
    }


def nav_bench(quick: bool = False, log=None) -> dict[str, float]:
    """STANDALONE entry for ``tourguide bench``: both built-in worlds, 50 requests each (10
    with ``quick``), plus the kidnapping scenario on the care home."""
    from ...sim.world import builtin_world_path, load_world

    n = 10 if quick else 50
    out: dict[str, float] = {}
    for name in ("care_home", "office"):
        for k, v in world_benchmark(name, n, log=log).items():
            out[f"{k}[{name}]"] = v
    world = load_world(builtin_world_path("care_home"))
    out["nav_kidnap_recovery_s"] = kidnap_recovery(world, log=log)
    out["nav_stop_to_rest_s"] = stop_to_rest(world)
    cap = float(default_config()["navigation"].get("people_max_vel", 0.35))
    out["nav_stop_to_rest_people_s"] = stop_to_rest(world, max_vel=cap)
    return out


def _pose_arg(text: str) -> Pose2D:
    vals = [float(v) for v in text.split(",")]
    if len(vals) != 3:
        raise SystemExit(f"--anchor: expected X,Y,THETA, got {text!r}")
    return Pose2D(*vals)


def main(argv: list[str] | None = None) -> int:
    """``python -m tourguide.plugins.navigation.bench [--quick] [--world NAME [N]]
    [--bundle DIR [--anchor X,Y,TH]] [--extras] [--seed S] [--world NAME --from-every-room
    LABEL]``."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m tourguide.plugins.navigation.bench")
    ap.add_argument("--quick", action="store_true", help="10 requests per world, not 50")
    ap.add_argument("--world", nargs="+", metavar=("NAME", "N"), help="one world [N requests]")
    ap.add_argument("--bundle", metavar="DIR", help="a tour's bundle (or its run folder)")
    ap.add_argument("--anchor", metavar="X,Y,TH", help="the bundle map frame's world pose")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--extras", action="store_true", help="kidnapping and stop only")
    ap.add_argument(
        "--from-every-room",
        metavar="LABEL",
        help="with --world: one request for LABEL from every other room, no walkers",
    )
    ap.add_argument(
        "--make-tour-bundle",
        nargs=2,
        metavar=("TOUR", "OUT"),
        help="play a built-in tour with the oracle driving and the program mapping; write OUT",
    )
    ap.add_argument("--max-time", type=float, help="--make-tour-bundle: end the tour here (s)")
    args = ap.parse_args(argv)
    say = lambda m: print(m, flush=True)  # noqa: E731
    if args.make_tour_bundle:
        try:
            out = oracle_tour_bundle(*args.make_tour_bundle, max_time=args.max_time, log=say)
        except ValueError as exc:
            print(f"bench: error: {exc}", file=sys.stderr)
            return 2
        say(f"bundle: {out / 'map'}")
        return 0
    maps = anchor = None
    name = args.world[0] if args.world else None
    if args.bundle:
        try:
            if args.anchor:
                from ...robot.semantic_map import load_bundle

                maps, anchor = load_bundle(args.bundle), _pose_arg(args.anchor)
            else:
                maps, anchor, bundle_world = tour_bundle(args.bundle)
                name = name or bundle_world
        except (ValueError, OSError) as exc:
            print(f"bench: error: {exc}", file=sys.stderr)
            return 2
        if name is None:
            print("bench: error: --bundle needs --world NAME (no run header)", file=sys.stderr)
            return 2
        say(f"bundle {args.bundle}: world {name}, anchor {anchor}")
    if args.from_every_room:
        if not args.world:
            print("bench: error: --from-every-room needs --world NAME", file=sys.stderr)
            return 2
        from ...sim.world import builtin_world_path, load_world

        w = load_world(builtin_world_path(args.world[0]))
        if args.from_every_room not in w.rooms:
            print(
                f"bench: error: {args.world[0]} has no room {args.from_every_room!r}",
                file=sys.stderr,
            )
            return 2
        recs = from_every_room(w, args.from_every_room, log=say)
        ok = sum(r["success"] for r in recs)
        say(f"{args.from_every_room}: {ok}/{len(recs)} arrived")
        return 0
    if name is not None:
        n = int(args.world[1]) if args.world and len(args.world) > 1 else (10 if args.quick else 50)
        res = world_benchmark(name, n, seed=args.seed, log=say, maps=maps, anchor=anchor)
    elif args.extras:
        from ...sim.world import builtin_world_path, load_world

        w = load_world(builtin_world_path("care_home"))
        res = {
            "nav_kidnap_recovery_s": kidnap_recovery(w, log=say),
            "nav_stop_to_rest_s": stop_to_rest(w),
            "nav_stop_to_rest_people_s": stop_to_rest(
                w, max_vel=float(default_config()["navigation"].get("people_max_vel", 0.35))
            ),
        }
    else:
        res = nav_bench(args.quick, log=say)
    for k, v in res.items():
        print(f"{k:40s} {v:.3f}")
    return 0


if __name__ == "__main__":  # pragma: no cover - manual runs
    sys.exit(main())
