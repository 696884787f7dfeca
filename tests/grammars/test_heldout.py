"""Coverage on held-out natural sentences (not written from the templates).

natural.yaml (v2) is the blind estimate (82.8% when first measured); natural_v1.yaml was
blind once (70.3%) and then used to generalize the grammar, so it is a regression set now.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tourguide.grammars.evaluate import evaluate_file

HELDOUT = Path(__file__).parent / "heldout"


@pytest.mark.parametrize(("name", "floor"), [("natural.yaml", 0.75), ("natural_v1.yaml", 0.9)])
def test_heldout_coverage(name: str, floor: float) -> None:
    report = evaluate_file(HELDOUT / name)
    assert report.total >= 50
    # The figure is reported by `tourguide parse --eval` and `tourguide bench`; this only
    # guards against regressions.
    assert report.accuracy >= floor, report.summary()
    # Out-of-domain sentences must not become commands.
    wrong_commands = [f for f in report.failures if f["expected"]["intent"] == "none"]
    assert not wrong_commands, wrong_commands
