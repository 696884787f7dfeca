"""The answer model of Eq. 9 (seed 000 §V.A.5) and how questions are valued against the
*not yet mapped* hypothesis (seventh pass)."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.grounding.grounding import AnswerModel, entropy
from tourguide.plugins.questions.qmdp import (
    QuestionParams,
    expected_value,
    with_unmapped,
)


def test_the_papers_answer_model_is_the_relation_likelihood_itself():
    """error_rate 0: p(yes | a, R) ∝ r(R), p(no | a, R) ∝ 1 − r(R) (the answer coupled with
    the question is an equivalent description). Fig. 5's case: "Is the lounge near me?" —
    yes — a region at 0.61 that is near (r 0.98) and one at 0.39 that is not (r 0.01)."""
    p = np.array([0.61, 0.39])
    r = np.array([0.98, 0.01])
    model = AnswerModel(error_rate=0.0, invalid_rate=0.05)
    yes = model.likelihood("yes", r)
    assert yes == pytest.approx(0.95 * r)
    assert model.likelihood("no", r) == pytest.approx(0.95 * (1 - r))
    post = yes * p / (yes * p).sum()
    assert post == pytest.approx(r * p / (r * p).sum())  # the invalid rate cancels
    assert post[0] > 0.99
    assert entropy(post) < 0.1 * entropy(p)
    # with an assumed error rate ε one answer moves two regions by at most (1 − ε) / ε
    for eps in (0.02, 0.1):
        m = AnswerModel(error_rate=eps, invalid_rate=0.05)
        hard = m.likelihood("yes", np.array([1.0, 0.0]))
        assert hard[0] / hard[1] == pytest.approx((1 - eps) / eps)
        soft = m.likelihood("yes", r)
        assert soft[0] / soft[1] < (1 - eps) / eps
    # "invalid" says nothing about where the place is
    assert np.ptp(model.likelihood("invalid", r)) == 0.0


def test_a_question_every_mapped_region_answers_no_is_worth_nothing_with_marginal_unmapped():
    """Three mapped candidates, none of which fits the question (r 0): the answer tells
    only whether the place is mapped. Valued with the uninformative column (sixth pass)
    such a question looked worth asking; with the marginal column it is worth 0, and a
    question that splits the candidates is worth m times its value over the regions."""
    model = AnswerModel(error_rate=0.0, invalid_rate=0.05)
    p = np.array([0.4, 0.35, 0.25])
    mapped = 0.5
    none_fit = np.vstack([model.likelihood(z, np.zeros(3)) for z in ("yes", "no", "invalid")])
    pa, lik = with_unmapped(p, none_fit, mapped, model, answers="uninformative")
    assert expected_value(pa, lik, 1.0) > 0.1
    pa, lik = with_unmapped(p, none_fit, mapped, model, answers="marginal")
    assert expected_value(pa, lik, 1.0) == pytest.approx(0.0, abs=1e-12)
    splits = np.vstack(
        [model.likelihood(z, np.array([1.0, 0.0, 0.0])) for z in ("yes", "no", "invalid")]
    )
    pa, lik = with_unmapped(p, splits, mapped, model, answers="marginal")
    assert expected_value(pa, lik, 1.0) == pytest.approx(
        mapped * expected_value(p, splits, 1.0), rel=1e-9
    )


def test_unmapped_answers_is_checked():
    assert QuestionParams.from_config({"unmapped_answers": "marginal"}).unmapped_answers == (
        "marginal"
    )
    with pytest.raises(ValueError, match="unmapped_answers"):
        QuestionParams.from_config({"unmapped_answers": "sometimes"})
