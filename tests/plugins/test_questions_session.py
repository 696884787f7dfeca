"""The simulated guide's answers to the chair's questions (issue 9, finding f).

The end-to-end Session test (description, question, answer through the dialog) is
tests/plugins/test_grounding_session.py."""

from __future__ import annotations

import math

import numpy as np

from tourguide.robot.messages import Pose2D
from tourguide.sim.guide import GuideSettings, SimContext, TruthfulAnswers, make_guide
from tourguide.sim.world import builtin_world_path, load_world


def test_the_simulated_guide_reads_me_as_the_chair_and_skips_the_context_sentence():
    world = load_world(builtin_world_path("office"))
    rng = np.random.default_rng(0)
    # the guide in the hallway facing west, the chair facing east: opposite frames
    guide = make_guide("g", Pose2D(30.0, 13.25, math.pi), [], GuideSettings(), rng)
    ctx = SimContext(world, Pose2D(28.0, 13.25, 0.0), 0.9, [guide], rng)
    truth = TruthfulAnswers()
    # the lounge (x ≈ 51) is in front of the chair and behind the guide
    assert truth.answer("Is the lounge in front of me?", guide, ctx) == "yes"
    assert truth.answer("Is the lounge behind you?", guide, ctx) == "yes"
    q = "You said the lounge is down the hallway. Is the lounge behind me?"
    assert truth.answer(q, guide, ctx) == "no"
