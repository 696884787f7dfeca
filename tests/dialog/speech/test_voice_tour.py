"""The simulated tour with every guide line spoken by espeak-ng and recognized from audio."""

from __future__ import annotations

import shutil
from types import SimpleNamespace

import pytest

pytest.importorskip("pocketsphinx")
pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="needs espeak-ng")


def _run(max_time: float, mic: str = "sim-audio"):
    from tourguide.config import default_config
    from tourguide.dialog.commands.tour import _sim_session
    from tourguide.dialog.speech.base import SilentSpeaker

    config = default_config()
    args = SimpleNamespace(tour="care_home", seed=None, mic=mic, max_time=max_time, realtime=False)
    session, guide, limit = _sim_session(args, config, SilentSpeaker())
    try:
        while session.step():
            done = guide.done_since()
            if session.now >= limit or (done is not None and session.now >= done + 10.0):
                break
    finally:
        session.close()
    return session, guide


def test_voice_tour_start_ci():
    """The first 32 s: tracking, following, and the first place tagged by voice — asked
    back when the confidence is middling ("Did you say ...?") and confirmed by the guide's
    spoken "yes", which comes after the chair stops speaking (half duplex)."""
    session, guide = _run(max_time=32.0)
    log = session.source.log
    heard = [r.utterance.intent for r in log if r.utterance is not None]
    assert heard[:2] == ["init_tracking", "follow"], [(r.raw, r.rejected) for r in log]
    said = [line.text for line in session.transcript if line.who == "robot"]
    assert any("following" in s.lower() for s in said), said
    # The utterance's start (where a tag would go) is the start of the guide's speech.
    first = next(r for r in log if r.utterance is not None)
    assert first.start_time == pytest.approx(guide.said[0].start, abs=0.2)
    # The recognizer listens for the simulated building's own names (speech.vocabulary auto).
    places = session.source._grammar.places
    assert "elevator lobby" in places and "mailroom" not in places
    labels = [t.label for t in session.dialog.tags]
    assert labels == ["elevator lobby"], ([(r.raw, r.rejected) for r in log], said)


@pytest.mark.slow
@pytest.mark.xfail(
    reason="fifth pass, 400 s each: one run recorded 8 of the text tour's 10 labels by voice "
    "(desk and piano rejected as low confidence) plus 'television room', named by the guide "
    "after the text tour's last tag; a rerun 10 min later, with other stages' working-tree "
    "changes in between, 4 of 8: the whole tour is not yet reliable (docs/speech.md)",
    strict=False,
)
def test_full_voice_tour_matches_the_text_tour():
    """400 s of the care-home tour by voice against the same tour as text: most of the text
    tour's labels are recorded, and nothing the guide did not name (the two runs drift apart
    in time, so a voice tag may be one the text tour had not reached by 400 s: fifth pass,
    "television room" at 388.7 s)."""
    from tourguide.grammars import load_grammar

    text_session, _ = _run(max_time=400.0, mic="sim")
    voice_session, guide = _run(max_time=400.0)
    text_tags = sorted(t.label for t in text_session.dialog.tags)
    voice_tags = sorted(t.label for t in voice_session.dialog.tags)
    assert text_tags, "the text tour recorded no tags"
    common = set(text_tags) & set(voice_tags)
    assert len(common) >= 0.8 * len(set(text_tags)), (text_tags, voice_tags)
    parser = load_grammar("tour")
    named = set()
    for line in guide.said:
        parse = parser.parse(line.intended.lower())
        if parse is not None and parse.intent in ("tag_place", "tag_object"):
            named.add(parse.slots.get("label"))
    assert set(voice_tags) <= named, (voice_tags, sorted(named))  # no invented places
