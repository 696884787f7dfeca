"""The one-dimensional fit of ``min_word_margin`` on a run recorded with the other
thresholds in force (calibrate --word-margin-only)."""

from __future__ import annotations

import pytest

from tourguide.dialog.speech.calibrate import fit_word_margin, word_margin_figures
from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR

IG = [t for _, t in IN_GRAMMAR]


def _t(kind, ref, wm, semantic=True, accepted=True, cond="clean"):
    return {
        "kind": kind,
        "cond": cond,
        "ref": ref,
        "accepted": accepted,
        "semantic": semantic and accepted and kind == "ig",
        "word_margin_content_min": wm,
    }


def _trials(oog_wm: float):
    # calibration half (even indices): 8 right words at 0.5, one right at -1.2, one wrong
    # name at -2.0; one rejected line; chatter at oog_wm
    rows = [_t("ig", IG[2 * i], 0.5) for i in range(8)]
    rows += [_t("ig", IG[16], -1.2), _t("ig", IG[18], -2.0, semantic=False)]
    rows += [_t("ig", IG[20], 99.0, accepted=False)]
    rows += [_t("oog", OUT_OF_GRAMMAR[2 * i], 1.0, accepted=False) for i in range(9)]
    rows += [_t("oog", OUT_OF_GRAMMAR[18], oog_wm)]
    # held-out half (odd): a wrong name the fit never sees
    rows += [_t("ig", IG[1], -1.9, semantic=False)]
    return rows


def test_figures_apply_the_word_margin_on_top_of_the_recorded_decisions():
    rows = _trials(-0.5)
    off = word_margin_figures(rows, -99.0)
    assert off["clean_semantic"] == pytest.approx(9 / 12)
    assert off["clean_wrong"] == 2.0
    assert off["oog_clean"] == pytest.approx(0.1)
    on = word_margin_figures(rows, -1.5)
    assert on["clean_semantic"] == pytest.approx(9 / 12)  # -1.2 kept, rejected stays out
    assert on["clean_wrong"] == 0.0
    assert word_margin_figures(rows, -1.0)["clean_semantic"] == pytest.approx(8 / 12)


def test_fit_trades_a_wrong_accept_against_rejections_on_the_calibration_half():
    rows = _trials(-0.5)
    # a wrong label costs 2 rejections: rejecting the -2.0 wrong name and nothing right wins
    fit = fit_word_margin(rows, max_false_accept=0.2, wrong_cost=2.0)
    assert -2.0 < fit["min_word_margin"] <= -1.2
    assert fit["calibration_half"]["clean_wrong"] == 0.0
    # the lowest such threshold (-1.9) keeps the held-out wrong name at -1.9: the held-out
    # half's figure is the honest one
    assert fit["held_out_half"]["clean_wrong"] == 1.0
    # a wrong accept worth nothing: the check stays off
    assert fit_word_margin(rows, max_false_accept=0.2, wrong_cost=0.0)["min_word_margin"] == -99.0


def test_fit_meets_the_false_accept_bound_first():
    # chatter at -0.8 on the calibration half: 10% accepted; a 5% bound needs a threshold
    # above it, at the price of the right -1.2 line
    fit = fit_word_margin(_trials(-0.8), max_false_accept=0.05, wrong_cost=0.0)
    assert fit["min_word_margin"] > -0.8
    assert fit["calibration_half"]["clean_semantic"] == pytest.approx(8 / 11)
    assert fit["calibration_half"]["oog_clean"] == 0.0
