"""QMDP question selection (seed 000 Eqs. 4-11) and answer integration (Eq. 9)."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.grounding.plugin import GroundingPlugin
from tourguide.plugins.grounding.scene import PROFILE_BINS
from tourguide.plugins.questions.plugin import QuestionsPlugin, question_text
from tourguide.plugins.questions.qmdp import QuestionParams, expected_value, question_cost
from tourguide.robot.messages import Pose2D, SpatialDescription


def test_expected_value_is_zero_for_an_uninformative_question_and_positive_otherwise():
    p = np.array([0.5, 0.5])
    flat = np.array([[0.45, 0.45], [0.45, 0.45], [0.1, 0.1]])
    assert expected_value(p, flat, 1.0) == pytest.approx(0.0, abs=1e-12)
    sharp = np.array([[0.95, 0.0], [0.0, 0.95], [0.05, 0.05]])
    # a perfect yes/no question about two equally likely regions gains ln 2 with p = 0.95
    assert expected_value(p, sharp, 1.0) == pytest.approx(0.95 * np.log(2), rel=1e-6)
    assert expected_value(p, sharp, 2.0) == pytest.approx(2 * 0.95 * np.log(2), rel=1e-6)


def test_question_cost_is_linear_in_its_features():
    prm = QuestionParams()
    base = question_cost(prm, 100.0, None, None, 0)
    assert base == pytest.approx(prm.base_cost)
    assert question_cost(prm, 100.0, None, None, 2) == pytest.approx(base + 2 * prm.count_weight)
    just = question_cost(prm, 100.0, 100.0, 100.0, 0)
    assert just == pytest.approx(base + prm.recent_weight + prm.grounding_weight)
    later = question_cost(prm, 100.0, 40.0, None, 0)
    assert base < later < base + prm.recent_weight


def test_question_wording_with_and_without_context():
    assert question_text("lounge", "behind", "robot") == "Is the lounge behind me?"
    assert question_text("lounge", "near", "conference room") == (
        "Is the lounge near the conference room?"
    )
    assert question_text("lounge", "left", "robot", "You said x.").startswith("You said x. Is")


def _profile_in_box(x: float, x0: float, x1: float, half_y: float = 1.5) -> np.ndarray:
    """The range profile at (x, 0) inside the box [x0, x1] × [-half_y, half_y] (m)."""
    a = -np.pi + (np.arange(PROFILE_BINS) + 0.5) * 2 * np.pi / PROFILE_BINS
    c, s = np.cos(a), np.sin(a)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (x1 - x) / c, np.where(c < 0, (x0 - x) / c, np.inf))
        ty = np.where(s != 0, half_y / np.abs(s), np.inf)
    return np.minimum(np.minimum(tx, ty), 30.0)


def _two_candidates():
    """A graph with a hallway region (tagged) and two untagged rooms: one ahead, one behind.
    Each node sees exactly its own box (a room or the hallway)."""
    classify = lambda prof: np.tile([0.1, 0.85, 0.05], (len(prof), 1))  # noqa: E731
    cfg = {"grounding": {"particles": 2, "min_region_nodes": 3}, "loop": {"seed": 0}}
    g = GroundingPlugin(cfg, classify=classify)
    boxes = [(-14, -8), (-4, 4), (8, 14)]
    i = 0
    for x0, x1 in boxes:
        for x in range(x0, x1 + 1):
            prof = _profile_in_box(float(x), x0 - 0.5, x1 + 0.5)
            g.observe_profile(float(i), Pose2D(float(x), 0.0, 0.0), prof)
            i += 1
    g.add_tag("hallway", 0.0, 0.0)
    return g


def test_select_asks_the_question_that_splits_two_candidates_and_the_answer_settles_it():
    g = _two_candidates()
    assert len(g.graph.best().regions) == 3
    did = g.describe(SpatialDescription("lounge", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    dist = g.distribution(did)
    assert dist is not None and entropy_of(dist) > 0.6
    q = QuestionsPlugin({"questions": {"non_situated": False}}, grounding=g)
    question = q.select(10.0, Pose2D(0.0, 0.0, 0.0))
    assert question is not None and question.relation in ("front", "behind")
    assert question.text.endswith("me?") and question.description_id == did
    q.answer(question, "yes" if question.relation == "front" else "no", 11.0)
    after = g.distribution(did)
    assert entropy_of(after) < 0.35
    ahead = max(after, key=after.get)
    assert (
        g.graph.region_set(g.graph.best()).centroids[
            list(g.graph.region_set(g.graph.best()).ids).index(ahead)
        ][0]
        > 5
    )


def test_no_question_when_certain_invalid_answers_change_nothing_and_the_cap_holds():
    g = _two_candidates()
    did = g.describe(SpatialDescription("lounge", "behind", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    q = QuestionsPlugin({"questions": {"non_situated": False, "follow_cost": 0.0}}, grounding=g)
    # "behind" already picks one region: no question is worth more than its cost (the value
    # left is the "not yet mapped" part, well below a fresh grounding's ln 2 ≈ 0.69)
    assert entropy_of(g.distribution(did)) < 0.2
    ranked = q.candidates(5.0, Pose2D(0.0, 0.0, 0.0))
    cost = q.params.base_cost
    assert ranked and ranked[0][1] + cost < 0.15
    assert q.select(5.0, Pose2D(0.0, 0.0, 0.0)) is None
    did2 = g.describe(SpatialDescription("chapel", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    before = g.distribution(did2)
    capped = QuestionsPlugin(
        {"questions": {"non_situated": False, "max_per_description": 1, "recent_weight": 0.0}},
        grounding=g,
    )
    first = capped.select(50.0, Pose2D(0.0, 0.0, 0.0))
    assert first is not None and first.description_id == did2
    capped.answer(first, "invalid", 51.0)
    assert g.distribution(did2) == pytest.approx(before)
    later = [capped.select(200.0 + 50 * i, Pose2D(0.0, 0.0, 0.0)) for i in range(3)]
    assert all(x is None or x.description_id != did2 for x in later)  # one per description


def test_default_plugins_include_grounding_and_questions():
    from tourguide.plugins.manager import DEFAULT_PLUGINS

    assert DEFAULT_PLUGINS["tourguide.grounding"].endswith("grounding:make_plugin")
    assert DEFAULT_PLUGINS["tourguide.questions"].endswith("questions:make_plugin")


def entropy_of(dist: dict[int, float]) -> float:
    p = np.array([v for v in dist.values() if v > 0])
    return float(-(p * np.log(p)).sum())


def test_the_hallway_is_no_landmark_for_a_non_situated_question():
    """Every room is "near the hallway": a tagged hallway must not become the landmark L of
    "Is the F near the L?" (the simulated guide judges it from the hallway's centroid, in the
    middle of a 50 m hallway, and says no, which pushed the right room down)."""
    g = _two_candidates()
    g.describe(SpatialDescription("lounge", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    q = QuestionsPlugin({"questions": {"landmark_confidence": 0.0}}, grounding=g)
    ranked = q.candidates(10.0, Pose2D(0.0, 0.0, 0.0))
    assert ranked and all(c.landmark != "hallway" for c, _ in ranked)
    assert {c.relation for c, _ in ranked} >= {"front", "behind"}


def test_are_we_in_waits_until_the_chair_has_settled_in_the_region():
    """Right after entering a place the guide names it (if it is a tagged one) and the
    region holding the chair is still in flux: "Are we in the F?" waits until the chair's
    newest ``in_settle_nodes`` nodes lie in the region that holds it."""
    g = _two_candidates()  # the newest nodes are in the room at x = 8..14
    g.describe(SpatialDescription("lounge", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    for settle, where, asked in ((3, 12.0, True), (3, -10.0, False), (0, -10.0, True)):
        q = QuestionsPlugin(
            {"questions": {"in_settle_nodes": settle, "non_situated": False}}, grounding=g
        )
        ranked = q.candidates(10.0, Pose2D(where, 0.0, 0.0))
        assert ("in" in {c.relation for c, _ in ranked}) is asked, (settle, where)


def test_relation_weight_mixes_the_value_on_the_posterior_with_the_value_on_gamma_f():
    """Tenth pass: V = (1 − β) V_posterior + β V_γf. The far room is tagged "kitchen", so
    the posterior of "the lounge is away from me" holds it at 0.08 while seed 000's γ_f
    (no tags) splits the two rooms evenly: "in front of me?" is worth little on the
    posterior and ln 2-ish on γ_f. With one description the mixture is exactly linear,
    and at a cost the posterior's value does not cover, β = 0.5 asks."""
    g = _two_candidates()
    g.add_tag("kitchen", 11.0, 0.0)
    g.describe(SpatialDescription("lounge", "away", "robot", 0.0, Pose2D(0.0, 0.0, 0.0)))
    here = Pose2D(0.0, 0.0, 0.0)

    def values(extra):
        q = QuestionsPlugin({"questions": {"non_situated": False, **extra}}, grounding=g)
        return {c.relation: v for c, v in q.candidates(10.0, here)}

    post, rel, mix = (
        values({"relation_weight": 0.0}),
        values({"value_over": "relation"}),
        values({"relation_weight": 0.5}),
    )
    assert rel["front"] > post["front"] + 0.1
    for k in ("front", "behind"):
        assert mix[k] == pytest.approx(0.5 * (post[k] + rel[k]), abs=1e-9)
    dear = {"non_situated": False, "base_cost": 0.25}
    alone = {**dear, "relation_weight": 0.0}
    assert QuestionsPlugin({"questions": alone}, grounding=g).select(10.0, here) is None
    asked = QuestionsPlugin({"questions": {**dear, "relation_weight": 0.5}}, grounding=g)
    assert asked.select(10.0, here) is not None
