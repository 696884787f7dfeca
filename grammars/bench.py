"""``tourguide bench`` figures for the grammars (registered in ``sim.bench.STANDALONE``).

All figures are measured by running the code: cold load time, parse time per sentence,
pocketsphinx set-up time with each JSGF (and of a bare decoder, for reference), accuracy on the sentence test files and
coverage on the held-out natural sentences (both read from ``tests/grammars`` when the
repository is checked out; missing files give no figure). Times are medians over repeats.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from . import grammar as grammar_module
from .evaluate import evaluate_cases, read_sentence_file
from .grammar import load_grammar

__all__ = ["grammar_bench"]


def _repo_tests() -> Path | None:
    here = Path(__file__).resolve().parent.parent  # the repository root (holds pyproject.toml)
    tests = here / "tests" / "grammars"
    return tests if (here / "pyproject.toml").exists() and tests.is_dir() else None


def grammar_bench(quick: bool = False) -> dict[str, float]:
    repeats = 3 if quick else 7
    out: dict[str, float] = {}
    loads = []
    for _ in range(repeats):
        grammar_module._load_cached.cache_clear()
        t0 = time.perf_counter()
        tour = load_grammar("tour")
        loads.append(time.perf_counter() - t0)
    out["grammar_load_s"] = statistics.median(loads)
    nav = load_grammar("navigation")

    tests = _repo_tests()
    cases = []
    if tests is not None:
        for path in sorted((tests / "sentences").glob("*.yaml")):
            cases.extend(read_sentence_file(path))
        if cases:
            out["grammar_sentence_accuracy"] = evaluate_cases(cases).accuracy
        heldout = tests / "heldout" / "natural.yaml"
        if heldout.exists():
            report = evaluate_cases(read_sentence_file(heldout))
            out["grammar_heldout_coverage"] = report.accuracy
            out["grammar_heldout_intent_accuracy"] = report.intent_accuracy
    texts = [c.sentence for c in cases] or tour.phrases(200)
    per = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for text in texts:
            tour.parse(text)
            nav.parse(text)
        per.append((time.perf_counter() - t0) / (2 * len(texts)))
    out["grammar_parse_ms"] = 1000 * statistics.median(per)
    out["grammar_parse_max_ms"] = 1000 * _worst(tour, texts)

    try:
        import pocketsphinx
    except ImportError:  # pragma: no cover - speech extra missing
        return out
    bare = []
    for _ in range(repeats if not quick else 2):
        t0 = time.perf_counter()
        pocketsphinx.Decoder(lm=None, loglevel="FATAL")
        bare.append(time.perf_counter() - t0)
    # reference: the decoder without a grammar (shows how loaded the machine is)
    out["grammar_bare_decoder_s"] = statistics.median(bare)
    for mode, g in (("tour", tour), ("navigation", nav)):
        jsgf = g.to_jsgf()
        setups = []
        for i in range(repeats if not quick else 2):
            t0 = time.perf_counter()
            decoder = pocketsphinx.Decoder(lm=None, loglevel="FATAL")
            decoder.add_jsgf_string(f"{mode}{i}", jsgf)
            decoder.activate_search(f"{mode}{i}")
            setups.append(time.perf_counter() - t0)
        out[f"grammar_{mode}_decoder_setup_s"] = statistics.median(setups)
        out[f"grammar_{mode}_jsgf_kchars"] = len(jsgf) / 1000
    return out


def _worst(g, texts: list[str]) -> float:
    """The slowest sentence, each timed as the median of 5 parses (not one preempted run)."""
    worst = 0.0
    for text in texts:
        runs = []
        for _ in range(5):
            t0 = time.perf_counter()
            g.parse(text)
            runs.append(time.perf_counter() - t0)
        worst = max(worst, statistics.median(runs))
    return worst
