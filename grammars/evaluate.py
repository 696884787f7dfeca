"""Sentence test files: expected intents and slots, and scoring a grammar against them.

Format (YAML, in the style of Home Assistant's intents tests)::

    mode: tour                 # tour | navigation | both (default: tour)
    tests:
      - sentences:
          - "we are now in the kitchen"
          - "we're in the kitchen"
        intent: tag_place
        slots: {view: both, pos: at, label: kitchen}   # exactly these slots ({} if absent)
        mode: navigation       # optional, overrides the file's mode for this group

A sentence is correct when the intent and the whole slot dict are equal to the expectation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .grammar import MODES, load_grammar
from .source import GrammarError, load_yaml_with_lines

__all__ = ["SentenceCase", "read_sentence_file", "evaluate_file", "evaluate_cases", "Report"]


@dataclass
class SentenceCase:
    sentence: str
    intent: str
    slots: dict[str, str]
    modes: tuple[str, ...]
    where: str


@dataclass
class Report:
    total: int = 0
    correct: int = 0
    intent_correct: int = 0
    failures: list[dict[str, Any]] = field(default_factory=list)

    @property
    def accuracy(self) -> float:
        return self.correct / self.total if self.total else 0.0

    @property
    def intent_accuracy(self) -> float:
        return self.intent_correct / self.total if self.total else 0.0

    def summary(self) -> dict[str, float]:
        return {
            "sentences": self.total,
            "correct": self.correct,
            "accuracy": round(self.accuracy, 4),
            "intent_accuracy": round(self.intent_accuracy, 4),
        }


def _modes(value: Any, where: str) -> tuple[str, ...]:
    if value == "both":
        return MODES
    if value in MODES:
        return (value,)
    raise GrammarError(f"{where}: mode must be one of {', '.join(MODES)} or both, got {value!r}")


def read_sentence_file(path: str | Path) -> list[SentenceCase]:
    """Read one sentence test file; GrammarError names the file and line of any mistake."""
    path = Path(path)
    data = load_yaml_with_lines(path)
    if not isinstance(data, dict) or "tests" not in data:
        raise GrammarError(f"{path}:1: expected a mapping with 'tests' (and optional 'mode')")
    unknown = set(data) - {"mode", "tests", "description"}
    if unknown:
        raise GrammarError(f"{path}:1: unknown keys {', '.join(sorted(map(str, unknown)))}")
    file_modes = _modes(data.get("mode", "tour"), f"{path}:1")
    tests = data["tests"]
    if not isinstance(tests, list):
        raise GrammarError(f"{path}:{getattr(tests, 'line', 1)}: 'tests' must be a list")
    cases: list[SentenceCase] = []
    for group in tests:
        gw = f"{path}:{getattr(group, 'line', 0)}"
        if not isinstance(group, dict):
            raise GrammarError(f"{gw}: each test is a mapping with sentences, intent, slots")
        bad = set(group) - {"sentences", "intent", "slots", "mode"}
        if bad or "sentences" not in group or "intent" not in group:
            raise GrammarError(
                f"{gw}: a test needs 'sentences' and 'intent' (optional 'slots', 'mode')"
                + (f"; unknown: {', '.join(sorted(map(str, bad)))}" if bad else "")
            )
        intent = group["intent"]
        if not isinstance(intent, str):
            raise GrammarError(f"{gw}: 'intent' must be a string")
        slots = group.get("slots") or {}
        if not isinstance(slots, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in slots.items()
        ):
            raise GrammarError(f"{gw}: 'slots' must map names to strings (quote yes/no)")
        modes = _modes(group["mode"], gw) if "mode" in group else file_modes
        sentences = group["sentences"]
        if isinstance(sentences, str):
            sentences = [sentences]
        if not isinstance(sentences, list) or not sentences:
            raise GrammarError(f"{gw}: 'sentences' must be a non-empty list of strings")
        for s in sentences:
            if not isinstance(s, str):
                raise GrammarError(f"{path}:{getattr(s, 'line', 0)}: sentence must be a string")
            cases.append(
                SentenceCase(
                    str(s), str(intent), dict(slots), modes, f"{path}:{getattr(s, 'line', 0)}"
                )
            )
    return cases


def evaluate_cases(
    cases: list[SentenceCase], *, keyword: str | None = None, vocab_dir: str | Path | None = None
) -> Report:
    report = Report()
    grammars = {m: load_grammar(m, keyword=keyword, vocab_dir=vocab_dir) for m in MODES}
    for case in cases:
        for mode in case.modes:
            got = grammars[mode].parse(case.sentence)
            report.total += 1
            ok_intent = got.intent == case.intent
            report.intent_correct += ok_intent
            if ok_intent and got.slots == case.slots:
                report.correct += 1
            else:
                report.failures.append(
                    {
                        "where": case.where,
                        "mode": mode,
                        "sentence": case.sentence,
                        "expected": {"intent": case.intent, "slots": case.slots},
                        "got": {"intent": got.intent, "slots": got.slots},
                    }
                )
    return report


def evaluate_file(
    path: str | Path, *, keyword: str | None = None, vocab_dir: str | Path | None = None
) -> Report:
    """Score the grammars on one sentence test file."""
    return evaluate_cases(read_sentence_file(path), keyword=keyword, vocab_dir=vocab_dir)
