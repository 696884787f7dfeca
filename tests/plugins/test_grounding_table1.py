"""Seed 000's Table I quantity (eighth pass): its entropies are nats of the figure grounding
γ_f of Eqs. 2, 3 and 9 over the regions its Figs. 3-5 print, and ``relation_grounding`` is
that γ_f (no compatibility factor, no joint) beside the plug-in's posterior."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.grounding.bench import TABLE_I, TABLE_I_SUPPORT
from tourguide.plugins.grounding.grounding import (
    Answer,
    AnswerModel,
    RegionSet,
    entropy,
    ground,
    relation_grounding,
    relation_to_landmark,
)
from tourguide.plugins.grounding.relations import RelationParams
from tourguide.plugins.grounding.scene import TYPE_NAMES
from tourguide.plugins.questions.qmdp import QuestionParams
from tourguide.robot.messages import Pose2D

P = RelationParams()

#: Seed 000's printed groundings (without questions, with questions) per Table I row, in
#: TABLE_I's order: Fig. 3 (7 printed regions, whose prior sums to 0.91; the eighth region
#: holds the remaining 0.09), Fig. 5, Fig. 4.
FIGURES = (
    ([0.12, 0.11, 0.09, 0.24, 0.15, 0.09, 0.11, 0.09], [0.76, 0.22, 0.02]),
    ([0.61, 0.01, 0.39], [0.99, 0.01]),
    ([0.17, 0.41, 0.21, 0.20], [0.90, 0.10]),
)


def test_table_one_is_in_nats_over_the_regions_its_figures_print():
    """The figures' probabilities give Table I's entropies in nats, not bits, over exactly
    the printed regions (``TABLE_I_SUPPORT``); the tolerance is what two printed decimals
    allow (Fig. 5's 0.01 alone may be 0.005-0.015: ±0.03 nats)."""
    for (_text, h0, h1, _n), (prior, post), k in zip(TABLE_I, FIGURES, TABLE_I_SUPPORT,
                                                     strict=True):  # fmt: skip
        assert len(prior) == k
        assert entropy(np.array(prior)) == pytest.approx(h0, abs=0.03)
        assert entropy(np.array(post)) == pytest.approx(h1, abs=0.005)
        assert entropy(np.array(prior)) / np.log(2) > h0 + 0.25  # bits would not match


def _hallway_and_rooms() -> RegionSet:
    """A tagged hallway along x and three rooms down it: one tagged "kitchen"."""
    hall = np.column_stack([np.linspace(0, 40, 41), np.zeros(41)])
    corners = np.array([[0, 0], [1, 0], [0, 1]])
    pts = [hall] + [np.array([c]) + corners for c in ((30.0, 6.0), (36.0, -6.0), (24.0, -6.0))]
    return RegionSet(
        ids=np.arange(4),
        centroids=np.array([p.mean(axis=0) for p in pts]),
        points=pts,
        labels=[{"hallway": 1.0}, {}, {}, {"kitchen": 1.0}],
        types=np.array([[0.9, 0.1, 0.0]] + [[0.05, 0.9, 0.05]] * 3),
        type_names=TYPE_NAMES,
    )


def test_relation_grounding_is_eq_3_without_the_compatibility_factor():
    regions = _hallway_and_rooms()
    chair = Pose2D(2.0, 0.0, 0.0)
    r, ok = relation_to_landmark(regions, "down", "hallway", chair, P)
    assert ok
    gamma = relation_grounding(regions, "down", "hallway", chair, P)
    assert gamma == pytest.approx(r / r.sum())
    posterior = ground(regions, "lounge", "down", "hallway", chair, P)
    # the tagged kitchen keeps its relation share in γ_f; the posterior discounts it
    assert gamma[3] > 0.25
    assert posterior[3] < 0.06
    assert entropy(gamma) > entropy(posterior)
    # Eq. 9: an answer multiplies its likelihood into both alike
    model = AnswerModel()
    ans = Answer("behind", "robot", Pose2D(33.0, 0.0, 0.0), "yes")
    rb, _ = relation_to_landmark(regions, "behind", "robot", ans.pose, P)
    like = model.likelihood("yes", rb)
    after = relation_grounding(regions, "down", "hallway", chair, P, [(ans, like)])
    assert after == pytest.approx(r * like / (r * like).sum())
    assert after[2] < gamma[2]  # the room ahead of the asking chair lost mass


def test_relation_grounding_is_none_while_pending():
    regions = _hallway_and_rooms()
    regions.labels[0] = {}
    regions.types[:, 0] = 0.0  # no region can be the hallway: the landmark is unknown
    assert relation_grounding(regions, "down", "hallway", Pose2D(2.0, 0.0, 0.0), P) is None


def test_value_over_is_checked():
    assert QuestionParams.from_config({}).value_over == "posterior"
    assert QuestionParams.from_config({"value_over": "relation"}).value_over == "relation"
    with pytest.raises(ValueError, match="value_over"):
        QuestionParams.from_config({"value_over": "bits"})


@pytest.mark.slow
def test_the_oracle_names_the_question_row_one_misses_and_its_value_below_its_cost():
    """Ninth pass: with the ninth pass's valuation (on the posterior alone, base_cost 0.12),
    row 1 ("the lounge is down the hallway") asks two
    questions; over the rest of the tour the question whose truthful answer would remove
    the most of γ_f is "Is the lounge next to the kitchen?" (the tagged kitchen keeps 0.41
    of γ_f), and its QMDP value stays below the follow action (Q̄ < 0): the posterior it is
    valued on gives the tagged kitchen only 0.06."""
    from tourguide.plugins.grounding.bench import table1_oracle

    steps = table1_oracle(1, NINTH_PASS_VALUE)
    late = [s for s in steps if s["t"] > 100]
    assert late
    best = [s["best"][0] for s in late]
    assert all(b[1:4] == ("next_to", "kitchen", "yes") for b in best)
    assert all(b[0] > 0.5 for b in best)  # nats of γ_f a truthful "yes" would remove
    assert all(b[4] < 0 for b in best)  # Q̄ below the follow action's (follow_cost 0)


#: The ninth pass's valuation: questions valued on the posterior alone, base_cost 0.12.
NINTH_PASS_VALUE = {"questions.relation_weight": 0.0, "questions.base_cost": 0.12}


@pytest.mark.slow
def test_table_one_reductions_of_gamma_f_at_least_the_papers_with_the_defaults():
    """Tenth pass: with the defaults (a hallway piece beside no wall, questions valued on
    γ_f and the posterior) every Table I row's γ_f reduction is at least seed 000's and the
    described place is the top-1; with the ninth pass's valuation row 1 falls short."""
    from tourguide.plugins.grounding.bench import table1

    for r in table1():
        assert r["reduction_eq3"] >= r["paper_reduction"], r
        assert r["top1_q"] == 1.0
        assert r["questions"] <= 3
    row1 = table1(NINTH_PASS_VALUE)[0]
    assert row1["reduction_eq3"] < row1["paper_reduction"]
