"""Answer calibration (p(the guide says yes) from the relation model) and its fit."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.grounding.bench import _fit_logistic
from tourguide.plugins.grounding.grounding import AnswerModel, calibrate


def test_the_logistic_fit_recovers_slope_and_intercept():
    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 3.0, 4000)
    y = rng.random(4000) < 1.0 / (1.0 + np.exp(-(0.5 * x - 1.0)))
    a, b = _fit_logistic(x, y.astype(float), c=100.0)
    assert a == pytest.approx(0.5, abs=0.06) and b == pytest.approx(-1.0, abs=0.15)
    # a question never answered yes gets a flat, nearly-zero fit instead of diverging
    a0, b0 = _fit_logistic(x, np.zeros_like(x))
    assert a0 == 0.0 and 1.0 / (1.0 + np.exp(-b0)) < 1e-3


def test_calibration_applies_per_question_kind_and_gives_the_unmapped_base_rate():
    table = {"near|region": (0.0, -8.0, 0.0), "front|robot": (0.5, 0.0, 0.2)}
    r = np.array([0.05, 0.5, 0.95])
    assert calibrate(r, "near", "kitchen", table) == pytest.approx(np.full(3, 1 / (1 + np.e**8)))
    assert calibrate(r, "near", "robot", table) == pytest.approx(r)  # no entry: unchanged
    got = calibrate(r, "front", "robot", table)
    assert got[1] == pytest.approx(0.5) and 0.05 < got[0] < got[2] < 0.95  # softened
    model = AnswerModel(0.1, 0.05, table)
    # p(yes | a place not mapped yet) at the base rate: 0.95 (0.1 + 0.8 * 0.2)
    assert model.unmapped_likelihood("yes", "front", "robot") == pytest.approx(0.95 * 0.26)
    assert model.unmapped_likelihood("no", "near", "kitchen") == pytest.approx(0.95 * 0.9)
    # "Are we in the F?": a place not mapped is not here, so "yes" only by mistake (sixth pass)
    assert model.unmapped_likelihood("yes", "in", "robot") == pytest.approx(0.95 * 0.1)
    assert model.unmapped_likelihood("no", "in", "robot") == pytest.approx(0.95 * 0.9)
    plain = AnswerModel(0.1, 0.05)
    assert plain.likelihood("yes", r, "near", "kitchen") == pytest.approx(0.95 * (0.1 + 0.8 * r))
    assert model.likelihood("yes", r, "near", "kitchen") == pytest.approx(
        np.full(3, 0.95 * (0.1 + 0.8 / (1 + np.e**8)))
    )


def test_dev_bench_names_an_unknown_configuration_key():
    from tourguide.plugins.grounding.bench import dev_bench

    with pytest.raises(ValueError, match="questions.nope"):
        dev_bench({"questions.nope": 1.0}, seeds=())
