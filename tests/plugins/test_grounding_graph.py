"""The semantic graph's online segmentation, particle filter and the frame hook."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.dialog.session import Session
from tourguide.plugins import hookimpl
from tourguide.plugins.grounding.plugin import GroundingPlugin
from tourguide.plugins.grounding.scene import cast_profile, laser_features
from tourguide.plugins.grounding.semantic_graph import GraphParams, SemanticGraph
from tourguide.plugins.manager import DEFAULT_PLUGINS
from tourguide.robot.body import TextBody
from tourguide.robot.messages import Pose2D
from tourguide.sim.floorplan import FloorPlan


def _world():
    p = FloorPlan(30.0, 20.0, name="two_rooms")
    p.corridor("hallway", (0, 8, 30, 11))
    p.room("kitchen", (4, 0, 14, 8))
    p.room("lounge", (16, 11, 26, 20))
    p.door((9, 8), vertical=False, width=1.2)
    p.door((21, 11), vertical=False, width=1.2)
    return p.to_world((1.0, 9.5, 0.0))


def _classify(profiles: np.ndarray) -> np.ndarray:
    """Corridor when the narrowest diameter is small and the widest large (feature 15/16)."""
    f = laser_features(profiles)
    corr = (f[:, 15] < 3.6) & (f[:, 16] > 12.0)
    return np.column_stack([corr * 0.9 + 0.05, ~corr * 0.9 + 0.05, np.full(len(f), 0.05)])


def _drive(world, stops):
    pts, cur = [np.array([world.start.x, world.start.y])], (world.start.x, world.start.y)
    for name in stops:
        goal = world.rooms[name].goal if isinstance(name, str) else name
        leg = world.plan(cur, goal, clearance=0.4)
        for a, b in zip(leg[:-1], leg[1:], strict=True):
            n = max(1, int(np.hypot(*(b - a)) / 0.25))
            pts.extend(a + t * (b - a) for t in np.linspace(0, 1, n + 1)[1:])
        cur = goal
    return np.array(pts)


def test_rooms_visited_from_a_hallway_become_regions():
    world = _world()
    path = _drive(world, ["kitchen", "lounge", (28.0, 9.5)])
    g = SemanticGraph(GraphParams(particles=5), _classify, np.random.default_rng(3))
    for k, xy in enumerate(path):
        d = path[min(k + 1, len(path) - 1)] - xy
        g.maybe_add_node(k * 0.25, Pose2D(xy[0], xy[1], math.atan2(d[1], d[0])),
                         cast_profile(world, float(xy[0]), float(xy[1])))  # fmt: skip
    assert len(g.nodes) > 30
    assert np.isclose(g.weights.sum(), 1.0)
    best = g.best()
    majority = []
    for nodes in best.regions.values():
        names = [world.room_at(*g._xy[n]).name if world.room_at(*g._xy[n]) else "" for n in nodes]
        name, count = Counter(names).most_common(1)[0]
        majority.append(name)
        assert count >= 0.6 * len(nodes)  # regions are mostly one room
    assert {"kitchen", "lounge", "hallway"} <= set(majority)
    # the hallway walked before and after the rooms is one region again
    assert majority.count("hallway") == 1


def test_same_seed_same_graph_samples():
    world = _world()
    path = _drive(world, ["kitchen", (28.0, 9.5)])

    def run(seed):
        g = SemanticGraph(GraphParams(particles=4), _classify, np.random.default_rng(seed))
        for k, xy in enumerate(path):
            g.maybe_add_node(k * 0.25, Pose2D(xy[0], xy[1], 0.0), cast_profile(world, *xy))
        return [sorted(map(len, p.regions.values())) for p in g.particles]

    assert run(1) == run(1)


def test_session_calls_tourguide_frame_processed_each_frame(tmp_path):
    seen = []

    class Observer:
        @hookimpl
        def tourguide_frame_processed(self, frame, tracking, slam):
            seen.append((frame.time, tracking is not None, slam))

    config = default_config()
    config["plugins"]["autoload"] = False
    config["plugins"]["disable"] = list(DEFAULT_PLUGINS)
    config["dialog"]["bundle_dir"] = str(tmp_path / "map")
    s = Session(config, TextBody(), extra_plugins=[("obs", Observer())])
    s.step()
    s.step()
    assert len(seen) == 2 and all(t for _, t, _ in seen) and seen[0][2] is None


def test_tag_events_with_a_pose_attach_to_the_nearest_node():
    from tourguide.robot.messages import Event, EventKind

    g = GroundingPlugin({"grounding": {"particles": 2}}, classify=_classify)
    world = _world()
    for i in range(10):
        g.observe_profile(float(i), Pose2D(1.0 + i, 9.5, 0.0), cast_profile(world, 1.0 + i, 9.5))
    g.tourguide_event_raised(
        event=Event(
            5.0, EventKind.TAG_RECORDED, "hallway", {"kind": "place", "pose": [3.1, 9.5, 0]}
        )
    )
    assert g.graph.nodes[2].tags == ["hallway"]


def _wall_with_door(door_x0: float, door_x1: float) -> np.ndarray:
    """Points (every 5 cm) of a wall along y = 0 from x = -6 to 6 m with a gap (a door)."""
    xs = np.arange(-6.0, 6.0, 0.05)
    xs = xs[(xs < door_x0) | (xs > door_x1)]
    return np.column_stack([xs, np.zeros_like(xs)])


def test_passage_width_sees_a_door_crossed_at_an_angle_and_not_a_hallway():
    from tourguide.plugins.grounding.scene import passage_width

    wall = _wall_with_door(-0.65, 0.65)  # a 1.3 m door, the chair at its centre (0, 0)
    for heading in (math.pi / 2, math.pi / 2 - 0.5, math.pi / 2 + 0.7):  # square, 29°, 40°
        c, s = math.cos(heading), math.sin(heading)
        local = wall @ np.array([[c, -s], [s, c]])  # map → chair frame (x forward)
        assert passage_width(local) == pytest.approx(1.3, abs=0.11)
    # the chord straight across the travel alone passes through the gap at 40°
    c, s = math.cos(math.pi / 2 + 0.7), math.sin(math.pi / 2 + 0.7)
    local = wall @ np.array([[c, -s], [s, c]])
    assert passage_width(local, oblique=0.0) > 2.0
    # along a 2.6 m hallway (walls y = ±1.3, the chair heading along x) the width is about
    # 2.6 (the slab lets oblique chords end up to slab·tan(angle) short), never a door
    xs = np.arange(-6.0, 6.0, 0.05)
    hall = np.vstack([np.column_stack([xs, np.full_like(xs, 1.3)]),
                      np.column_stack([xs, np.full_like(xs, -1.3)])])  # fmt: skip
    assert 2.4 < passage_width(hall) <= 2.65


@pytest.mark.parametrize("radius, reach", [(0.8, 0.0), (0.0, 2.0), (0.0, 0.0)])
def test_a_room_across_the_hallway_is_not_merged_into_the_room_it_sees(radius, reach):
    """Two rooms facing each other through aligned doors see each other. Either rule keeps
    the young region of the second room out of the first: what is seen through a doorway
    passed does not count for merging (door_radius), or a region entered through a doorway
    joins only a region with a node at that doorway (door_reach, sixth pass: the default;
    the first room's nodes are all beyond its own door, across the hallway)."""
    p = FloorPlan(30.0, 20.0, name="facing")
    p.corridor("hallway", (0, 8, 30, 11))
    p.room("kitchen", (10, 0, 18, 8))
    p.room("lounge", (10, 11, 18, 19))
    p.door((14, 8), vertical=False, width=1.4)
    p.door((14, 11), vertical=False, width=1.4)
    world = p.to_world((1.0, 9.5, 0.0))
    path = _drive(world, ["kitchen", "lounge", (28.0, 9.5)])
    cfg = {"grounding": {"particles": 4, "door_radius": radius, "door_reach": reach},
           "loop": {"seed": 0}}  # fmt: skip
    g = GroundingPlugin(cfg, classify=_classify)
    from tourguide.plugins.grounding.scene import world_passage_width

    for k, xy in enumerate(path):
        d = path[min(k + 1, len(path) - 1)] - xy
        pose = Pose2D(xy[0], xy[1], math.atan2(d[1], d[0]))
        if world.clearance_at(pose.x, pose.y) < 1.0:
            width = world_passage_width(world, pose.x, pose.y, pose.theta)
            g.observe_width(width, xy[0], xy[1], pose.theta)
        g.observe_profile(k * 0.25, pose, cast_profile(world, float(xy[0]), float(xy[1])))
    graph = g.graph
    merged = []
    for part in graph.particles:
        of = {}
        for n, node in enumerate(graph.nodes):
            room = world.room_at(node.pose.x, node.pose.y)
            if room is not None and room.name in ("kitchen", "lounge"):
                of.setdefault(room.name, Counter())[part.region_of[n]] += 1
        kitchen = of["kitchen"].most_common(1)[0][0]
        lounge = of["lounge"].most_common(1)[0][0]
        merged.append(kitchen == lounge)
    # with both rules off (lines of sight through doors count) the rooms merge: they matter
    assert not any(merged) if radius > 0 or reach > 0 else any(merged)


@pytest.mark.parametrize("type_floor", [0.2, 1.0])
def test_a_lobby_open_to_the_hallway_splits_off_by_its_scene_type(type_floor):
    """A lobby with a 6 m opening is seen from the hallway as well as from inside: with the
    scene types in the similarity (type_floor 0.2) it gets its own region for every seed;
    on co-visibility alone (type_floor 1) it mostly stays in the hallway's region."""
    p = FloorPlan(40.0, 20.0, name="lobby")
    p.corridor("hallway", (0, 8, 40, 11))
    p.room("lobby", (14, 11, 24, 19), type="lobby")
    p.opening((16, 10.8, 22, 11.2))
    world = p.to_world((1.0, 9.5, 0.0))
    path = _drive(world, ["lobby", (38.0, 9.5)])
    split = []
    for seed in range(4):
        params = GraphParams(particles=5, type_floor=type_floor)
        g = SemanticGraph(params, _classify, np.random.default_rng(seed))
        for k, xy in enumerate(path):
            d = path[min(k + 1, len(path) - 1)] - xy
            g.maybe_add_node(k * 0.25, Pose2D(xy[0], xy[1], math.atan2(d[1], d[0])),
                             cast_profile(world, float(xy[0]), float(xy[1])))  # fmt: skip
        best = g.best()
        of: dict[str, Counter] = {}
        for n in range(len(g.nodes)):
            room = world.room_at(*g._xy[n])
            if room is not None:
                of.setdefault(room.name, Counter())[best.region_of[n]] += 1
        split.append(of["lobby"].most_common(1)[0][0] != of["hallway"].most_common(1)[0][0])
    assert all(split) if type_floor < 1 else sum(split) <= 2
