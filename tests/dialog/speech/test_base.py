"""Text sources, speakers and the factories of tourguide.dialog.speech.base."""

from __future__ import annotations

import io
import time

import pytest

from tourguide.dialog.speech.base import (
    NoAudioDeviceError,
    ScriptedTextSource,
    SilentSpeaker,
    SpeechError,
    TextSpeaker,
    TypedLineSource,
    make_source,
    make_speaker,
    speech_duration,
)


def test_scripted_source_releases_lines_at_their_time():
    src = ScriptedTextSource([(2.0, "follow me"), (0.5, "I am in front of you"), (2.0, "stop")])
    assert src.poll(0.4) == []
    first = src.poll(0.5)
    assert [u.text for u in first] == ["I am in front of you"]
    assert first[0].intent == "" and first[0].start_time == 0.5 and first[0].source == "text"
    assert not src.exhausted
    assert [u.text for u in src.poll(10.0)] == ["follow me", "stop"]  # equal times keep order
    assert src.exhausted and src.poll(11.0) == []


def test_scripted_source_pause_does_not_drop_text():
    src = ScriptedTextSource([(1.0, "yes")])
    src.pause(5.0)
    assert [u.text for u in src.poll(1.0)] == ["yes"]


def test_script_file_errors_name_file_and_line(tmp_path):
    p = tmp_path / "s.txt"
    p.write_text("# comment\n0.5 follow me\n\nsoon stop\n")
    with pytest.raises(SpeechError, match=r"s\.txt:4: expected 'TIME TEXT'"):
        ScriptedTextSource.from_file(str(p))
    p.write_text("1.0 follow me\n2.5   stop following me\n")
    src = ScriptedTextSource.from_file(str(p))
    assert src.pending == [(1.0, "follow me"), (2.5, "stop following me")]
    with pytest.raises(SpeechError, match="cannot read script"):
        ScriptedTextSource.from_file(str(tmp_path / "missing.txt"))


def test_bad_scripted_lines_are_rejected():
    with pytest.raises(SpeechError, match="scripted line 1"):
        ScriptedTextSource([(0.0, "ok"), ("x", "bad")])


def test_typed_line_source_never_blocks_and_ends():
    src = TypedLineSource(io.StringIO("follow me\n\n  stop  \n"))
    deadline = time.monotonic() + 2.0
    got = []
    while not src.exhausted and time.monotonic() < deadline:
        got += src.poll(3.0)
        time.sleep(0.01)
    assert [u.text for u in got] == ["follow me", "stop"]
    assert all(u.start_time == 3.0 and u.intent == "" for u in got)
    src.close()


def test_set_mode_validates_and_labels_are_normalized():
    src = ScriptedTextSource([])
    with pytest.raises(SpeechError, match="unknown dialog mode"):
        src.set_mode("dance")
    src.set_labels([" Kitchen", "kitchen", "Stata Lobby"], ["Piano"])
    assert src.places == ("kitchen", "stata lobby") and src.objects == ("piano",)


def test_speakers_return_end_times():
    out = io.StringIO()
    end = TextSpeaker(out, words_per_minute=120).say("I see you.", 2.0)
    assert out.getvalue() == "robot: I see you.\n"
    assert end == pytest.approx(2.0 + 0.2 + 60 * 3 / 120)
    silent = SilentSpeaker()
    assert silent.say("Okay.", 1.0) == pytest.approx(1.0 + speech_duration("Okay."))
    assert silent.said == [(1.0, "Okay.")]
    assert speech_duration("") == 0.0


def test_factories_reject_unknown_specs():
    with pytest.raises(SpeechError, match="unknown speech source 'banana'"):
        make_source("banana", None)
    with pytest.raises(SpeechError, match="needs the simulated guide"):
        make_source("sim", None)
    inner = ScriptedTextSource([])
    assert make_source("sim", None, inner=inner) is inner
    with pytest.raises(SpeechError, match="unknown speaker"):
        make_speaker("loud", None)
    assert isinstance(make_speaker("silent", None), SilentSpeaker)


def test_tts_speaker_without_device_says_what_to_do():
    sd = pytest.importorskip("sounddevice")
    try:
        sd.query_devices(kind="output")
        pytest.skip("this machine has an audio output device")
    except Exception:
        pass
    with pytest.raises(NoAudioDeviceError, match="--speaker text"):
        make_speaker("tts", None)


def test_mic_without_device_says_what_to_do():
    sd = pytest.importorskip("sounddevice")
    try:
        sd.query_devices(kind="input")
        pytest.skip("this machine has an audio input device")
    except Exception:
        pass
    with pytest.raises(NoAudioDeviceError, match="--mic text"):
        make_source("mic", None)
