"""One region holds one named place: the joint grounding of several descriptions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import joint_exclusion


def _brute(liks, figures, exclusion):
    """Marginals by explicit enumeration of every assignment (the definition)."""
    k = len(liks[0])
    out = [np.zeros(k) for _ in liks]
    total = 0.0
    for combo in itertools.product(range(k), repeat=len(liks)):
        w = np.prod([liks[d][combo[d]] for d in range(len(liks))])
        for d, e in itertools.combinations(range(len(liks)), 2):
            if figures[d] != figures[e] and combo[d] == combo[e]:
                w *= 1.0 - exclusion
        total += w
        for d in range(len(liks)):
            out[d][combo[d]] += w
    return [o / total for o in out]


def test_joint_marginals_match_the_enumerated_definition():
    rng = np.random.default_rng(4)
    liks = [rng.random(5) for _ in range(3)]
    figures = ["lounge", "kitchen", "lounge"]  # the two lounge descriptions are not coupled
    got = joint_exclusion(liks, figures, 0.8)
    for g, want in zip(got, _brute(liks, figures, 0.8), strict=True):
        assert g == pytest.approx(want, abs=1e-12)


def test_a_settled_place_pushes_the_others_to_their_next_best_region():
    a = np.array([0.5, 0.3, 0.2])
    sure = np.array([0.98, 0.01, 0.01])  # an answered question settled this one on region 0
    c = np.array([0.4, 0.2, 0.4])
    out = joint_exclusion([a, sure, c], ["lounge", "kitchen", "lab"], 0.8)
    assert int(np.argmax(a)) == 0 and int(np.argmax(out[0])) == 1
    assert out[1][0] > 0.95
    assert out[2][2] > out[2][0]
    # without exclusion the groundings are the independent ones
    free = joint_exclusion([a, sure, c], ["lounge", "kitchen", "lab"], 0.0)
    assert free[0] == pytest.approx(a / a.sum())


def test_mean_field_fallback_agrees_on_the_top_region():
    a = np.array([0.5, 0.3, 0.2])
    sure = np.array([0.98, 0.01, 0.01])
    exact = joint_exclusion([a, sure], ["lounge", "kitchen"], 0.8)
    approx = joint_exclusion([a, sure], ["lounge", "kitchen"], 0.8, max_states=1)
    assert [int(np.argmax(m)) for m in approx] == [int(np.argmax(m)) for m in exact]
    assert approx[0] == pytest.approx(exact[0], abs=0.05)


def test_conditionals_move_the_others_exactly_as_a_new_joint_would():
    """An answer about description d multiplies d's likelihood by a factor of γ_d; the
    others' marginals from the conditionals must equal the joint recomputed with it."""
    from tourguide.plugins.grounding.grounding import joint_conditionals

    rng = np.random.default_rng(7)
    liks = [rng.random(4) for _ in range(3)]
    figures = ["lounge", "kitchen", "lab"]
    for d in range(3):
        marg, cond = joint_conditionals(liks, figures, 0.9, d)
        assert marg == pytest.approx(_brute(liks, figures, 0.9)[d], abs=1e-12)
        assert sorted(cond) == [e for e in range(3) if e != d]
        factor = np.array([0.9, 0.1, 0.1, 0.1])  # "yes" to "Are we in the F?" in region 0
        post = marg * factor
        post /= post.sum()
        answered = [v * factor if i == d else v for i, v in enumerate(liks)]
        want = _brute(answered, figures, 0.9)
        for e, c in cond.items():
            assert c.sum(axis=1) == pytest.approx(np.ones(4))
            assert post @ c == pytest.approx(want[e], abs=1e-12)


def test_a_decisive_answer_about_one_place_is_worth_more_when_it_settles_another():
    from tourguide.plugins.grounding.grounding import joint_conditionals
    from tourguide.plugins.questions.qmdp import expected_value, joint_expected_value

    # two places, two regions: "lounge" and "kitchen" are each 50/50 over both
    liks = [np.array([1.0, 1.0]), np.array([1.0, 1.0])]
    marg, cond = joint_conditionals(liks, ["lounge", "kitchen"], 0.95, 0)
    p = np.append(marg, 0.0)  # all mapped
    inv = 0.05
    lik = np.array([[0.95 * 0.9, 0.95 * 0.1, 0.475], [0.95 * 0.1, 0.95 * 0.9, 0.475],
                    [inv, inv, inv]])  # fmt: skip
    alone = expected_value(p, lik, 1.0)
    joint = joint_expected_value(p, lik, [(1.0, cond[1], marg.copy())], 1.0)
    assert alone > 0
    assert joint > 1.6 * alone  # the answer settles the kitchen too
    # an unmapped other description (m_e = 0) adds nothing
    assert joint_expected_value(p, lik, [(0.0, cond[1], marg.copy())], 1.0) == pytest.approx(alone)
