"""``tourguide listen``: print each recognized utterance with its intent, slots, confidence
and times (one JSON object per line with ``--json``).

Audio inputs (``mic``, ``wav:FILE``) go through SAD + ASR + NLU; text inputs (``text`` typed,
``script:FILE``) are parsed with the grammar of ``--mode``. A WAV file is processed as fast as
possible on a virtual clock unless ``--realtime``; the microphone runs until Ctrl-C or
``--duration``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time as _time
from dataclasses import replace

from ...robot.clock import VirtualClock, WallClock
from ...robot.messages import Utterance
from ..speech.base import SOURCE_SPECS, SpeechError, make_source


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--mic",
        default="mic",
        metavar="SPEC",
        help=f"input: {', '.join(s for s in SOURCE_SPECS if not s.startswith('sim'))} "
        "(default: mic)",
    )
    parser.add_argument(
        "--mode", choices=["tour", "navigation"], default="tour", help="grammar (default: tour)"
    )
    parser.add_argument(
        "--labels",
        default="",
        metavar="A,B",
        help="extra place labels for the grammar (comma-separated; dynamic vocabulary)",
    )
    parser.add_argument("--json", action="store_true", help="one JSON object per utterance")
    parser.add_argument(
        "--rejected", action="store_true", help="also report detected speech that was rejected"
    )
    parser.add_argument("--realtime", action="store_true", help="play a WAV file at its real speed")
    parser.add_argument(
        "--duration", type=float, default=None, metavar="S", help="stop after S seconds"
    )


def _as_dict(u: Utterance, latency: float | None = None) -> dict:
    d = {
        "text": u.text,
        "intent": u.intent,
        "slots": dict(u.slots),
        "confidence": round(float(u.confidence), 3),
        "source": u.source,
        "start_time": round(u.start_time, 3),
        "end_time": round(u.end_time, 3),
        "alternatives": [
            {"text": a.text, "intent": a.intent, "confidence": round(a.confidence, 3)}
            for a in u.alternatives
        ],
    }
    if latency is not None:
        d["latency_s"] = round(latency, 3)
    return d


def _print(u: Utterance, as_json: bool, latency: float | None = None) -> None:
    if as_json:
        print(json.dumps(_as_dict(u, latency)), flush=True)
        return
    slots = " ".join(f"{k}={v}" for k, v in sorted(u.slots.items()))
    print(
        f"[{u.start_time:7.2f}-{u.end_time:7.2f}] {u.intent:<15} conf={u.confidence:.2f} "
        f"{slots:<32} | {u.text}",
        flush=True,
    )


def run(args: argparse.Namespace) -> int:
    config = args.config
    spec = args.mic.strip()
    if spec.startswith("sim"):
        raise SpeechError("listen has no simulated guide: use `tourguide tour --mic sim-audio`")
    is_wav = spec.startswith("wav:")
    virtual = is_wav and not args.realtime
    clock = VirtualClock() if virtual else WallClock()
    source = make_source(spec, config, clock=clock)
    labels = [s.strip() for s in args.labels.split(",") if s.strip()]
    source.set_labels(labels, [])
    source.set_mode(args.mode)
    from ...grammars import load_grammar

    grammar = load_grammar(args.mode, places=labels) if labels else load_grammar(args.mode)
    reported = 0
    step = 0.1
    try:
        while True:
            now = clock.now()
            for u in source.poll(now):
                if not u.intent:  # text: parse like the Session does
                    p = grammar.parse(u.text)
                    u = replace(u, intent=p.intent, slots=dict(p.slots))
                _print(u, args.json)
            log = getattr(source, "log", [])
            if args.rejected:
                for rec in log[reported:]:
                    if rec.utterance is None:
                        msg = {
                            "rejected": rec.rejected,
                            "raw": rec.raw,
                            "start_time": round(rec.start_time, 3),
                            "end_time": round(rec.end_time, 3),
                        }
                        print(json.dumps(msg) if args.json else f"  (rejected: {msg})", flush=True)
            reported = len(log)
            if source.exhausted:
                break
            if args.duration is not None and now >= args.duration:
                break
            if virtual:
                clock.advance(step)
            else:
                _time.sleep(0.03)
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    finally:
        source.close()
    return 0
