"""Coverage on held-out natural sentences (not written from the templates)."""

from __future__ import annotations

from pathlib import Path

from tourguide.grammars.evaluate import evaluate_file

HELDOUT = Path(__file__).parent / "heldout" / "natural.yaml"


def test_heldout_coverage_is_measured_and_reasonable() -> None:
    report = evaluate_file(HELDOUT)
    assert report.total >= 50
    # The figure is reported by `tourguide parse --eval`; this only guards against regressions.
    assert report.accuracy >= 0.65, report.summary()
    # Out-of-domain sentences of the held-out set must not become commands.
    wrong_commands = [f for f in report.failures if f["expected"]["intent"] == "none"]
    assert not wrong_commands, wrong_commands
