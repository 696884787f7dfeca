"""Segmentation building blocks: compiled line kernels, doorway links, the merge of untagged
clusters, small-region absorption, the random-walker split and the tour metric's frames."""

from __future__ import annotations

import math
import types

import numpy as np

from tourguide.plugins.segmentation import core
from tourguide.plugins.segmentation.bench import (
    _map_to_world,
    align_trajectories,
    score_tour_map,
)
from tourguide.plugins.segmentation.pipeline import (
    _absorb_pockets,
    _absorb_small,
    _merge_untagged,
)
from tourguide.robot.mapio import FREE, OCCUPIED, OccupancyGrid
from tourguide.robot.messages import Pose2D, Tag


def _reference_clear(free: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Plain-Python sampling every half cell, as documented in core.segments_clear."""
    h, w = free.shape
    out = []
    for (r0, c0), (r1, c1) in zip(a, b, strict=True):
        steps = max(1, math.ceil(math.hypot(r1 - r0, c1 - c0) * 2.0))
        ok = True
        for k in range(steps + 1):
            t = k / steps
            r = min(max(int(np.rint(r0 + (r1 - r0) * t)), 0), h - 1)
            c = min(max(int(np.rint(c0 + (c1 - c0) * t)), 0), w - 1)
            ok &= bool(free[r, c])
        out.append(ok)
    return np.array(out)


def test_compiled_visibility_matches_plain_sampling():
    rng = np.random.default_rng(3)
    free = rng.random((60, 80)) > 0.03
    a = rng.uniform(0, 59, size=(400, 2))
    b = rng.uniform(0, 79, size=(400, 2))
    got = core.segments_clear(free, a, b)
    assert got.tolist() == _reference_clear(free, a, b).tolist()
    assert 0 < got.sum() < len(got)  # both outcomes occur
    img = rng.random((60, 80))
    mins = core.segment_min_value(img, a[:20], b[:20])
    one = core.segment_min_value(img, a[:1], a[:1])
    assert one[0] == img[int(np.rint(a[0, 0])), int(np.rint(a[0, 1]))]
    assert np.all(mins <= img[np.rint(a[:20, 0]).astype(int), np.rint(a[:20, 1]).astype(int)])


def _door_map() -> np.ndarray:
    """Two 4 m rooms (0.1 m cells) joined by a 1 m door in a wall at column 40."""
    free = np.zeros((42, 82), dtype=bool)
    free[1:41, 1:40] = True
    free[1:41, 41:81] = True
    free[16:26, 40] = True  # the door: rows 16..25
    return free


def test_links_through_a_doorway_are_weakened_and_others_not():
    from scipy import ndimage

    free = _door_map()
    clearance = ndimage.distance_transform_edt(free)
    pts = np.array([[20, 20], [20, 60], [30, 25], [5, 5], [5, 30]])
    pairs = np.array([[0, 1], [0, 2], [3, 4]])
    f = core.doorway_factor(pts, pairs, clearance, door_clearance_cells=7.0, factor=0.1)
    # through the door; inside the left room; along the bottom wall (ends near the wall)
    assert f.tolist() == [0.1, 1.0, 1.0]
    assert core.doorway_factor(pts, pairs, clearance, 7.0, 1.0).tolist() == [1.0, 1.0, 1.0]


def test_untagged_clusters_join_their_strongest_neighbour_not_across_weak_ties():
    # clusters: 0 tagged room, 1 a piece of it (strong ties), 2 a room behind a door (weak)
    labels = np.array([0, 0, 0, 1, 1, 2, 2, 2])
    pairs = np.array([[0, 1], [1, 2], [0, 2], [2, 3], [1, 3], [3, 4], [4, 5], [5, 6], [6, 7]])
    w = np.array([1, 1, 1, 1, 1, 1, 0.01, 1, 1], dtype=float)
    out = _merge_untagged(labels, {0}, pairs, w, 0.05)
    assert out[3] == out[4] == out[0]  # the piece joined the room
    assert out[5] == out[6] == out[7] != out[0]  # the room behind the door stayed
    # two tagged clusters never merge, however strong their ties
    out2 = _merge_untagged(labels, {0, 1, 2}, pairs, w, 0.0)
    assert len(set(out2.tolist())) == 3


def test_small_untagged_regions_join_the_longest_boundary():
    lab = np.zeros((10, 12), dtype=np.int32)
    lab[:, :5] = 1
    lab[:, 5:11] = 2
    lab[0:2, 11] = 3  # 2 cells touching region 2 only
    lab[4:6, 4:6] = 4  # 4 cells: 2 pairs with 1, 2 with 2, 2 with 1 below/above
    out = _absorb_small(lab, keep={1, 2}, min_cells=5)
    assert set(np.unique(out).tolist()) == {0, 1, 2}
    assert out[0, 11] == 2
    kept = _absorb_small(lab, keep={1, 2, 3, 4}, min_cells=5)
    assert np.array_equal(kept, lab)


def test_alcoves_and_pockets_join_a_room_behind_a_door_does_not():
    lab = np.zeros((60, 30), dtype=np.int32)
    lab[:, :15] = 1  # the tagged room
    lab[:30, 15:] = 2  # an alcove: one neighbour, a 3 m wide opening
    lab[31:, 16:] = 3  # a room behind a 1 m door (column 15, rows 40..49)
    lab[40:50, 15] = 3
    lab[54, 0:5] = 0  # a pocket in the corner of room 1, reached through a 0.3 m gap
    lab[54, 1:4] = 4
    lab[55:, 0:5] = 4
    lab[55:, 5] = 0
    grid = OccupancyGrid(np.where(lab > 0, FREE, OCCUPIED), 0.1)
    out = _absorb_pockets(lab, {1}, grid, pocket_m=0.7, alcove_m=2.5)
    assert (out[lab == 2] == 1).all() and (out[lab == 4] == 1).all()
    assert (out[lab == 3] == 3).all()
    # tagged regions stay whatever their shape
    assert np.array_equal(_absorb_pockets(lab, {1, 2, 3, 4}, grid, 0.7, 2.5), lab)


def test_random_walker_splits_a_chain_at_its_weak_link():
    n = 10
    pairs = np.array([[i, i + 1] for i in range(n - 1)])
    w = np.ones(n - 1)
    w[6] = 0.01  # between points 6 and 7
    prob = core.random_walk_assign(n, pairs, w, [np.array([0]), np.array([9])], np.arange(n))
    side = np.argmax(prob, axis=0)
    assert side.tolist() == [0] * 7 + [1] * 3
    assert np.allclose(prob.sum(axis=0), 1.0)


def test_trajectory_alignment_recovers_a_rigid_transform():
    rng = np.random.default_rng(1)
    est = rng.uniform(-10, 10, size=(50, 2))
    th = 0.7
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    ref = est @ rot.T + [3.0, -2.0]
    r, t = align_trajectories(est, ref)
    assert np.allclose(r, rot) and np.allclose(t, [3.0, -2.0])


class _World:
    """A two-room world in its own frame; the 'SLAM' map is the same floor seen from a start
    pose (4, 2, 90°), as the SLAM plug-in's map frame starts at the chair's start pose."""

    def __init__(self):
        data = np.full((110, 250), OCCUPIED)
        data[5:105, 5:125] = FREE
        data[5:105, 128:245] = FREE
        data[45:65, 125:128] = FREE
        self.grid = OccupancyGrid(data, 0.05)
        lab = np.zeros(data.shape, dtype=np.int32)
        lab[5:105, 5:126] = 1
        lab[5:105, 126:245] = 2
        self.labels = np.where(self.grid.free(), lab, 0)
        self.rooms = {
            "kitchen": types.SimpleNamespace(name="kitchen", label_id=1),
            "lounge": types.SimpleNamespace(name="lounge", label_id=2),
        }
        self.start = Pose2D(4.0, 2.0, math.pi / 2)


def _slam_view(world: _World) -> OccupancyGrid:
    """The world's map in SLAM's frame (origin at the start pose): the same cells, with the
    grid origin expressed relative to the start pose."""
    origin = world.start.inverse().compose(world.grid.origin)
    return OccupancyGrid(world.grid.data.copy(), world.grid.resolution, origin)


def test_tour_metric_scores_in_the_slam_frame():
    world = _World()
    grid = _slam_view(world)
    s = world.start
    # sanity: a world point and its map-frame image are both free / both walls
    wx, wy = 3.0, 2.5
    mp = s.inverse_transform_points(np.array([[wx, wy]]))[0]
    cw = world.grid.world_to_cell(np.array([[wx, wy]]))[0]
    cm = grid.world_to_cell(mp[None])[0]
    assert world.grid.free()[cw[0], cw[1]] == grid.free()[cm[0], cm[1]]
    tags = []
    for label, x, y in (("kitchen", 3.0, 3.0), ("lounge", 9.0, 2.0)):
        p = s.inverse_transform_points(np.array([[x, y]]))[0]
        tags.append(Tag(label, pose=Pose2D(float(p[0]), float(p[1]))))
    # the trajectory: SLAM poses in the map frame, true ones in the world frame
    true_xy = np.column_stack([np.linspace(1, 11, 40), np.linspace(1, 4, 40)])
    map_xy = s.inverse_transform_points(true_xy)
    run = types.SimpleNamespace(
        groundtruth=[{"t": i * 0.1, "x": x, "y": y} for i, (x, y) in enumerate(true_xy)],
        estimated=[(i * 0.1, x, y, 0.0) for i, (x, y) in enumerate(map_xy)],
        estimate_source="slam",
        world=world,
    )
    rot, off = _map_to_world(run)
    assert np.allclose(rot @ [1.0, 0.0], [math.cos(s.theta), math.sin(s.theta)], atol=1e-6)
    assert np.allclose(off, [s.x, s.y], atol=1e-6)
    res = score_tour_map(grid, tags, world, rot, off)
    assert res["seg_iou_mean"] > 0.9 and res["seg_rooms_scored"] == 2
    # without the alignment (identity) the truth lands elsewhere and the score collapses
    bad = score_tour_map(grid, tags, world, np.eye(2), np.zeros(2))
    assert bad.get("seg_rooms_scored", 0) < 2 or bad["seg_iou_mean"] < 0.5


def test_an_entering_tag_at_the_door_does_not_pull_the_corridor_into_the_room():
    from tourguide.plugins.segmentation import segment
    from tourguide.plugins.segmentation.evaluate import TruthRooms, score

    world = _World()
    truth = TruthRooms(world.labels, {1: "kitchen", 2: "lounge"})
    # "we are entering the kitchen", said on the lounge side of the door (x 6.4..7)
    tags = [
        Tag("kitchen", pose=Pose2D(3.0, 3.0)),
        Tag("kitchen", pose=Pose2D(6.8, 2.75), position="entering"),
        Tag("lounge", pose=Pose2D(10.0, 2.0)),
    ]
    smap = segment(world.grid, tags, "semantic")
    assert score(smap, truth)["iou_mean"] > 0.9
    (kitchen,) = smap.find("kitchen")
    assert {t.position for t in kitchen.tags} == {"at", "entering"}
    # with only an "entering" tag, that tag still names (and shapes) the place
    only = segment(world.grid, [tags[1], tags[2]], "semantic")
    assert only.find("kitchen")
