"""``tourguide listen`` and ``tourguide tour`` end to end (in-process CLI)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from tourguide.dialog.cli import main


def test_listen_script_prints_parsed_json(tmp_path, capsys):
    p = tmp_path / "lines.txt"
    p.write_text("0.5 we are now in the kitchen\n1.0 follow me\n")
    assert main(["listen", "--mic", f"script:{p}", "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["intent"] for r in rows] == ["tag_place", "follow"]
    assert rows[0]["slots"]["label"] == "kitchen" and rows[0]["start_time"] == 0.5


def test_listen_bad_inputs_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.wav"
    bad.write_bytes(b"not audio")
    assert main(["listen", "--mic", f"wav:{bad}"]) == 2
    assert "bad.wav: not a readable PCM WAV" in capsys.readouterr().err
    assert main(["listen", "--mic", "sim"]) == 2
    assert "tour --mic sim-audio" in capsys.readouterr().err
    assert main(["listen", "--mic", "banana"]) == 2


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="needs espeak-ng")
def test_listen_wav_file(tmp_path, capsys, synth, recording):
    pytest.importorskip("pocketsphinx")
    from tourguide.dialog.speech.audio import resample, write_wav

    rng = np.random.default_rng(3)
    y, spans = recording(
        [synth("follow me", "en-us", 160), synth("we are in the lounge", "en-us+f2", 160)], rng
    )
    # Written at 22.05 kHz: listen must convert it.
    path = tmp_path / "guide.wav"
    write_wav(path, resample(y, 16000, 22050), rate=22050)
    assert main(["listen", "--mic", f"wav:{path}", "--json"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["intent"] for r in rows] == ["follow", "tag_place"]
    assert rows[1]["slots"]["label"] == "lounge"
    assert rows[0]["start_time"] == pytest.approx(spans[0][0], abs=0.15)
    assert 0.0 < rows[0]["confidence"] <= 1.0


def test_tour_rejects_sim_input_without_sim_body(capsys):
    assert main(["tour", "--mic", "sim-audio", "--body", "text"]) == 2
    assert "needs the simulated guide" in capsys.readouterr().err
