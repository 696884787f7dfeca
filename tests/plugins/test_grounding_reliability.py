"""The guide-reliability mixture (ninth pass): Eq. 9 marginalized over an unknown error rate
shared by all the answers of a tour (``grounding.reliability_mixture``)."""

import itertools

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import AnswerModel, reliability_mixture


def _lik(model: AnswerModel, answers, rate):
    """Π_a p(z_a | a, R_i, rate) over the regions, answers as (z, r over the regions)."""
    out = np.ones(len(answers[0][1]))
    for z, r in answers:
        out = out * model.likelihood_at(z, np.asarray(r, dtype=float), rate)
    return out


def test_the_mixture_is_the_joint_posterior_over_the_rate_and_the_groundings():
    model = AnswerModel(error_rate=0.0)
    rates, weights = (0.0, 0.15), np.array([0.9, 0.1])
    priors = {1: np.array([0.9, 0.08, 0.02]), 2: np.array([0.5, 0.5, 0.0])}
    answers = {
        1: [("no", [1.0, 0.0, 0.0])],  # "no" about the region the description favours
        2: [("yes", [1.0, 0.0, 1.0]), ("no", [0.0, 1.0, 0.0])],
    }
    products = {d: [_lik(model, a, e) for e in rates] for d, a in answers.items()}
    factors, post = reliability_mixture(priors, products, weights)
    # brute force over (rate, γ_1, γ_2): p ∝ w_k prior_1 prior_2 Π_a p(z_a | γ, rate_k)
    joint = np.zeros((2, 3, 3))
    for k, i, j in itertools.product(range(2), range(3), range(3)):
        joint[k, i, j] = (
            weights[k] * priors[1][i] * products[1][k][i] * priors[2][j] * products[2][k][j]
        )
    joint /= joint.sum()
    for d, axis in ((1, (0, 2)), (2, (0, 1))):
        want = joint.sum(axis=axis)
        got = priors[d] * factors[d]
        np.testing.assert_allclose(got / got.sum(), want, atol=1e-12)
    np.testing.assert_allclose(post, joint.sum(axis=(1, 2)), atol=1e-12)
    # the surprising "no" (the prior's 0.9 region) is evidence that the guide errs
    assert post[1] > weights[1]


def test_with_no_prior_on_the_alternative_it_is_the_one_rate_model():
    model = AnswerModel(error_rate=0.0)
    priors = {1: np.array([0.6, 0.4])}
    prods = [_lik(model, [("yes", [1.0, 0.0])], e) for e in (0.0, 0.15)]
    factors, post = reliability_mixture(priors, {1: prods}, np.array([1.0, 0.0]))
    np.testing.assert_allclose(factors[1], prods[0], atol=1e-12)
    np.testing.assert_allclose(post, [1.0, 0.0])


def test_a_crisp_wrong_answer_leaves_the_favoured_region_alive_under_the_mixture():
    """Under ε = 0 a "no" about the only region that fits the description removes it for good;
    with the mixture it keeps a share that later answers can raise again."""
    model = AnswerModel(error_rate=0.0)
    prior = np.array([0.9, 0.05, 0.05])
    prods = [_lik(model, [("no", [1.0, 0.0, 0.0])], e) for e in (0.0, 0.15)]
    one, _ = reliability_mixture({1: prior}, {1: prods}, np.array([1.0, 0.0]))
    mix, post = reliability_mixture({1: prior}, {1: prods}, np.array([0.9, 0.1]))
    assert (prior * one[1])[0] == 0.0
    p = prior * mix[1] / float(np.sum(prior * mix[1]))
    # exactly: 0.9 * 0.1 * 0.15 against 0.05 * (0.9 + 0.1 * 0.85) twice (the invalid rate
    # cancels): the favoured region keeps 0.12 (it had 0 under the one-rate model)
    assert p[0] == pytest.approx(0.0135 / (0.0135 + 0.1 * 0.985), rel=1e-9)
    assert post[1] > 0.1  # and the guide is now more likely the one that errs


def test_the_prior_is_checked():
    from tourguide.config import default_config
    from tourguide.plugins.grounding.plugin import GroundingPlugin

    cfg = default_config()
    cfg["grounding"]["answer_error_alt_prior"] = 1.0
    with pytest.raises(ValueError, match="answer_error_alt_prior"):
        GroundingPlugin(cfg)
