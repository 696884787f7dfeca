"""Speech benchmarks for ``tourguide bench`` (registered in ``sim/bench.py`` STANDALONE).

Every in-grammar sentence of :mod:`tourguide.dialog.speech.corpus` is synthesized with
espeak-ng (voices and rates cycled), padded with faint noise, and passed through the whole
audio path (SAD + pocketsphinx + NLU, :class:`AudioPipelineSource`) clean, with white noise at
10 dB SNR and with babble (six other talkers) at 10 dB SNR. Reported:

- ``asr_sentence_acc``: exact word-string accuracy per condition, and the semantic accuracy
  (intent and slots equal to those of the reference text);
- ``asr_false_accept``: the fraction of out-of-grammar sentences (in both modes) that reach the
  dialog as some intent, clean and in white noise;
- ``asr_latency``: end of speech → intent (s; the SAD's offset hangover plus the decode time,
  measured on this machine) at the 50th/95th percentile and maximum, the same with the
  decode's CPU time instead of its wall time (``latency_cpu_*``: what an idle core takes; the
  shared machine inflates wall time) plus the stream's real-time backlog at the end
  (``backlog_s``: work done while the speech went on that would not yet have been finished,
  had the audio arrived in real time), and the recognizer's real-time factor (decode time /
  audio duration; ``rtf_cpu_p95`` for the streamed decoders' load while the guide speaks).

``quick`` uses a third of the sentences. Results are cached per process so the three
registered entries share one run.
"""

from __future__ import annotations

import functools
import statistics
from typing import Any

import numpy as np

__all__ = ["run_asr_bench", "sentence_accuracy", "false_accept", "latency"]

RATES = (150, 170, 140, 180)
#: the recognizer's per-word confidence features kept in every trial record.
WORD_FEATURES = (
    "span_margin",
    "word_margin_content_min",
    "word_margin_first",
    "word_margin_content_mean",
    "slot_margin",
    "slot_factor",
)

#: ``[speech]`` overrides of the registered bench entries (``main --vocabulary`` sets them).
_OVERRIDES: tuple[tuple[str, Any], ...] = ()
#: where the noise of the noisy conditions goes (``main --noise-span``; see run_asr_bench).
_NOISE_SPAN = "speech"


def _pctl(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


@functools.lru_cache(maxsize=2)
def run_asr_bench(
    quick: bool = False,
    seed: int = 0,
    speech_overrides: tuple[tuple[str, Any], ...] = (),
    noise_span: str = "speech",
) -> dict[str, Any]:
    """Run the corpus through the audio pipeline; return per-trial records and summaries.
    ``speech_overrides`` are (key, value) pairs replacing ``[speech]`` settings.
    ``noise_span``: the 10 dB noise covers the synthesized speech only ("speech", the
    benchmark's figures since the first pass: the noise starts and stops with the talker) or
    the whole recording ("recording": a noisy room, noise before and after the speech)."""
    if noise_span not in ("speech", "recording"):
        raise ValueError(f"noise_span: expected 'speech' or 'recording', got {noise_span!r}")
    from ...config import default_config
    from ...grammars import load_grammar
    from .asr import PocketsphinxRecognizer
    from .audio import SAMPLE_RATE, ArrayFrames, EspeakSynth, add_noise, babble_noise, to_int16
    from .corpus import IN_GRAMMAR, OUT_OF_GRAMMAR, VOICES
    from .pipeline import AudioPipelineSource

    config = default_config()
    config["speech"].update(dict(speech_overrides))
    if config["speech"].get("vocabulary") == "corpus":
        # A building whose rooms and objects are the ones the corpus names (the setting a
        # care home would configure), instead of every name of the word lists.
        places, objects = corpus_vocabulary()
        config["speech"].update(
            vocabulary="listed", vocabulary_places=places, vocabulary_objects=objects
        )
    rng = np.random.default_rng(seed)
    ig = list(IN_GRAMMAR[::3] if quick else IN_GRAMMAR)
    oog = list(OUT_OF_GRAMMAR[::3] if quick else OUT_OF_GRAMMAR)
    synths: dict[tuple[str, int], EspeakSynth] = {}

    def synth(text: str, k: int) -> np.ndarray:
        voice, rate = VOICES[k % len(VOICES)], RATES[(k // len(VOICES)) % len(RATES)]
        s = synths.setdefault((voice, rate), EspeakSynth(voice, rate))
        return s.synthesize(text)

    babble = babble_noise([synth(s, 7 * k + 3) for k, s in enumerate(OUT_OF_GRAMMAR[:6])])
    recognizer = PocketsphinxRecognizer(config)
    sources = {
        mode: AudioPipelineSource(
            ArrayFrames(np.zeros(0)), config, name="bench", recognizer=recognizer
        )
        for mode in ("tour", "navigation")
    }
    # Navigation happens after a tour: the map knows the places the corpus asks for.
    nav_parser = load_grammar("navigation")
    learned = sorted(
        {nav_parser.parse(t).slots.get("label", "") for m, t in IN_GRAMMAR if m == "navigation"}
        - {""}
    )
    sources["navigation"].set_labels(learned, [])
    for mode, src in sources.items():
        src.set_mode(mode)
    parsers = {m: load_grammar(m) for m in ("tour", "navigation")}

    def noisy(x: np.ndarray, cond: str) -> np.ndarray:
        if cond == "white10":
            return add_noise(x, 10.0, rng, "white")
        if cond == "babble10":
            return add_noise(x, 10.0, rng, "babble", babble)
        return x

    def trial(mode: str, text: str, k: int, cond: str) -> dict[str, Any]:
        x = synth(text, k)
        if noise_span == "speech":
            x = noisy(x, cond)
        lead, tail = 0.6, 1.2
        y = np.concatenate(
            [np.zeros(int(lead * SAMPLE_RATE)), x, np.zeros(int(tail * SAMPLE_RATE))]
        )
        if noise_span == "recording":
            # a noisy room: the noise is there before and after the speech too (the same SNR:
            # add_noise measures the signal over the speech's samples only)
            y = noisy(y, cond)
        y = y + rng.normal(0.0, 30.0, len(y))
        src = sources[mode]
        n_log = len(src.log)
        heard = src.process_recording(to_int16(y))
        recs = src.log[n_log:]
        true_end = lead + len(x) / SAMPLE_RATE
        ref = parsers[mode].parse(text)
        u = heard[0] if heard else None
        latency = latency_cpu = end_wait = None
        main = None
        if recs:
            r = recs[-1] if u is None else next(r for r in recs if r.utterance is u)
            main = r
            # End of speech -> the chunk that closed the utterance has arrived (the SAD's
            # hangover, rounded up to a 30 ms chunk) -> the rest of the decode and the parse.
            latency = max(0.0, r.arrival_time - true_end) + r.tail_s
            # The same with the CPU time of that rest: what an idle core would take, plus
            # how far the streamed decoding would have lagged behind real-time audio then.
            latency_cpu = (
                max(0.0, r.arrival_time - true_end)
                + r.features.get("backlog_s", 0.0)
                + r.tail_cpu_s
            )
            end_wait = max(0.0, r.arrival_time - true_end)
        return {
            "mode": mode,
            "cond": cond,
            "ref": text,
            "hyp": u.text if u else "",
            "intent": u.intent if u else "",
            "exact": bool(u) and u.text == text,
            "semantic": bool(u) and u.intent == ref.intent and dict(u.slots) == dict(ref.slots),
            "accepted": u is not None,
            "segments": len(recs),
            "latency": latency,
            "latency_cpu": latency_cpu,
            "end_wait_s": end_wait,
            "decode_s": sum(r.decode_s for r in recs),
            "tail_s": sum(r.tail_s for r in recs),
            "tail_cpu_s": sum(r.tail_cpu_s for r in recs),
            "decode_cpu_s": sum(r.features.get("decode_cpu_s", 0.0) for r in recs),
            "audio_s": sum(r.audio_s for r in recs),
            "rejected": ";".join(r.rejected for r in recs if r.rejected),
            "raw": ";".join(r.raw for r in recs),
            "margin": max((r.features.get("margin", -99.0) for r in recs), default=-99.0),
            "nbest_posterior": max(
                (r.features.get("nbest_posterior", 0.0) for r in recs), default=0.0
            ),
            "confidence": u.confidence if u else 0.0,
            **{
                k: max((r.features.get(k, -1.0) for r in recs), default=-1.0)
                for k in ("word_s", "filler_s", "outside_s", "frames", "utt_snr_db")
            },
            # rescues (1 = some segment had one) and the stream's real-time lag at the end
            **{
                k: max((r.features.get(k, 0.0) for r in recs), default=0.0)
                for k in ("rescue_tried", "rescued", "rescue_wide", "rescue_streamed", "backlog_s")
            },
            # Per-word margins of the segment that gave the utterance (else the last one;
            # 99 = not measured: no hypothesis, or no word long enough).
            **{
                k: (main.features.get(k, 99.0) if main is not None else 99.0) for k in WORD_FEATURES
            },
        }

    trials = []
    for cond in ("clean", "white10", "babble10"):
        for k, (mode, text) in enumerate(ig):
            trials.append({"kind": "ig", **trial(mode, text, k, cond)})
    for cond in ("clean", "white10"):
        for k, text in enumerate(oog):
            for j, mode in enumerate(("tour", "navigation")):
                trials.append({"kind": "oog", **trial(mode, text, k + j, cond)})
    summary: dict[str, float] = {}
    for cond in ("clean", "white10", "babble10"):
        t = [r for r in trials if r["kind"] == "ig" and r["cond"] == cond]
        summary[f"{cond}_exact"] = sum(r["exact"] for r in t) / len(t)
        summary[f"{cond}_semantic"] = sum(r["semantic"] for r in t) / len(t)
    for cond in ("clean", "white10"):
        t = [r for r in trials if r["kind"] == "oog" and r["cond"] == cond]
        summary[f"oog_{cond}"] = sum(r["accepted"] for r in t) / len(t)
    lat = [r["latency"] for r in trials if r["kind"] == "ig" and r["latency"] is not None]
    backlog = [r["backlog_s"] for r in trials if r["kind"] == "ig" and r["segments"]]
    rtf = [r["decode_s"] / r["audio_s"] for r in trials if r["audio_s"] > 0]
    rtf_cpu = [r["decode_cpu_s"] / r["audio_s"] for r in trials if r["audio_s"] > 0]
    tail_cpu = [r["tail_cpu_s"] for r in trials if r["kind"] == "ig" and r["segments"]]
    end_wait = [
        r["end_wait_s"] for r in trials if r["kind"] == "ig" and r["end_wait_s"] is not None
    ]
    for cond in sorted({r["cond"] for r in trials if r["kind"] == "ig"}):
        lc = [
            r["latency_cpu"]
            for r in trials
            if r["kind"] == "ig" and r["cond"] == cond and r["latency_cpu"] is not None
        ]
        summary[f"latency_cpu_p95_{cond}"] = _pctl(lc, 95)
    lat_cpu = [
        r["latency_cpu"] for r in trials if r["kind"] == "ig" and r["latency_cpu"] is not None
    ]
    summary.update(
        latency_cpu_p50=_pctl(lat_cpu, 50),
        latency_cpu_p95=_pctl(lat_cpu, 95),
        latency_p50=_pctl(lat, 50),
        latency_p95=_pctl(lat, 95),
        latency_max=max(lat) if lat else float("nan"),
        rtf_median=statistics.median(rtf) if rtf else float("nan"),
        rtf_cpu_median=statistics.median(rtf_cpu) if rtf_cpu else float("nan"),
        rtf_cpu_p95=_pctl(rtf_cpu, 95),
        tail_cpu_p50=_pctl(tail_cpu, 50),
        tail_cpu_p95=_pctl(tail_cpu, 95),
        # the part of the latency that is the SAD's wait for the end (hangover + chunking)
        end_wait_p50=_pctl(end_wait, 50),
        end_wait_p95=_pctl(end_wait, 95),
        backlog_p95=_pctl(backlog, 95),
        latency_cpu_max=max(lat_cpu) if lat_cpu else float("nan"),
        n_in_grammar=float(len(ig)),
        n_out_of_grammar=float(len(oog) * 2),
        n_voices=float(len(VOICES)),
        n_place_names=float(len(recognizer_places(sources["tour"]))),
    )
    return {"trials": trials, "summary": summary}


def recognizer_places(source: Any) -> list[str]:
    """The place names a source's compact grammar listens for (the bench's vocabulary)."""
    return list(getattr(source._grammar, "places", []))


def corpus_vocabulary() -> tuple[list[str], list[str]]:
    """The place and object labels the in-grammar corpus uses (parsed, in order)."""
    from ...grammars import load_grammar
    from .corpus import IN_GRAMMAR

    parsers = {m: load_grammar(m) for m in ("tour", "navigation")}
    places: dict[str, None] = {}
    objects: dict[str, None] = {}
    for mode, text in IN_GRAMMAR:
        p = parsers[mode].parse(text)
        label = p.slots.get("label", "")
        if label:
            (objects if p.intent == "tag_object" else places)[label] = None
        if p.slots.get("landmark") not in (None, "", "robot", "guide"):
            places[p.slots["landmark"]] = None
    return list(places), list(objects)


def sentence_accuracy(quick: bool) -> dict[str, float]:
    """``asr_sentence_acc``: exact and semantic sentence accuracy per condition."""
    s = run_asr_bench(quick, 0, _OVERRIDES, _NOISE_SPAN)["summary"]
    keys = [f"{c}_{m}" for c in ("clean", "white10", "babble10") for m in ("exact", "semantic")]
    return {k: round(s[k], 4) for k in keys} | {
        "n_sentences": s["n_in_grammar"],
        "n_place_names": s["n_place_names"],
        "n_voices": s["n_voices"],
    }


def false_accept(quick: bool) -> dict[str, float]:
    """``asr_false_accept``: out-of-grammar sentences accepted as an intent."""
    s = run_asr_bench(quick, 0, _OVERRIDES, _NOISE_SPAN)["summary"]
    return {
        "clean": round(s["oog_clean"], 4),
        "white10": round(s["oog_white10"], 4),
        "n_trials": s["n_out_of_grammar"],
    }


def latency(quick: bool) -> dict[str, float]:
    """``asr_latency``: end of speech → intent (s) and the recognizer's real-time factor."""
    s = run_asr_bench(quick, 0, _OVERRIDES, _NOISE_SPAN)["summary"]
    keys = ("latency_p50", "latency_p95", "latency_max", "latency_cpu_p50", "latency_cpu_p95")
    extra = ("tail_cpu_p50", "tail_cpu_p95", "end_wait_p50", "end_wait_p95", "backlog_p95")
    extra += ("latency_cpu_max",)
    extra += tuple(sorted(k for k in s if k.startswith("latency_cpu_p95_")))
    extra += ("rtf_median", "rtf_cpu_median", "rtf_cpu_p95")
    return {k: round(s[k], 4) for k in (*keys, *extra)}


def parse_sets(parser: Any, items: list[str]) -> tuple[tuple[str, Any], ...]:
    """``--set KEY=VALUE`` items as ``[speech]`` overrides (VALUE read as TOML, else as a
    bare string); an unknown KEY is a usage error naming it."""
    import tomllib

    from ...config import default_config

    known = default_config()["speech"]
    out: list[tuple[str, Any]] = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in known:
            parser.error(f"--set {item!r}: expected KEY=VALUE with KEY a [speech] setting")
        try:
            parsed = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            parsed = value
        out.append((key, parsed))
    return tuple(out)


def main(argv: list[str] | None = None) -> int:
    """``python -m tourguide.dialog.speech.bench [--quick] [--json FILE]``: the speech figures
    alone (the same functions ``tourguide bench`` calls)."""
    import argparse
    import json

    parser = argparse.ArgumentParser(prog="python -m tourguide.dialog.speech.bench")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--json", metavar="FILE", help="also write summary and trials as JSON")
    parser.add_argument(
        "--vocabulary",
        choices=("all", "corpus"),
        default="all",
        help="place/object names listened for: every name of the word lists (default) or "
        "only those the corpus uses (a building's configured rooms)",
    )
    parser.add_argument(
        "--streaming",
        choices=("on", "off", "config"),
        default="config",
        help="decode each utterance while it is spoken (on) or after its end (off); "
        "default: speech.streaming",
    )
    parser.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        help="override a [speech] setting for this run (TOML value, e.g. ps_topn=4, "
        "reject_below=0.0); repeatable",
    )
    parser.add_argument(
        "--noise-span",
        choices=("speech", "recording"),
        default="speech",
        help="the 10 dB noise covers the speech only (default, the figures since the first "
        "pass) or the whole recording (a noisy room)",
    )
    args = parser.parse_args(argv)
    global _OVERRIDES, _NOISE_SPAN
    _OVERRIDES += parse_sets(parser, args.set)
    _NOISE_SPAN = args.noise_span
    if args.vocabulary == "corpus":
        _OVERRIDES += (("vocabulary", "corpus"),)
    if args.streaming != "config":
        _OVERRIDES += (("streaming", args.streaming == "on"),)
    out = {
        "asr_sentence_acc": sentence_accuracy(args.quick),
        "asr_false_accept": false_accept(args.quick),
        "asr_latency": latency(args.quick),
    }
    print(json.dumps(out, indent=2))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {**out, "trials": run_asr_bench(args.quick, 0, _OVERRIDES, _NOISE_SPAN)["trials"]},
                fh,
                indent=1,
            )
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
