"""The one-dimensional fits of ``min_word_margin`` (calibrate --word-margin-only) and of
``slot_margin_mid`` (calibrate --slot-margin-only) on a run recorded with the other
thresholds in force."""

from __future__ import annotations

import pytest

from tourguide.dialog.speech.calibrate import (
    fit_slot_margin,
    fit_word_margin,
    slot_factor,
    slot_margin_figures,
    word_margin_figures,
)
from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR

IG = [t for _, t in IN_GRAMMAR]


def _t(kind, ref, semantic=True, accepted=True, cond="clean", **features):
    """One bench trial record as calibrate reads it, with the given recorded features."""
    return {
        "kind": kind,
        "cond": cond,
        "ref": ref,
        "accepted": accepted,
        "semantic": semantic and accepted and kind == "ig",
        **features,
    }


def _wm(kind, ref, wm, **kw):
    return _t(kind, ref, word_margin_content_min=wm, **kw)


def _slot(kind, ref, conf, slot, **kw):
    return _t(kind, ref, confidence=conf, slot_margin=slot, **kw)


def _trials(oog_wm: float):
    # calibration half (even indices): 8 right words at 0.5, one right at -1.2, one wrong
    # name at -2.0; one rejected line; chatter at oog_wm
    rows = [_wm("ig", IG[2 * i], 0.5) for i in range(8)]
    rows += [_wm("ig", IG[16], -1.2), _wm("ig", IG[18], -2.0, semantic=False)]
    rows += [_wm("ig", IG[20], 99.0, accepted=False)]
    rows += [_wm("oog", OUT_OF_GRAMMAR[2 * i], 1.0, accepted=False) for i in range(9)]
    rows += [_wm("oog", OUT_OF_GRAMMAR[18], oog_wm)]
    # held-out half (odd): a wrong name the fit never sees
    rows += [_wm("ig", IG[1], -1.9, semantic=False)]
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


def test_slot_factor_scales_the_confidence_and_the_fit_rejects_a_near_tie():
    assert slot_factor(99.0, 0.2, 0.25) == 1.0  # no slot
    assert slot_factor(0.0, -99.0, 0.25) == 1.0  # check off
    assert slot_factor(0.2, 0.2, 0.25) == pytest.approx(0.5)
    # calibration half (even indices): 8 right names with a clear margin, one right name at
    # 0.3, one wrong name in a near tie (0.05); held out (odd): another near-tie wrong name
    rows = [_slot("ig", IG[2 * i], 0.9, 1.0) for i in range(8)]
    rows += [_slot("ig", IG[16], 0.9, 0.3), _slot("ig", IG[18], 0.55, 0.05, semantic=False)]
    rows += [_slot("oog", OUT_OF_GRAMMAR[2 * i], 0.0, 99.0, accepted=False) for i in range(10)]
    rows += [_slot("ig", IG[1], 0.6, 0.0, semantic=False)]
    off = slot_margin_figures(rows, -99.0)
    assert off["clean_wrong"] == 2.0 and off["clean_semantic"] == pytest.approx(9 / 11)
    fit = fit_slot_margin(rows, 0.05, 2.0)
    mid = fit["slot_margin_mid"]
    # rejects the near tie (0.55 x factor < 0.3) and keeps the right name at 0.3
    assert 0.55 * slot_factor(0.05, mid, 0.25) < 0.3 <= 0.9 * slot_factor(0.3, mid, 0.25)
    assert fit["calibration_half"]["clean_wrong"] == 0.0
    assert fit["all"]["clean_semantic"] == pytest.approx(9 / 11)
    assert fit["held_out_half"]["clean_wrong"] == 0.0
    # a right name's confidence scaled below the dialog's 0.5 is counted as asked back
    assert slot_margin_figures(rows, 0.3)["clean_asked"] >= 1.0
    # with wrong accepts free, the check is not worth a right line: off
    assert fit_slot_margin(rows, 0.05, 0.0)["slot_margin_mid"] == -99.0
