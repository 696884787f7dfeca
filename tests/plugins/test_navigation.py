"""Navigation core: cost map inflation, cost-to-goal planning, MCL, destination resolver.

All on constructed grids; scans are ray-cast against the grid with the simulator's caster.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.grammars.requests import relation_request
from tourguide.plugins.navigation.bench import truth_semantic_map
from tourguide.plugins.navigation.costmap import CostMap
from tourguide.plugins.navigation.mcl import MCLParams, MonteCarloLocalizer
from tourguide.plugins.navigation.planner import (
    PlanError,
    cost_to_goal,
    extract_path,
    path_length,
    shortcut,
)
from tourguide.plugins.navigation.resolver import (
    DestinationResolver,
    DestinationsError,
    load_destinations,
    normalize,
)
from tourguide.robot.body import Footprint
from tourguide.robot.mapio import OccupancyGrid
from tourguide.robot.messages import LaserScan, Pose2D, Tag
from tourguide.robot.semantic_map import Region, SemanticMap
from tourguide.sim.world import builtin_world_path, load_world

RES = 0.05


def room_grid(w: float = 12.0, h: float = 8.0) -> OccupancyGrid:
    """Walls around a w×h m box, a wall across the middle with a 1.2 m door near the top,
    and an L-shaped block (breaks the symmetry for localization)."""
    data = np.zeros((int(h / RES), int(w / RES)))
    data[:4, :] = data[-4:, :] = 1.0
    data[:, :4] = data[:, -4:] = 1.0
    mid = int(6.0 / RES)
    data[:, mid - 2 : mid + 2] = 1.0
    data[int(5.6 / RES) : int(6.8 / RES), mid - 2 : mid + 2] = 0.0  # the door
    data[int(1.0 / RES) : int(2.0 / RES), int(2.0 / RES) : int(4.0 / RES)] = 1.0
    data[int(1.0 / RES) : int(3.5 / RES), int(8.5 / RES) : int(9.0 / RES)] = 1.0
    return OccupancyGrid(data, RES, Pose2D(0.0, 0.0, 0.0))


# ----------------------------------------------------------------------------- cost map


def test_inflation_keeps_the_chair_centre_half_a_width_from_walls():
    grid = room_grid()
    cm = CostMap(grid, Footprint())
    assert cm.inscribed == pytest.approx(0.4)
    assert cm.resolution == pytest.approx(0.1)
    assert not cm.traversable_at((0.5, 4.0))  # 0.3 m from the outer wall
    assert cm.traversable_at((1.0, 4.0))
    assert not cm.traversable_at((6.0, 3.0))  # in the middle wall
    assert cm.traversable_at((6.0, 6.2))  # the middle of the door
    # cost grows toward walls, 1 in open space
    assert cm.cost[int(4.0 / 0.1), int(3.0 / 0.1)] == pytest.approx(1.0)
    near = cm.cost[int(4.0 / 0.1), int(0.75 / 0.1)]
    assert 1.0 < near < math.inf


def test_dynamic_obstacles_block_and_expire():
    cm = CostMap(room_grid())
    assert cm.traversable_at((3.0, 5.0))
    assert cm.add_obstacles(np.array([[3.0, 5.0], [0.1, 0.1]]), time=1.0) == 1
    assert not cm.traversable_at((3.0, 5.0))
    assert not cm.traversable_at((3.3, 5.0))
    cm.expire(1.0 + cm.params.dynamic_timeout_s + 0.1)
    assert cm.traversable_at((3.0, 5.0))


# ----------------------------------------------------------------------------- planner


def test_path_goes_through_the_door_and_is_near_shortest():
    cm = CostMap(room_grid())
    start, goal = (3.0, 4.0), (9.5, 5.0)
    field = cost_to_goal(cm, goal)
    raw = extract_path(field, start)
    path = shortcut(cm, raw, cm.inscribed + 0.1)
    assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
    # every segment keeps the inscribed clearance
    for a, b in zip(path[:-1], path[1:], strict=True):
        t = np.linspace(0, 1, 50)[:, None]
        assert np.all(cm.clearance_at(a + t * (b - a)) >= cm.inscribed)
    # it passes the door (the only way through the middle wall)
    crossing = [p for p in path if abs(p[0] - 6.0) < 0.6]
    assert crossing and all(5.6 < p[1] < 6.8 for p in crossing)
    # geodesic lower bound: start → door centre → goal
    lower = math.dist(start, (6.0, 6.2)) + math.dist((6.0, 6.2), goal)
    assert lower * 0.95 <= path_length(path) <= lower * 1.2
    # cost-to-goal decreases along the cell path
    costs = [field.cost_at(tuple(p)) for p in raw[1:-1]]
    assert all(b <= a + 1e-9 for a, b in zip(costs[:-1], costs[1:], strict=True))


def test_goal_in_obstacle_and_unreachable_goal_raise():
    cm = CostMap(room_grid())
    with pytest.raises(PlanError, match="inside an obstacle"):
        cost_to_goal(cm, (6.0, 2.0))
    with pytest.raises(PlanError, match="off the map"):
        cost_to_goal(cm, (60.0, 2.0))
    # close the door with a dynamic obstacle: the other room is unreachable
    cm.add_obstacles(np.array([[6.0, y] for y in np.arange(5.6, 6.9, 0.05)]), 0.0)
    field = cost_to_goal(cm, (9.5, 5.0))
    assert not field.reachable((3.0, 4.0))
    with pytest.raises(PlanError):
        extract_path(field, (3.0, 4.0))


# ----------------------------------------------------------------------------- MCL


def test_mcl_tracks_a_moving_chair_with_noisy_odometry(scan_at):
    grid = room_grid()
    rng = np.random.default_rng(1)
    mcl = MonteCarloLocalizer(grid, MCLParams(particles=200), rng)
    truth = Pose2D(2.0, 5.0, 0.0)
    odom = Pose2D()
    mcl.init_pose(Pose2D(2.15, 4.9, 0.05), odom)
    errs = []
    for k in range(60):  # 3 m forward then a turn, odometry 5 % long and drifting
        step = Pose2D(0.05, 0.0, 0.0) if k < 50 else Pose2D(0.0, 0.0, 0.08)
        truth = truth.compose(step)
        odom = odom.compose(Pose2D(step.x * 1.05, 0.0, step.theta + 0.004))
        mcl.update(k * 0.1, odom, [scan_at(grid, truth, rng=rng)])
        est = mcl.estimate()
        errs.append(math.hypot(est.x - truth.x, est.y - truth.y))
    assert max(errs[10:]) < 0.15
    assert abs(math.remainder(mcl.estimate().theta - truth.theta, 2 * math.pi)) < 0.08
    assert not mcl.uncertain


def test_mcl_carries_a_slow_backward_creep_backwards():
    """Office mail-room door, sixth pass: the chair backed off at 0.1 m/s (2.5 mm per 40 Hz
    frame) and every frame's step, too short for its direction to be computed, was applied
    forward: the estimate moved 0.25 m ahead while the chair moved back, and the swept and
    map checks then worked on the wrong pose. Motion only (no scan update is due)."""
    grid = room_grid()
    for heading in (0.0, 2.6):
        mcl = MonteCarloLocalizer(grid, MCLParams(particles=200), np.random.default_rng(3))
        odom = Pose2D(0.0, 0.0, heading)
        mcl.init_pose(Pose2D(3.0, 4.0, heading), odom)
        back = Pose2D(-0.0025, 0.0, 0.0)  # 0.1 m/s backwards, one 40 Hz frame
        for _ in range(40):  # 0.1 m in 1 s; under update_min_dist per step, no sensor update
            odom = odom.compose(back)
            mcl._motion(mcl._last_odom, odom)
            mcl._last_odom = odom
        est = mcl.estimate()
        moved = (est.x - 3.0) * math.cos(heading) + (est.y - 4.0) * math.sin(heading)
        assert moved == pytest.approx(-0.1, abs=0.02)


def test_mcl_relocalizes_a_kidnapped_chair(scan_at):
    grid = room_grid()
    rng = np.random.default_rng(2)
    params = MCLParams(particles=200, global_particles=6000, lost_updates=3)
    mcl = MonteCarloLocalizer(grid, params, rng)
    odom = Pose2D()
    mcl.init_pose(Pose2D(2.0, 5.0, 0.0), odom)
    truth = Pose2D(9.0, 6.0, 2.0)  # kidnapped to the other room
    recovered_at = None
    for k in range(80):
        truth = truth.compose(Pose2D(0.0, 0.0, 0.06))  # turning in place
        odom = odom.compose(Pose2D(0.0, 0.0, 0.06))
        mcl.update(k * 0.5, odom, [scan_at(grid, truth, rng=rng)])
        est = mcl.estimate()
        if not mcl.uncertain and math.hypot(est.x - truth.x, est.y - truth.y) < 0.3:
            recovered_at = k
            break
    assert mcl.restarts >= 1
    assert recovered_at is not None and recovered_at < 60


# ----------------------------------------------------------------------------- resolver


def two_floor_maps() -> list[SemanticMap]:
    grid = room_grid()
    labels = np.zeros(grid.shape, dtype=np.int32)
    labels[grid.free()] = 1
    labels[:, int(6.0 / RES) :][grid.free()[:, int(6.0 / RES) :]] = 2
    tv = Tag("television", "object", "both", "at", 0.0, Pose2D(10.0, 6.0))
    f1 = SemanticMap(
        grid,
        labels,
        [
            Region(1, "kitchen", "room", (3.0, 4.0), 40.0, goal=(3.0, 5.0)),
            Region(2, "lounge", "room", (9.0, 4.0), 40.0, goal=(9.5, 5.0), objects=[tv]),
        ],
        "1",
    )
    f2 = SemanticMap(
        grid,
        labels.copy(),
        [
            Region(1, "kitchen", "room", (3.0, 4.0), 40.0, goal=(3.0, 5.0)),
            Region(2, "restroom", "room", (9.0, 4.0), 40.0, goal=(9.5, 5.0)),
        ],
        "2",
    )
    return [f1, f2]


def test_resolver_labels_synonyms_types_objects_activities_and_floors():
    maps = two_floor_maps()
    res = DestinationResolver()
    here = Pose2D(2.0, 4.0)

    def ask(text: str) -> list[tuple[str, str]]:
        return [(r.label, m.floor) for r, m in res.resolve(text, maps, here, "1")]

    assert normalize("Wheelchair, take me to the TV room!") == "tv room"
    assert ask("the lounge") == [("lounge", "1")]
    assert ask("the sitting room") == [("lounge", "1")]  # synonym
    assert ask("the television") == [("lounge", "1")]  # object → its region
    assert ask("I want to watch television") == [("lounge", "1")]  # activity
    assert ask("a bathroom") == [("restroom", "2")]  # type, only on floor 2
    assert ask("the kitchen") == [("kitchen", "1"), ("kitchen", "2")]  # ambiguous: floors
    assert ask("the swimming pool") == []


def test_resolver_grounds_relations_to_a_landmark_on_the_care_home():
    # the care home's rooms line one hallway (y 11-14): south rooms y < 11, north rooms y > 14
    world = load_world(builtin_world_path("care_home"))
    maps = [truth_semantic_map(world)]
    res = DestinationResolver()
    here = Pose2D(4.0, 12.5, 0.0)  # the elevator end of the hallway

    def ask(text: str) -> list[str]:
        return [r.label for r, _ in res.resolve(text, maps, here, "1")]

    # across the hall from the kitchen (x 32-40, south): a north room facing it
    assert ask("wheelchair, take me to the room across from the kitchen") in (
        ["living room"],
        ["chapel"],
    )
    assert ask(relation_request("across", "nurse's station")) in (["mary's room"], ["susan's room"])
    # next to: the rooms either side of it along the hall, not across it
    assert ask(relation_request("next_to", "kitchen")) in (["dining room"], ["activities room"])
    assert ask(relation_request("next_to", "chapel")) in (["living room"], ["library"])
    # the landmark may be an object (the desk stands in the nurse's station)
    assert ask(relation_request("across", "desk")) in (["mary's room"], ["susan's room"])
    # an unknown landmark resolves to nothing (the dialog says it does not know the place)
    assert ask(relation_request("across", "swimming pool")) == []
    with pytest.raises(ValueError, match="unknown relation 'under'"):
        relation_request("under", "kitchen")


def test_an_unnamed_region_found_by_relation_is_named_after_the_request():
    maps = two_floor_maps()
    maps[0].regions[1].label = ""  # the lounge was never named on this floor
    res = DestinationResolver()
    (region, smap), *_ = res.resolve(relation_request("next_to", "kitchen"), maps[:1], None, "1")
    assert region.id == 2 and region.label == "room next to the kitchen"
    assert maps[0].regions[1].label == ""  # the map itself is not changed


def test_user_destinations_file_is_merged_and_checked(tmp_path):
    f = tmp_path / "dest.toml"
    f.write_text('[activities]\n"cook" = ["kitchen"]\n', encoding="utf-8")
    d = load_destinations(f)
    assert d.activities["cook"] == ["kitchen"]
    assert "watch television" in d.activities  # built-in entries stay
    bad = tmp_path / "bad.toml"
    bad.write_text('[activities]\n"cook" = "kitchen"\n', encoding="utf-8")
    with pytest.raises(DestinationsError, match=r"bad.toml: activities.cook"):
        load_destinations(bad)
    bad.write_text("[places]\n", encoding="utf-8")
    with pytest.raises(DestinationsError, match="unknown tables"):
        load_destinations(bad)


def twin_rooms_grid() -> OccupancyGrid:
    """Two identical 5 × 6 m rooms side by side (x 3-8 and 9-14), each with a 1.2 m door in
    the same place onto a 2 m corridor along the bottom (x 0.5-22): look-alikes."""
    data = np.ones((int(10.0 / RES), int(22.5 / RES)))
    data[int(0.5 / RES) : int(2.5 / RES), int(0.5 / RES) : int(22.0 / RES)] = 0.0
    for x0 in (3.0, 9.0):
        data[int(2.65 / RES) : int(8.65 / RES), int(x0 / RES) : int((x0 + 5.0) / RES)] = 0.0
        d0 = x0 + 1.0
        data[int(2.5 / RES) : int(2.65 / RES), int(d0 / RES) : int((d0 + 1.2) / RES)] = 0.0
    return OccupancyGrid(data, RES, Pose2D(0.0, 0.0, 0.0))


def crowded_restart(remember: bool, seed: int, scan_at) -> tuple[MonteCarloLocalizer, Pose2D]:
    """Crowd the scans of a chair turning in place in the left twin room; ``remember``
    False = the plain uniform restart (no particles kept, no prior); ``scan_at`` is the
    fixture's scan function."""
    grid = twin_rooms_grid()
    rng = np.random.default_rng(seed)
    params = MCLParams(particles=200, global_particles=6000, lost_updates=3)
    if not remember:
        params = MCLParams(
            particles=200,
            global_particles=6000,
            lost_updates=3,
            keep_fraction=0.0,
            prior_floor=1.0,
        )
    mcl = MonteCarloLocalizer(grid, params, rng)
    odom = Pose2D()
    truth = Pose2D(5.5, 6.0, 0.3)  # in the left room, away from its door
    mcl.init_pose(truth, odom)
    srng = np.random.default_rng(seed + 100)
    for k in range(60):
        odom = odom.compose(Pose2D(0.0, 0.0, 0.06))
        truth = truth.compose(Pose2D(0.0, 0.0, 0.06))
        scan = scan_at(grid, truth, rng=srng)
        if 5 <= k < 15:  # legs all around: most beams end 0.3-1.2 m away
            r = np.array(scan.ranges, dtype=float)
            crowd = srng.random(len(r)) < 0.7
            r[crowd] = srng.uniform(0.3, 1.2, int(crowd.sum()))
            scan = LaserScan(scan.time, r, scan.angle_min, scan.angle_increment, 0.02, 30.0)
        mcl.update(k * 0.5, odom, [scan])
    return mcl, truth


def test_mcl_restart_on_a_crowded_scan_comes_back_where_the_chair_is(scan_at):
    """People crowding the lidars make the fit bad and MCL restarts globally; the chair has
    not moved. Part of the new cloud is drawn around the last good estimate and, until the
    cloud converges, weights carry a prior around it, so it comes back there and not in
    the identical room next door (office run: the chair went on 20 m off)."""
    for seed in (1,):  # a seed where the plain uniform restart lands in the twin room
        mcl, truth = crowded_restart(True, seed, scan_at)
        assert mcl.restarts >= 1
        est = mcl.estimate()
        assert not mcl.uncertain and math.hypot(est.x - truth.x, est.y - truth.y) < 0.3
        plain, truth = crowded_restart(False, seed, scan_at)
        est = plain.estimate()
        assert math.hypot(est.x - truth.x, est.y - truth.y) > 3.0
