"""Acoustic-model adaptation (tourguide adapt): enrollment sentences disjoint from the bench,
the model files bw needs from the wheel's model, and a small MLLR adaptation end to end."""

from __future__ import annotations

import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from tourguide.dialog.speech.adapt import (
    SPHINXTRAIN_DIR,
    enrollment_sentences,
    expand_jsgf,
    read_enrollment_dir,
    read_sendump,
    write_s3_array,
)
from tourguide.dialog.speech.base import SpeechError

needs_tools = pytest.mark.skipif(
    not (SPHINXTRAIN_DIR / "bw").exists()
    or shutil.which("sphinx_fe") is None
    or shutil.which("pocketsphinx_mdef_convert") is None
    or shutil.which("espeak-ng") is None,
    reason="sphinxtrain/sphinxbase-utils/pocketsphinx/espeak-ng not installed "
    "(scripts/install-debian-packages.sh)",
)


def test_expand_jsgf_follows_the_grammar():
    jsgf = "#JSGF V1.0;\ngrammar g;\n<a> = x | y;\npublic <utterance> = [please] <a> (one | two);\n"
    rng = np.random.default_rng(1)
    seen = {expand_jsgf(jsgf, rng) for _ in range(200)}
    want = {f"{p}{a} {b}" for p in ("", "please ") for a in "xy" for b in ("one", "two")}
    assert seen == want


def test_enrollment_sentences_are_grammatical_distinct_and_not_the_bench():
    from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR
    from tourguide.grammars import load_grammar

    sents = enrollment_sentences(90, seed=0)
    assert sents == enrollment_sentences(90, seed=0)  # fixed seed: reproducible
    texts = [t for _m, t in sents]
    assert len(set(texts)) == 90
    bench = {t for _m, t in IN_GRAMMAR} | set(OUT_OF_GRAMMAR)
    assert not set(texts) & bench
    parsers = {m: load_grammar(m) for m in ("tour", "navigation")}
    assert {m for m, _t in sents} == {"tour", "navigation"}
    for mode, text in sents:
        assert parsers[mode].parse(text).intent != "none", text


def test_sendump_expands_to_normalised_mixture_weights(tmp_path):
    import pocketsphinx

    hmm = Path(pocketsphinx.get_model_path()) / "en-us" / "en-us"
    mixw = read_sendump(hmm / "sendump", 5126)
    assert mixw.shape == (5126, 3, 128)
    np.testing.assert_allclose(mixw.sum(axis=2), 1.0, atol=1e-9)
    with pytest.raises(SpeechError, match="senones"):
        read_sendump(hmm / "sendump", 100)
    out = tmp_path / "mixture_weights"
    write_s3_array(out, mixw[:4])
    data = out.read_bytes()
    head, _, body = data.partition(b"endhdr\n")
    assert head.startswith(b"s3\nversion 1.0\n") and len(head + b"endhdr\n") % 4 == 0
    assert struct.unpack_from("<i4I", body) == (0x11223344, 4, 3, 128, 4 * 3 * 128)
    vals = np.frombuffer(body[20:], dtype="<f4").reshape(4, 3, 128)
    np.testing.assert_allclose(vals, mixw[:4], rtol=1e-6)


def test_enrollment_dir_errors(tmp_path):
    with pytest.raises(SpeechError, match="enroll.transcription"):
        read_enrollment_dir(tmp_path)
    (tmp_path / "enroll.transcription").write_text("<s> follow me </s> (u1)\n")
    with pytest.raises(SpeechError, match="u1.wav"):
        read_enrollment_dir(tmp_path)
    (tmp_path / "u1.wav").write_bytes(b"")
    (tmp_path / "enroll.transcription").write_text("<s> Follow  me </s> (u1)\nu1 stop\n")
    es = read_enrollment_dir(tmp_path)
    assert es.ids == ["u1", "u1"] and es.texts == ["follow me", "stop"]


def test_missing_mllr_file_is_a_clear_error(tmp_path):
    pytest.importorskip("pocketsphinx")
    from tourguide.config import default_config
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer

    config = default_config()
    config["speech"]["pocketsphinx_mllr"] = str(tmp_path / "nope")
    with pytest.raises(SpeechError, match="pocketsphinx_mllr.*tourguide adapt"):
        PocketsphinxRecognizer(config)


@needs_tools
def test_adapt_command_writes_an_mllr_transform_the_recognizer_loads(tmp_path, capsys):
    import json

    from tourguide.config import default_config
    from tourguide.dialog.cli import main
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer

    out = tmp_path / "adapt"
    assert main(["adapt", "--synth", "6", "-o", str(out), "--voices", "en-us,en-us+f2"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["utterances"] == 6
    lines = (out / "mllr_matrix").read_text().split()
    # one class, three streams; each: its length 13, a 13x13 matrix, 13 biases and 13
    # variance scales
    assert lines[:3] == ["1", "3", "13"]
    assert len(lines) == 2 + 3 * (1 + 13 * 13 + 13 + 13)
    assert np.all(np.isfinite(np.array(lines[3:], dtype=float)))
    config = default_config()
    config["speech"]["pocketsphinx_mllr"] = report["mllr"]
    rec = PocketsphinxRecognizer(config)
    assert rec._model["mllr"] == report["mllr"]


def test_shipped_transform_resolves_from_any_directory(tmp_path, monkeypatch):
    from tourguide.dialog.speech.asr import resolve_model_path

    setting = "dialog/speech/adaptation/espeak6.mllr"
    monkeypatch.chdir(tmp_path)  # not the repository: resolved against the package
    path = Path(resolve_model_path(setting))
    assert path.is_absolute() and path.is_file()
    assert resolve_model_path("") == ""


@pytest.mark.slow
@needs_tools
def test_shipped_transform_is_reproducible(tmp_path):
    """The shipped transform is what `tourguide adapt --synth 120 -o DIR` writes (espeak-ng,
    bw and mllr_solve are deterministic)."""
    from tourguide.dialog.cli import main
    from tourguide.dialog.speech.asr import resolve_model_path

    assert main(["adapt", "--synth", "120", "-o", str(tmp_path / "a")]) == 0
    shipped = Path(resolve_model_path("dialog/speech/adaptation/espeak6.mllr"))
    assert (tmp_path / "a" / "mllr_matrix").read_text() == shipped.read_text()


def test_noisy_utterances_use_the_noisy_regime_thresholds(synth):
    pytest.importorskip("pocketsphinx")
    from tourguide.config import default_config
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer, margin_midpoint
    from tourguide.dialog.speech.audio import add_noise, pad_with_noise, to_int16
    from tourguide.dialog.speech.speech_grammar import compact_grammar_provider

    config = default_config()
    sc = config["speech"]
    sc.update(streaming=False, denoise_below_db=0.0, noisy_below_db=16.5)
    rec = PocketsphinxRecognizer(config)
    rec.set_grammar("tour", compact_grammar_provider("tour", (), ()))
    rng = np.random.default_rng(3)
    x = synth("this is the dining room")
    for noisy, audio in ((False, x), (True, add_noise(x, 10.0, rng))):
        r = rec.recognize(to_int16(pad_with_noise(audio, rng, 0.3, 0.3)))
        f = r.features
        assert r.raw == "this is the dining room"
        assert (f["utt_snr_db"] < sc["noisy_below_db"]) == noisy, f["utt_snr_db"]
        prefix = "noisy_" if noisy else ""
        want = margin_midpoint(
            f["word_s"],
            sc[f"{prefix}margin_mid"],
            sc[f"{prefix}margin_mid_per_s"],
            sc[f"{prefix}margin_mid_short_per_s"],
        )
        assert f["margin_mid"] == pytest.approx(want)


def test_multi_snr_enrollment_cycles_the_snrs(tmp_path):
    """--snr 5,20 with white noise: the noisy utterances alternate between the two SNRs (the
    5 dB one is far noisier relative to its speech than the 20 dB one)."""
    from tourguide.dialog.speech.adapt import synthesize_enrollment
    from tourguide.dialog.speech.audio import read_wav

    pytest.importorskip("pocketsphinx")
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng not installed")
    es = synthesize_enrollment(tmp_path, 4, voices=("en-us+f1",), noise="white", snr_db=(5.0, 20.0))
    # the first 0.6 s are padding: faint noise only (std 30); the noise added over the speech
    # sets the level of the quietest 10 ms frames inside the speech part
    floors = []
    for uid in es.ids:
        x = read_wav(tmp_path / f"{uid}.wav").astype(float)
        body = x[int(0.6 * 16000) : -int(1.2 * 16000)]
        frames = body[: len(body) // 160 * 160].reshape(-1, 160)
        floors.append(np.percentile(frames.std(axis=1), 5))
    assert floors[0] > 3 * floors[1] and floors[2] > 3 * floors[3]
    with pytest.raises(SpeechError, match="at least one SNR"):
        synthesize_enrollment(tmp_path / "x", 1, voices=("en-us",), noise="white", snr_db=())


def test_generated_model_names_are_checked():
    from tourguide.config import default_config
    from tourguide.dialog.speech.adapt import ENROLL_VOICES, RECIPES, resolve_generated
    from tourguide.dialog.speech.corpus import VOICES

    assert resolve_generated("/some/model") == "/some/model"
    assert resolve_generated("") == ""
    with pytest.raises(SpeechError, match="no generated model 'nope'.*espeak-map"):
        resolve_generated("generated:nope")
    # the generated models never enroll a voice the bench or the simulated guide speaks with
    sim_voices = set(default_config()["speech"]["sim_voices"])
    assert not set(ENROLL_VOICES) & (set(VOICES) | sim_voices)
    for recipe in RECIPES.values():
        assert not set(recipe.voices) & (set(VOICES) | sim_voices)


@needs_tools
def test_generated_model_is_built_once_and_rebuilt_when_its_recipe_changes(tmp_path, monkeypatch):
    from tourguide.dialog.speech import adapt

    monkeypatch.setitem(
        adapt.RECIPES, "tiny", adapt.ModelRecipe("tiny", 4, ("en-us+f1", "en-us+m2"))
    )
    hmm = adapt.build_generated_model("tiny", root=tmp_path)
    assert hmm == tmp_path / "tiny" / "hmm"
    for name in ("means", "variances", "mixture_weights", "mdef", "feat.params", "noisedict"):
        assert (hmm / name).is_file(), name
    stamp = tmp_path / "tiny" / "recipe.txt"
    assert stamp.read_text().strip() == adapt.RECIPES["tiny"].key()
    means = (hmm / "means").read_bytes()
    mtime = (hmm / "means").stat().st_mtime_ns
    assert adapt.build_generated_model("tiny", root=tmp_path) == hmm  # up to date: kept
    assert (hmm / "means").stat().st_mtime_ns == mtime
    monkeypatch.setitem(
        adapt.RECIPES, "tiny", adapt.ModelRecipe("tiny", 4, ("en-us+f3", "en-us+m2"))
    )
    adapt.build_generated_model("tiny", root=tmp_path)  # another recipe: rebuilt
    assert stamp.read_text().strip() == adapt.RECIPES["tiny"].key()
    assert (hmm / "means").read_bytes() != means
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tiny-")]  # no leftovers


@pytest.mark.slow
@needs_tools
def test_default_generated_model_is_reproducible(tmp_path):
    """The default acoustic model (speech.pocketsphinx_hmm = "generated:...") built twice from
    the repository's files is the same bit for bit (espeak-ng, sphinx_fe, bw and map_adapt are
    deterministic), and equals the one the recognizer loads."""
    from tourguide.config import default_config
    from tourguide.dialog.speech import adapt

    setting = default_config()["speech"]["pocketsphinx_hmm"]
    assert setting.startswith(adapt.GENERATED_PREFIX)
    name = setting[len(adapt.GENERATED_PREFIX) :]
    a = adapt.build_generated_model(name, root=tmp_path / "a")
    b = adapt.build_generated_model(name, root=tmp_path / "b")
    installed = Path(adapt.resolve_generated(setting))
    for f in ("means", "variances", "mixture_weights", "transition_matrices"):
        assert (a / f).read_bytes() == (b / f).read_bytes() == (installed / f).read_bytes(), f


def test_babble_enrollment_cycles_its_babbles(tmp_path):
    """``babble_tracks = 2``: the babble utterances alternate between two different babbles;
    the first is the one babble of ``babble_tracks = 1`` (so one track is the old recipe, and
    its key, unchanged, does not rebuild the default model)."""
    from tourguide.dialog.speech.adapt import RECIPES, ModelRecipe, synthesize_enrollment
    from tourguide.dialog.speech.audio import read_wav

    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng not installed")
    one = synthesize_enrollment(tmp_path / "one", 2, voices=("en-us+f1",), noise="babble")
    two = synthesize_enrollment(
        tmp_path / "two", 2, voices=("en-us+f1",), noise="babble", babble_tracks=2
    )
    wav = [[read_wav(es.directory / f"{u}.wav") for u in es.ids] for es in (one, two)]
    assert np.array_equal(wav[0][0], wav[1][0])  # track 0 = the single babble
    # the second utterance: the same speech, another babble under it
    assert len(wav[0][1]) == len(wav[1][1]) and not np.array_equal(wav[0][1], wav[1][1])
    base = ModelRecipe("x", 4, ("en-us+f1",), "mixed")
    assert "babble" not in base.key()
    assert "babble_tracks=8" in ModelRecipe("x", 4, ("en-us+f1",), "mixed", babble_tracks=8).key()
    assert "babble" not in RECIPES["espeak-map-mixed"].key()
    with pytest.raises(SpeechError, match="babble_tracks"):
        synthesize_enrollment(tmp_path / "z", 1, voices=("en-us",), noise="babble", babble_tracks=0)
