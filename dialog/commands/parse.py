"""``tourguide parse``: parse text with the grammars, one JSON object per input.

Texts come from the command line, or one per line from stdin when none are given. Other
views of the same grammar: ``--jsgf`` (the pocketsphinx grammar), ``--phrases N`` (the vosk
phrase list), ``--words`` / ``--oov`` (vocabulary and the words missing from pocketsphinx's
dictionary), ``--eval FILE`` (accuracy on a sentence test file, see docs/grammar.md).
"""

from __future__ import annotations

import argparse
import json
import sys

from ...grammars import MODES, load_grammar, out_of_dictionary
from ...grammars.evaluate import evaluate_file


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("texts", nargs="*", metavar="TEXT", help="sentences (default: stdin)")
    parser.add_argument(
        "--mode", choices=MODES, default="tour", help="grammar to use (default: tour)"
    )
    parser.add_argument(
        "--place", action="append", default=[], metavar="LABEL", help="extra place label"
    )
    parser.add_argument(
        "--object", action="append", default=[], metavar="LABEL", help="extra object label"
    )
    parser.add_argument(
        "--vocab-dir", metavar="DIR", help="folder with places.txt/objects.txt/fillers.txt"
    )
    parser.add_argument("--template", action="store_true", help="also print the template")
    out = parser.add_mutually_exclusive_group()
    out.add_argument("--jsgf", action="store_true", help="print the JSGF grammar and exit")
    out.add_argument(
        "--phrases", type=int, metavar="N", help="print up to N vosk phrases (0: default size)"
    )
    out.add_argument("--words", action="store_true", help="print the recognizer vocabulary")
    out.add_argument(
        "--oov", action="store_true", help="print words missing from pocketsphinx's dictionary"
    )
    out.add_argument(
        "--eval",
        metavar="FILE",
        help="score a sentence test file (YAML); prints a JSON summary, exit 1 below --min",
    )
    parser.add_argument(
        "--min", type=float, default=0.0, help="with --eval: minimum accuracy (0..1)"
    )


def run(args: argparse.Namespace) -> int:
    keyword = args.config.get("dialog", {}).get("keyword")
    grammar = load_grammar(
        args.mode,
        places=args.place,
        objects=args.object,
        vocab_dir=args.vocab_dir,
        keyword=keyword,
    )
    if args.jsgf:
        sys.stdout.write(grammar.to_jsgf())
        return 0
    if args.phrases is not None:
        for phrase in grammar.phrases(args.phrases or None):
            print(phrase)
        return 0
    if args.words:
        for word in sorted(grammar.words()):
            print(word)
        return 0
    if args.oov:
        for word in out_of_dictionary(grammar.words()):
            print(word)
        return 0
    if args.eval:
        report = evaluate_file(args.eval, keyword=keyword, vocab_dir=args.vocab_dir)
        print(json.dumps(report.summary(), indent=2))
        for miss in report.failures:
            print(json.dumps(miss), file=sys.stderr)
        return 0 if report.accuracy >= args.min else 1
    texts = args.texts if args.texts else (line.rstrip("\n") for line in sys.stdin)
    for text in texts:
        if not text.strip():
            continue
        result = grammar.parse(text)
        obj = result.to_dict()
        if args.template:
            obj["template"] = result.template
        print(json.dumps(obj, ensure_ascii=False))
        sys.stdout.flush()
    return 0
