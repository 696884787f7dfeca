"""CLEAR-MOT scorer on constructed sequences with hand-counted errors."""

from __future__ import annotations

import math

import pytest

from tourguide.plugins.tracking.clearmot import ClearMot, score_sequence


def test_perfect_tracking():
    frames = [({1: (0.0, float(k))}, {7: (0.1, float(k))}) for k in range(10)]
    r = score_sequence(frames)
    assert r.mota == 1.0
    assert r.motp == pytest.approx(0.1)
    assert (r.misses, r.false_positives, r.id_switches) == (0, 0, 0)


def test_hand_counted_case():
    frames = [
        ({1: (0, 0), 2: (5, 0)}, {10: (0.1, 0), 20: (5.2, 0)}),  # 2 matches
        ({1: (0, 1), 2: (5, 1)}, {10: (0.1, 1), 30: (5.0, 1.3)}),  # 2 is now 30: switch
        ({1: (0, 2), 2: (5, 2)}, {10: (0.1, 2)}),  # 2 missed
        ({1: (0, 3), 2: (5, 3)}, {10: (2.0, 3), 30: (5, 3)}),  # 10 beyond the gate: miss + FP
        ({1: (0, 4)}, {10: (0, 4), 99: (9, 9)}),  # FP far away
    ]
    r = score_sequence(frames)
    assert r.objects == 9
    assert r.misses == 2
    assert r.false_positives == 2
    assert r.id_switches == 1
    assert r.mota == pytest.approx(1 - 5 / 9)
    dists = [0.1, 0.2, 0.1, 0.3, 0.1, 0.0, 0.0]
    assert r.motp == pytest.approx(sum(dists) / 7)


def test_last_match_is_kept_while_within_gate():
    # gt 1 was matched to hyp 10; hyp 20 comes closer but 10 is still within 0.75 m: keep 10
    s = ClearMot()
    s.add({1: (0, 0)}, {10: (0.0, 0.0)})
    m = s.add({1: (0, 0)}, {10: (0.7, 0.0), 20: (0.05, 0.0)})
    assert m == {1: 10}
    r = s.result()
    assert r.id_switches == 0 and r.false_positives == 1
    # once 10 leaves the gate, the Hungarian step takes 20: one identity switch
    m = s.add({1: (0, 0)}, {10: (0.8, 0.0), 20: (0.05, 0.0)})
    assert m == {1: 20}
    assert s.result().id_switches == 1


def test_hungarian_beats_greedy():
    # greedy nearest-first would pair (1, a) and leave 2 unmatched; Hungarian matches both
    gt = {1: (0.0, 0.0), 2: (1.0, 0.0)}
    hyp = {"a": (0.5, 0.0), "b": (-0.6, 0.0)}
    r = score_sequence([(gt, hyp)])
    assert r.matches == 2 and r.mota == 1.0
    assert r.motp == pytest.approx((0.6 + 0.5) / 2)


def test_empty_ground_truth():
    r = score_sequence([({}, {1: (0, 0)})])
    assert math.isnan(r.mota) and r.false_positives == 1
