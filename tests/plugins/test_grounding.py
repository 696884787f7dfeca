"""Relation models, the grounding equations (seed 000 Eqs. 1-3, 9) and the grounding plug-in."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import (
    Answer,
    AnswerModel,
    RegionSet,
    entropy,
    ground,
    landmark_distribution,
)
from tourguide.plugins.grounding.plugin import GroundingPlugin, profile_from_scans
from tourguide.plugins.grounding.relations import (
    RELATIONS,
    Axis,
    RelationParams,
    fit_params,
    relation_likelihood,
)
from tourguide.plugins.grounding.scene import PROFILE_BINS, TYPE_NAMES
from tourguide.robot.messages import LaserScan, Pose2D, SpatialDescription

P = RelationParams()
ORIGIN = Pose2D(0.0, 0.0, 0.0)


def test_direction_relations_follow_the_reference_heading():
    pts = np.array([[10.0, 0.0], [-10.0, 0.0], [0.0, 10.0], [0.0, -10.0]])
    expect = {"front": 0, "behind": 1, "left": 2, "right": 3}
    for rel, k in expect.items():
        r = relation_likelihood(rel, pts, ORIGIN, P)
        assert r[k] > 0.95 and np.delete(r, k).max() < 0.05, (rel, r)
    # turning the chair by 90 degrees turns the answers with it
    turned = Pose2D(0.0, 0.0, math.pi / 2)
    assert relation_likelihood("front", pts, turned, P)[2] > 0.95


def test_near_and_away_are_complements_with_a_soft_edge_at_6_m():
    pts = np.array([[2.0, 0.0], [6.0, 0.0], [12.0, 0.0]])
    near = relation_likelihood("near", pts, ORIGIN, P)
    away = relation_likelihood("away", pts, ORIGIN, P)
    assert np.allclose(near + away, 1.0)
    assert near[0] > 0.95 and abs(near[1] - 0.5) < 1e-9 and near[2] < 0.05


def test_down_the_hallway_needs_distance_along_the_axis_and_stays_near_it():
    axis = Axis((25.0, 0.0), (1.0, 0.0), -25.0, 25.0)
    chair = Pose2D(2.0, 0.0, 0.0)
    pts = np.array([[30.0, 5.0], [3.0, 5.0], [30.0, 30.0], [80.0, 0.0]])
    r = relation_likelihood("down", pts, chair, P, axis=axis, viewer=chair)
    assert r[0] > 0.9  # far along the hallway, just off it
    assert r[1] < 0.1  # next to the chair
    assert r[2] < 0.1  # far from the hallway's axis
    assert r[3] < 0.1  # beyond the hallway's end


def test_past_and_across_and_unknown_relations():
    lm = Pose2D(10.0, 0.0, 0.0)  # landmark frame looking away from a chair at the origin
    r = relation_likelihood("past", np.array([[15.0, 0.0], [5.0, 0.0]]), lm, P)
    assert r[0] > 0.9 and r[1] < 0.1
    across = relation_likelihood(
        "across", np.array([[10.0, 8.0], [18.0, 0.0]]), lm, P, axis=Axis((0, 0), (1, 0), -50, 50)
    )
    assert across[0] > 0.8 and across[1] < 0.1
    assert set(RELATIONS) >= {"near", "away", "front", "behind", "left", "right", "down"}
    with pytest.raises(ValueError, match="unknown spatial relation 'under'"):
        relation_likelihood("under", np.zeros((1, 2)), ORIGIN, P)


def test_fit_params_recovers_a_sharper_distance_edge():
    rng = np.random.default_rng(0)
    d = rng.uniform(0, 12, 400)
    figs = np.column_stack([d, np.zeros_like(d)])
    truth = d + rng.normal(0, 0.2, len(d)) < 6.0  # a person with a sharp 6 m notion
    fitted = fit_params("near", figs, [ORIGIN] * len(d), truth)
    assert fitted.distance_width < 0.5 < P.distance_width


def _regions() -> RegionSet:
    """A hallway along x (tagged) and three rooms: two down the hallway, one behind."""
    hall = np.column_stack([np.linspace(0, 40, 41), np.zeros(41)])
    rooms = {"a": (30.0, 6.0), "b": (36.0, -6.0), "c": (-8.0, 0.0)}
    pts = [hall] + [np.array([c]) + np.array([[0, 0], [1, 0], [0, 1]]) for c in rooms.values()]
    types = np.array([[0.9, 0.1, 0.0]] + [[0.05, 0.9, 0.05]] * 3)
    return RegionSet(
        ids=np.array([1, 2, 3, 4]),
        centroids=np.array([p.mean(axis=0) for p in pts]),
        points=pts,
        labels=[{"hallway": 1.0}, {}, {}, {"kitchen": 1.0}],
        types=types,
        type_names=TYPE_NAMES,
    )


def test_landmark_distribution_eq1_uses_labels_and_types():
    regs = _regions()
    p = landmark_distribution(regs, "hallway")
    assert p.sum() == pytest.approx(1.0) and int(np.argmax(p)) == 0
    assert landmark_distribution(regs, "lounge").sum() == 0  # nobody is the lounge yet


def test_ground_down_the_hallway_then_an_answer_by_eq9():
    regs = _regions()
    chair = Pose2D(2.0, 0.0, 0.0)
    p = ground(regs, "lounge", "down", "hallway", chair, P)
    assert p is not None and p.sum() == pytest.approx(1.0)
    assert p[1] + p[2] > 0.9  # the two rooms down the hallway
    assert p[3] < 0.05  # the kitchen is tagged as something else and is behind
    h0 = entropy(p)
    # "Is the lounge to the left of me?" - "yes", asked from (30, 0) facing +x
    ans = Answer("left", "robot", Pose2D(31.0, 0.0, 0.0), "yes")
    like = AnswerModel().likelihood("yes", relation_likelihood("left", regs.centroids, ans.pose, P))
    q = ground(regs, "lounge", "down", "hallway", chair, P, [(ans, like)])
    assert q[1] > 0.8 and entropy(q) < h0 - 0.3
    # a description whose landmark has no region yet stays pending
    assert ground(regs, "lounge", "near", "chapel", chair, P) is None


def test_answer_model_probabilities_sum_to_one():
    m = AnswerModel(0.1, 0.05)
    r = np.array([0.0, 0.3, 1.0])
    tot = sum(m.likelihood(z, r) for z in ("yes", "no", "invalid"))
    assert np.allclose(tot, 1.0)


def test_profile_from_scans_rotates_robot_points_into_map_axes():
    # one beam straight ahead hitting at 3 m; the chair faces +y in the map
    scan = LaserScan(0.0, np.array([3.0]), 0.0, 0.01)
    prof = profile_from_scans(Pose2D(5.0, 5.0, math.pi / 2), (scan,), 30.0)
    k = int(np.argmin(prof))
    bearing = -math.pi + (k + 0.5) * 2 * math.pi / PROFILE_BINS
    assert prof[k] == pytest.approx(3.0) and abs(bearing - math.pi / 2) < 2 * math.pi / PROFILE_BINS


def _corridor_profile(x: float) -> np.ndarray:
    """A range profile inside an infinite 3 m corridor along x (analytic)."""
    a = -math.pi + (np.arange(PROFILE_BINS) + 0.5) * 2 * math.pi / PROFILE_BINS
    s = np.abs(np.sin(a))
    return np.minimum(np.where(s > 1e-6, 1.5 / np.maximum(s, 1e-6), 30.0), 30.0)


def test_plugin_grounds_a_pending_description_once_regions_appear():
    classify = lambda prof: np.tile([0.8, 0.15, 0.05], (len(prof), 1))  # noqa: E731
    cfg = {"grounding": {"particles": 3}, "loop": {"seed": 0}}
    g = GroundingPlugin(cfg, classify=classify)
    did = g.describe(SpatialDescription("lounge", "behind", "robot", 0.0, Pose2D(20.0, 0.0, 0.0)))
    assert g.distribution(did) is None  # no regions yet: pending
    for i in range(25):
        g.observe_profile(float(i), Pose2D(float(i), 0.0, 0.0), _corridor_profile(i))
    g.add_tag("hallway")
    dist = g.distribution(did)
    assert dist is not None and sum(dist.values()) == pytest.approx(1.0)
    assert len(g.graph.nodes) == 25
    assert g.graph.weights.sum() == pytest.approx(1.0)
    labels = g.region_labels()
    assert "hallway" in labels.values()


def test_region_landmarks_get_the_softer_region_width():
    """near/away to a region landmark use ``region_width`` (centroids are uncertain), to the
    chair ``distance_width``."""
    from tourguide.plugins.grounding.grounding import relation_to_landmark

    regions = _regions()
    pose = Pose2D(0.0, 0.0, 0.0)
    soft = RelationParams(region_width=3.0)
    sharp = RelationParams(region_width=1.0)
    # room "a" (≈ (30.3, 6.3)) and the kitchen "c" (≈ (-7.7, 0.3)): 38 m apart, not near;
    # the hallway's centroid (20, 0) is ≈ 11.7 m from "a"
    r_soft, _ = relation_to_landmark(regions, "near", "hallway", pose, soft)
    r_sharp, _ = relation_to_landmark(regions, "near", "hallway", pose, sharp)
    assert r_soft[1] > r_sharp[1]  # farther than 6 m: the softer edge keeps more
    ego_soft, _ = relation_to_landmark(regions, "near", "robot", pose, soft)
    ego_sharp, _ = relation_to_landmark(regions, "near", "robot", pose, sharp)
    assert np.allclose(ego_soft, ego_sharp)  # the chair's own distances are not softened


def test_down_a_hallway_split_into_fragments_reaches_past_the_first_fragment(monkeypatch):
    """The hallway split into two collinear regions (x 0-20 tagged, x 24-40 untagged but a
    corridor by type): a room at x = 41 beside the second fragment's end is "down the
    hallway" from x = 2; with one axis per fragment the first fragment (the likelier
    hallway: it is tagged) ends too early and only half the mass says so (the office's
    lounge, excluded by "the lounge is down the hallway")."""
    h1 = np.column_stack([np.linspace(0, 20, 21), np.zeros(21)])
    h2 = np.column_stack([np.linspace(24, 40, 17), np.zeros(17)])
    room = np.array([[41.0, 6.0], [42.0, 6.0], [41.0, 7.0]])
    regs = RegionSet(
        ids=np.array([1, 2, 3]),
        centroids=np.array([p.mean(axis=0) for p in (h1, h2, room)]),
        points=[h1, h2, room],
        labels=[{"hallway": 1.0}, {}, {}],
        types=np.array([[0.9, 0.1, 0.0], [0.9, 0.1, 0.0], [0.05, 0.9, 0.05]]),
        type_names=TYPE_NAMES,
    )
    chair = Pose2D(2.0, 0.0, 0.0)
    from tourguide.plugins.grounding import grounding as grounding_module
    from tourguide.plugins.grounding.grounding import relation_to_landmark

    r, ok = relation_to_landmark(regs, "down", "hallway", chair, P)
    assert ok and r[2] > 0.75 and r[0] == 0.0 and r[1] == 0.0
    monkeypatch.setattr(grounding_module, "HALLWAY_STRAIGHT", -1.0)  # one axis per fragment
    apart, _ = relation_to_landmark(regs, "down", "hallway", chair, P)
    assert apart[2] < 0.6
    monkeypatch.undo()
    # an L-shaped hallway (second fragment along y) keeps per-fragment axes
    h2l = np.column_stack([np.full(17, 20.0), np.linspace(4, 20, 17)])
    regs_l = RegionSet(
        ids=regs.ids,
        centroids=np.array([p.mean(axis=0) for p in (h1, h2l, room)]),
        points=[h1, h2l, room],
        labels=regs.labels,
        types=regs.types,
        type_names=TYPE_NAMES,
    )
    r2, _ = relation_to_landmark(regs_l, "down", "hallway", chair, P)
    assert r2[2] < 0.2


def test_two_descriptions_of_one_place_share_one_grounding():
    """ "The lounge is down the hallway" and "the lounge is behind you" name one place: their
    likelihoods multiply, and an answer about one moves the other."""
    classify = lambda prof: np.tile([0.1, 0.85, 0.05], (len(prof), 1))  # noqa: E731
    g = GroundingPlugin({"grounding": {"particles": 2, "min_region_nodes": 3}}, classify=classify)
    i = 0
    for x0, x1 in ((-14, -8), (-4, 4), (8, 14)):
        for x in range(x0, x1 + 1):
            a = -np.pi + (np.arange(PROFILE_BINS) + 0.5) * 2 * np.pi / PROFILE_BINS
            c, s = np.cos(a), np.sin(a)
            with np.errstate(divide="ignore"):
                tx = np.where(
                    c > 0, (x1 + 0.5 - x) / c, np.where(c < 0, (x0 - 0.5 - x) / c, np.inf)
                )
                ty = np.where(s != 0, 1.5 / np.abs(s), np.inf)
            prof = np.minimum(np.minimum(tx, ty), 30.0)
            g.observe_profile(float(i), Pose2D(float(x), 0.0, 0.0), prof)
            i += 1
    g.add_tag("hallway", 0.0, 0.0)
    away = g.describe(SpatialDescription("lounge", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    alone = g.distribution(away)
    assert alone is not None and max(alone.values()) < 0.7  # either room
    ahead = g.describe(SpatialDescription("lounge", "front", "robot", 1.0, Pose2D(0.0, 0.0, 0.0)))
    both = g.distribution(away)
    assert both == pytest.approx(g.distribution(ahead))
    assert max(both.values()) > 0.9  # "in front of me" decided it for both
