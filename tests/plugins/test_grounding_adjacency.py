"""Sixth pass: "next to" / "across from" between regions (model and the simulated guide's
geometric judgement), "down the hallway" past the mapped hallway, and "Are we in the F?"
in a place the guide has named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import RegionSet, hallway_axis, relation_to_landmark
from tourguide.plugins.grounding.relations import (
    Axis,
    RelationParams,
    adjacency_likelihood,
    relation_likelihood,
)
from tourguide.plugins.grounding.scene import TYPE_NAMES
from tourguide.robot.messages import Pose2D
from tourguide.sim.floorplan import FloorPlan
from tourguide.sim.guide import rooms_across, rooms_next_to


def _floor():
    """A hallway y 8..11 with kitchen, lounge, office south (x 0-8, 8-16, 16-24) and the
    reading room north facing the lounge (x 8-16)."""
    p = FloorPlan(24.0, 20.0, name="adjacency")
    p.corridor("hallway", (0, 8, 24, 11))
    p.room("kitchen", (0, 0, 8, 8))
    p.room("lounge", (8, 0, 16, 8))
    p.room("office", (16, 0, 24, 8))
    p.room("reading room", (8, 11, 16, 19))
    for x in (4, 12, 20):
        p.door((x, 8), vertical=False, width=1.2)
    p.door((12, 11), vertical=False, width=1.2)
    return p.to_world((1.0, 9.5, 0.0))


def test_the_guide_judges_next_to_and_across_from_the_rooms_walls():
    w = _floor()
    assert rooms_next_to(w, "lounge", "kitchen") and rooms_next_to(w, "office", "lounge")
    assert not rooms_next_to(w, "office", "kitchen")  # two rooms apart
    assert not rooms_next_to(w, "reading room", "lounge")  # the hallway between them
    assert rooms_across(w, "reading room", "lounge") and rooms_across(w, "lounge", "reading room")
    assert not rooms_across(w, "reading room", "office")  # not facing (no overlap along x)
    assert not rooms_across(w, "lounge", "kitchen")  # same side


def _regions(centres: dict[str, tuple[float, float]], half: float = 1.0) -> RegionSet:
    """Regions of 5 nodes around each centre (x spread ±``half``), the hallway typed."""
    names = list(centres)
    pts = [np.array([[cx + dx, cy] for dx in np.linspace(-half, half, 5)]) for cx, cy in
           centres.values()]  # fmt: skip
    types = np.array([[1.0, 0.0, 0.0] if n == "hallway" else [0.0, 1.0, 0.0] for n in names])
    labels = [{n: 1.0} for n in names]
    return RegionSet(
        np.arange(len(names)), np.array([p.mean(0) for p in pts]), pts, labels, types,
        tuple(TYPE_NAMES),
    )  # fmt: skip


def test_adjacency_model_separates_neighbours_from_rooms_facing_across():
    regions = _regions({"hallway": (12.0, 9.5), "kitchen": (4.0, 4.0), "lounge": (12.0, 4.0),
                        "office": (20.0, 4.0), "far": (40.0, 4.0),
                        "reading room": (12.0, 15.0)}, half=6.0)  # fmt: skip
    regions.points[0] = np.array([[x, 9.5] for x in np.arange(0.0, 45.0, 1.0)])
    regions.centroids[0] = regions.points[0].mean(0)
    regions.points[4] = np.array([[40.0 + dx, 4.0] for dx in (-1.0, 0.0, 1.0)])
    axis = hallway_axis(regions)
    assert axis is not None and abs(axis.direction[1]) < 1e-6
    prm = RelationParams()
    nxt = adjacency_likelihood("next_to", regions.points, 2, axis, prm)  # next to the lounge
    acr = adjacency_likelihood("across", regions.points, 2, axis, prm)
    assert nxt[1] > 0.9 and nxt[3] > 0.9  # kitchen and office share its walls
    assert nxt[5] < 0.05 and nxt[4] < 0.05  # the room across, the room far down the side
    assert acr[5] > 0.9 and acr[1] < 0.05 and acr[3] < 0.05
    # through the grounding: the landmark is the region labelled "lounge"
    r, ok = relation_to_landmark(regions, "across", "lounge", Pose2D(12, 9.5, 0), prm)
    assert ok and int(np.argmax(r)) == 5 and r[2] == 0.0
    with pytest.raises(ValueError):
        adjacency_likelihood("near", regions.points, 2, axis, prm)


def test_down_the_hallway_reaches_down_beyond_past_the_mapped_end():
    """The chair has mapped the hallway up to x = 20; a room at x = 28 beyond its mapped
    end is down the hallway with down_beyond 12 m, not with 3 m (the office's lounge)."""
    axis = Axis((10.0, 0.0), (1.0, 0.0), -10.0, 10.0)
    fig = np.array([[28.0, -5.0]])
    viewer = Pose2D(2.0, 0.0, 0.0)
    short = relation_likelihood("down", fig, viewer, RelationParams(down_beyond=3.0), axis=axis)
    long = relation_likelihood("down", fig, viewer, RelationParams(down_beyond=12.0), axis=axis)
    assert short[0] < 0.05 and long[0] > 0.9


def test_are_we_in_is_not_asked_in_a_place_the_guide_named():
    """In a region tagged as another place, "Are we in the lounge?" is no candidate (the
    guide has just said where we are); in an untagged one it is."""
    from tourguide.plugins.questions.plugin import QuestionsPlugin

    regions = _regions({"hallway": (0.0, 0.0), "kitchen": (10.0, 0.0)})
    assert QuestionsPlugin._here_tags(regions, Pose2D(10.0, 0.0, 0.0)) == {"kitchen"}
    assert QuestionsPlugin._here_tags(regions, Pose2D(0.0, 0.0, 0.0)) == set()  # hallway word
    regions.labels[1] = {}
    assert QuestionsPlugin._here_tags(regions, Pose2D(10.0, 0.0, math.pi)) == set()


def test_the_simulated_guide_answers_next_to_and_across_questions():
    from types import SimpleNamespace

    from tourguide.sim.guide import TruthfulAnswers

    w = _floor()
    ctx = SimpleNamespace(world=w, chair=Pose2D(12.0, 9.5, 0.0))
    guide = SimpleNamespace(x=12.0, y=9.5, heading=0.0, said=[], finished_speaking=False)
    ans = TruthfulAnswers()
    ask = lambda q: ans.answer(q, guide, ctx)  # noqa: E731
    assert ask("You said the lounge is behind me. Is the lounge next to the kitchen?") == "yes"
    assert ask("Is the lounge next to the reading room?") == "no"
    assert ask("Is the lounge across from the reading room?") == "yes"
    assert ask("Is the office across from the reading room?") == "no"


def test_a_piece_of_the_hallway_is_neither_next_to_nor_across_from_a_room():
    """Tenth pass: a region on the hallway's axis (Table I row 2's 2-node piece where the
    chair crossed from one door to the facing one) lies beside neither wall. With the
    ninth pass's side term σ(lat) it was half "next to" and half "across from" every room
    (0.5 each), so no answer about the lounge's neighbours could remove it."""
    regions = _regions({"hallway": (2.0, 9.5), "kitchen": (4.0, 4.0), "lounge": (12.0, 4.0),
                        "piece": (12.0, 9.5), "reading room": (12.0, 15.0)}, half=2.0)  # fmt: skip
    regions.points[0] = np.array([[x, 9.5] for x in np.arange(0.0, 45.0, 1.0)])
    regions.centroids[0] = regions.points[0].mean(0)
    regions.points[3] = np.array([[12.0, 9.2], [12.0, 9.8]])  # two nodes, on the axis
    regions.types[3] = [1.0, 0.0, 0.0]
    axis = hallway_axis(regions)
    prm = RelationParams()
    for lm in (1, 2, 4):  # next to / across from the kitchen, the lounge, the reading room
        assert adjacency_likelihood("next_to", regions.points, lm, axis, prm)[3] < 0.02
        assert adjacency_likelihood("across", regions.points, lm, axis, prm)[3] < 0.02
    # the rooms themselves are judged as before
    nxt = adjacency_likelihood("next_to", regions.points, 1, axis, prm)
    acr = adjacency_likelihood("across", regions.points, 4, axis, prm)
    assert nxt[2] > 0.9 and acr[2] > 0.9
    off = RelationParams(side_margin=0.0)  # the ninth pass's model
    assert 0.4 < adjacency_likelihood("next_to", regions.points, 1, axis, off)[3] < 0.6
    assert 0.4 < adjacency_likelihood("across", regions.points, 4, axis, off)[3] < 0.6
