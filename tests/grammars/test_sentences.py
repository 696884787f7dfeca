"""One test per sentence file in sentences/: every sentence parses to its intent and slots."""

from __future__ import annotations

from pathlib import Path

import pytest

from tourguide.grammars.evaluate import evaluate_file, read_sentence_file

SENTENCE_DIR = Path(__file__).parent / "sentences"
FILES = sorted(SENTENCE_DIR.glob("*.yaml"))


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_sentence_file(path: Path) -> None:
    report = evaluate_file(path)
    assert report.total > 0
    lines = [
        f"{f['where']} [{f['mode']}] {f['sentence']!r}: expected {f['expected']}, got {f['got']}"
        for f in report.failures
    ]
    assert not lines, "\n".join(lines)


def test_enough_sentences_and_negatives() -> None:
    cases = [c for p in FILES for c in read_sentence_file(p)]
    unique = {c.sentence.lower() for c in cases}
    assert len(unique) >= 150
    negatives = {c.sentence for c in cases if c.intent == "none"}
    assert len(negatives) >= 20
    intents = {c.intent for c in cases}
    assert intents >= {
        "init_tracking", "query_tracking", "follow", "stop", "end_tour", "stop_listening",
        "resume_listening", "tag_place", "tag_object", "describe", "answer", "goto", "where",
        "none",
    }  # fmt: skip
