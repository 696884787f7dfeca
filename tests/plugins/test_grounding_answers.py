"""Answers must move the groundings (issue 9, finding b): a constructed case where the right
answer flips the top-1 and reduces the entropy by an amount computed from Eqs. 2, 3 and 9."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import (
    Answer,
    AnswerModel,
    RegionSet,
    compatibility,
    entropy,
    ground,
)
from tourguide.plugins.grounding.relations import RelationParams, relation_likelihood
from tourguide.plugins.grounding.scene import TYPE_NAMES
from tourguide.robot.messages import Pose2D

P = RelationParams()
CHAIR = Pose2D(0.0, 0.0, 0.0)  # at the origin facing +x


def _rooms() -> RegionSet:
    """Room A 10 m ahead, room B 7 m behind (both untagged), room C 12 m ahead tagged
    "kitchen". "The lounge is away from me" favours A (farther) over B."""
    cents = {"A": (10.0, 0.0), "B": (-7.0, 0.0), "C": (12.0, 3.0)}
    pts = [np.array([c]) + np.array([[0, 0], [0.5, 0], [0, 0.5]]) - 1 / 6 for c in cents.values()]
    return RegionSet(
        ids=np.array([1, 2, 3]),
        centroids=np.array([p.mean(axis=0) for p in pts]),
        points=pts,
        labels=[{}, {}, {"kitchen": 1.0}],
        types=np.tile([0.0, 1.0, 0.0], (3, 1)),
        type_names=TYPE_NAMES,
    )


def test_a_tagged_room_is_nearly_excluded_as_another_place():
    regs = _rooms()
    c = compatibility(regs, "lounge", label_prior=0.1)
    assert c[:2] == pytest.approx([1.0, 1.0])
    assert c[2] == pytest.approx(0.1 / 1.1)  # was 0.5: half the mass stayed on the kitchen
    assert compatibility(regs, "kitchen", label_prior=0.1)[2] == pytest.approx(1.0)
    # another description's grounding excludes its region in proportion to its mass
    ex = compatibility(regs, "lounge", 0.1, others=[np.array([0.0, 0.8, 0.2])], exclusion=0.5)
    assert ex[1] == pytest.approx(1 - 0.5 * 0.8)


def test_the_right_answer_flips_the_top1_and_the_entropy_drop_is_the_computed_one():
    regs = _rooms()
    prior = ground(regs, "lounge", "away", "robot", CHAIR, P)
    assert prior is not None and int(np.argmax(prior)) == 0  # A, wrongly
    away = relation_likelihood("away", regs.centroids, CHAIR, P)
    compat = np.array([1.0, 1.0, 0.1 / 1.1])
    expect_prior = away * compat / (away * compat).sum()
    assert prior == pytest.approx(expect_prior)
    # "Is the lounge in front of me?" - "no" (the lounge is B, behind)
    model = AnswerModel(error_rate=0.1, invalid_rate=0.05)
    front = relation_likelihood("front", regs.centroids, CHAIR, P)
    like = model.likelihood("no", front)
    post = ground(
        regs, "lounge", "away", "robot", CHAIR, P, [(Answer("front", "robot", CHAIR, "no"), like)]
    )
    assert post is not None and int(np.argmax(post)) == 1  # flipped to B
    expect_post = expect_prior * like / (expect_prior * like).sum()
    assert post == pytest.approx(expect_post)
    drop = entropy(prior) - entropy(post)
    assert drop == pytest.approx(entropy(expect_prior) - entropy(expect_post))
    assert drop > 0.25
    # a wrong answer ("yes") makes A certain instead: answers really move the grounding
    wrong = ground(
        regs, "lounge", "away", "robot", CHAIR, P,
        [(Answer("front", "robot", CHAIR, "yes"), model.likelihood("yes", front))],
    )  # fmt: skip
    assert wrong is not None and wrong[0] > 0.8 > prior[0]
