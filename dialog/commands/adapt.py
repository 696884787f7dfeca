"""``tourguide adapt``: adapt the pocketsphinx acoustic model to enrollment speech (MLLR
transform or MAP-adapted model; :mod:`tourguide.dialog.speech.adapt`).

Enrollment is a directory of WAV files with ``enroll.transcription`` (``--wav-dir``: a
speaker's own recordings) or synthesized with espeak-ng (``--synth N``: N sentences drawn
from the recognition grammars with a fixed seed, none of them a benchmark sentence). The
command prints where the adaptation is and the setting that uses it.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..speech.adapt import (
    adapt_model,
    build_generated_model,
    read_enrollment_dir,
    synthesize_enrollment,
)
from ..speech.base import SpeechError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    src = parser.add_mutually_exclusive_group(required=True)
    src.add_argument(
        "--wav-dir",
        metavar="DIR",
        help="enrollment recordings: ID.wav files and enroll.transcription "
        "(lines '<s> words </s> (ID)')",
    )
    src.add_argument(
        "--synth",
        type=int,
        metavar="N",
        help="synthesize N enrollment utterances with espeak-ng (the bench's voices)",
    )
    src.add_argument(
        "--generated",
        metavar="NAME",
        help="(re)build a named generated model (speech.pocketsphinx_hmm = 'generated:NAME', "
        "e.g. the default espeak-map) in the package's dialog/speech/adaptation/generated/",
    )
    parser.add_argument("-o", "--out", metavar="DIR", help="output directory")
    parser.add_argument(
        "--method",
        choices=("mllr", "map", "both"),
        default="mllr",
        help="mllr: one transform of the means (OUT/mllr_matrix, speech.pocketsphinx_mllr); "
        "map: an adapted model (OUT/hmm, speech.pocketsphinx_hmm); default mllr",
    )
    parser.add_argument("--seed", type=int, default=0, help="sentence/noise seed (--synth)")
    parser.add_argument(
        "--noise",
        choices=("clean", "white", "babble", "mixed"),
        default="clean",
        help="synthesized enrollment's noise at --snr (mixed: the three in turn)",
    )
    parser.add_argument(
        "--snr",
        default="10",
        metavar="DB[,DB...]",
        help="noise SNR (dB); several, comma-separated, are cycled over the noisy utterances",
    )
    parser.add_argument(
        "--voices", default="", metavar="A,B", help="espeak-ng voices (default: the bench's six)"
    )
    parser.add_argument(
        "--work-dir", default=None, metavar="DIR", help="keep features and bw counts here"
    )


def run(args: argparse.Namespace) -> int:
    if args.generated:
        hmm = build_generated_model(args.generated, force=True)
        print(
            json.dumps(
                {
                    "hmm": str(hmm),
                    "use": f"--set speech.pocketsphinx_hmm=generated:{args.generated}",
                }
            )
        )
        return 0
    if not args.out:
        raise SpeechError("adapt: -o/--out DIR is required with --wav-dir or --synth")
    out = Path(args.out)
    if args.wav_dir:
        enrollment = read_enrollment_dir(args.wav_dir)
    else:
        if args.synth < 1:
            raise SpeechError("--synth N: N must be at least 1")
        voices = tuple(v.strip() for v in args.voices.split(",") if v.strip()) or None
        try:
            snrs = tuple(float(v) for v in str(args.snr).split(",") if v.strip())
        except ValueError:
            raise SpeechError(
                f"--snr {args.snr!r}: expected dB values like 10 or 5,10,15"
            ) from None
        enrollment = synthesize_enrollment(
            out / "enrollment", args.synth, args.seed, voices, noise=args.noise, snr_db=snrs
        )
    result = adapt_model(enrollment, out, args.method, work_dir=args.work_dir)
    settings = []
    if result.mllr:
        settings.append(f"speech.pocketsphinx_mllr={result.mllr}")
    if result.hmm:
        settings.append(f"speech.pocketsphinx_hmm={result.hmm}")
    print(
        json.dumps(
            {
                "utterances": result.n_utterances,
                "mllr": str(result.mllr) if result.mllr else None,
                "hmm": str(result.hmm) if result.hmm else None,
                "log": str(out / "adapt.log"),
                "use": [f"--set {s}" for s in settings],
            },
            indent=2,
        )
    )
    return 0
