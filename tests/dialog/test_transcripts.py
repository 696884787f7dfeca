"""One generated test per transcript file in tests/transcripts/ (format: docs/formats.md)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tourguide.dialog.transcript import TranscriptError, load_transcript, run_transcript

TRANSCRIPTS = sorted((Path(__file__).parents[1] / "transcripts").glob("*.yaml"))


def test_there_are_enough_transcripts():
    assert len(TRANSCRIPTS) >= 12


@pytest.mark.parametrize("path", TRANSCRIPTS, ids=[p.stem for p in TRANSCRIPTS])
def test_transcript(path: Path, tmp_path: Path):
    _, results = run_transcript(path, tmp_path / "map")
    failures = [f"{path.name}:{r.line} ({r.directive}): {f}" for r in results for f in r.failures]
    assert not failures, "\n".join(failures)


def test_transcripts_cover_every_intent():
    import yaml

    from tourguide.grammars import load_grammar

    seen = set()
    for path in TRANSCRIPTS:
        t = load_transcript(path)
        grammar = load_grammar(t.mode)
        for turn in t.turns:
            text = turn.get("guide") or (turn.get("utterance") or {}).get("text")
            if text:
                intent = grammar.parse(text).intent
                if intent == "none" and t.mode == "tour":
                    intent = load_grammar("navigation").parse(text).intent
                seen.add(intent)
        assert yaml  # the files are YAML
    expected = {
        "init_tracking",
        "query_tracking",
        "follow",
        "stop",
        "end_tour",
        "stop_listening",
        "resume_listening",
        "tag_place",
        "tag_object",
        "describe",
        "answer",
        "goto",
        "where",
        "none",
    }
    assert expected <= seen, f"intents no transcript uses: {sorted(expected - seen)}"


def test_a_failing_expectation_is_reported(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("turns:\n  - guide: follow me\n    robot: I am following you happily.\n")
    _, results = run_transcript(bad, tmp_path / "map")
    assert results[0].failures and "expected" in results[0].failures[0]


@pytest.mark.parametrize(
    "text, message",
    [
        ("turns: []\n", "bad.yaml:1: 'turns' must be a non-empty list"),
        ("turns:\n  - guide: hi\n    robt: x\n", "bad.yaml:2: unknown key(s) robt"),
        ("turns:\n  - guide: hi\n    wait: 2\n", "bad.yaml:2: a turn has one directive"),
        ("turns:\n  - pose: [1, 2]\n", "bad.yaml:2: 'pose' must be [x, y, theta]"),
        ("turns:\n  - guide: [\n", "bad.yaml:3: not valid YAML"),
        ("config: {dialog: {keywrd: x}}\nturns:\n  - wait: 1\n", "unknown key 'dialog.keywrd'"),
    ],
)
def test_malformed_transcripts_name_file_and_line(tmp_path: Path, text: str, message: str):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(TranscriptError) as info:
        load_transcript(bad)
    assert message in str(info.value)
