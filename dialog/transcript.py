"""Scripted dialog transcripts: YAML files of guide lines and expected replies (docs/formats.md).

A transcript is a mapping with ``turns`` (required, a list) and optionally ``name``,
``description``, ``config`` (overrides merged over the defaults, as a TOML file would be) and
``mode`` ("tour" or "navigation"). Each turn has exactly one *directive*:

  guide: TEXT               the guide says TEXT (typed: confidence 1)
  utterance: {text, confidence, alternatives: [TEXT...]}   a recognizer's result
  guide_at: [x, y] | null   put the (text-body) guide at x, y (m, robot frame) or remove them
  pose: [x, y, theta]       set the text body's pose (m, m, rad; odometry/map frame)
  wait: SECONDS             let loop time pass
  regions: [{label, box: [x0, y0, x1, y1], type, objects: [..], floor}]  load semantic maps
  finish_tour: true         as if the tour ended and was confirmed

and any of these *expectations*, checked against what happened during the turn:

  robot: TEXT | [TEXT...]   the chair's lines, exactly and in order ([] = it says nothing)
  robot_re: REGEX | [REGEX...]   the same, each a regular expression (re.fullmatch)
  state: NAME               the dialog state after the turn
  mode: NAME                the dialog mode after the turn
  action: TEXT              some dialog action during the turn contains TEXT
  event: KIND               an event of that kind happened during the turn
  tags: [{label, kind, perspective, position}]   the tags recorded so far (given keys only)
  moving: true|false        whether the last command moves the chair

A turn lasts ``seconds`` (default 0.5 s of loop time, or the ``wait``). Runs are
deterministic: the text body, virtual time and the session's seeded generator.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..config import ConfigError, default_config, merge_config
from ..robot.body import TextBody
from ..robot.mapio import OccupancyGrid
from ..robot.messages import Pose2D, Tag, Utterance
from ..robot.semantic_map import Region, SemanticMap
from .session import Session
from .text_stages import text_config, text_stage_plugins

__all__ = ["TranscriptError", "Transcript", "TurnResult", "load_transcript", "run_transcript"]

DIRECTIVES = ("guide", "utterance", "guide_at", "pose", "wait", "regions", "finish_tour")
EXPECTATIONS = ("robot", "robot_re", "state", "mode", "action", "event", "tags", "moving")
OTHER_KEYS = ("seconds", "note")


class TranscriptError(ValueError):
    """A malformed transcript file; the message names the file, line and what was expected."""


class _LineLoader(yaml.SafeLoader):
    """A YAML loader that remembers the line (1-based) each mapping starts on, and reads
    ``yes``/``no``/``on``/``off`` as words (a guide saying "yes"), only true/false as booleans."""


_LineLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_LineLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict:
    mapping = loader.construct_mapping(node, deep=True)
    mapping["__line__"] = node.start_mark.line + 1
    return mapping


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _strip_lines(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _strip_lines(v) for k, v in value.items() if k != "__line__"}
    if isinstance(value, list):
        return [_strip_lines(v) for v in value]
    return value


@dataclass
class Transcript:
    path: Path
    name: str
    turns: list[dict[str, Any]]
    config: dict[str, Any]
    mode: str = "tour"
    description: str = ""


@dataclass
class TurnResult:
    line: int
    directive: str
    robot: list[str]
    failures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures


def _as_list(value: Any) -> list:
    return value if isinstance(value, list) else [value]


def load_transcript(path: str | Path) -> Transcript:
    """Read and validate a transcript file (see the module docstring for the format)."""
    path = Path(path)
    try:
        raw = yaml.load(path.read_text(encoding="utf-8"), Loader=_LineLoader)
    except OSError as exc:
        raise TranscriptError(f"{path}: cannot read: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        raise TranscriptError(
            f"{path}{where}: not valid YAML: {getattr(exc, 'problem', exc)}"
        ) from exc
    if not isinstance(raw, dict):
        raise TranscriptError(f"{path}:1: expected a mapping with a 'turns' list")
    unknown = set(raw) - {"turns", "name", "description", "config", "mode", "__line__"}
    if unknown:
        raise TranscriptError(f"{path}:1: unknown top-level key(s): {', '.join(sorted(unknown))}")
    turns = raw.get("turns")
    if not isinstance(turns, list) or not turns:
        raise TranscriptError(f"{path}:{raw.get('__line__', 1)}: 'turns' must be a non-empty list")
    config = default_config()
    if raw.get("config") is not None:
        if not isinstance(raw["config"], dict):
            raise TranscriptError(f"{path}: 'config' must be a mapping")
        try:
            merge_config(config, _strip_lines(raw["config"]), f"{path}: config")
        except ConfigError as exc:
            raise TranscriptError(str(exc)) from exc
    mode = raw.get("mode", "tour")
    if mode not in ("tour", "navigation"):
        raise TranscriptError(f"{path}: 'mode' must be tour or navigation, got {mode!r}")
    for i, turn in enumerate(turns, 1):
        if not isinstance(turn, dict):
            raise TranscriptError(
                f"{path}: turn {i}: expected a mapping, got {type(turn).__name__}"
            )
        line = turn.get("__line__", "?")
        keys = set(turn) - {"__line__"}
        directives = [k for k in keys if k in DIRECTIVES]
        bad = keys - set(DIRECTIVES) - set(EXPECTATIONS) - set(OTHER_KEYS)
        if bad:
            raise TranscriptError(
                f"{path}:{line}: unknown key(s) {', '.join(sorted(bad))}; expected one of "
                f"{', '.join(DIRECTIVES)} and any of {', '.join(EXPECTATIONS)}"
            )
        if len(directives) > 1:
            raise TranscriptError(
                f"{path}:{line}: a turn has one directive, got {', '.join(sorted(directives))}"
            )
        _validate_turn(path, line, turn)
    return Transcript(
        path,
        str(raw.get("name", path.stem)),
        turns,
        config,
        mode,
        str(raw.get("description", "")),
    )


def _validate_turn(path: Path, line: Any, turn: dict) -> None:
    def fail(msg: str):
        raise TranscriptError(f"{path}:{line}: {msg}")

    if "guide" in turn and not isinstance(turn["guide"], str):
        fail("'guide' must be the text the guide says")
    if "utterance" in turn:
        u = turn["utterance"]
        if not isinstance(u, dict) or not isinstance(u.get("text"), str):
            fail(
                "'utterance' must be a mapping with 'text' (and optional confidence, alternatives)"
            )
    if "guide_at" in turn and turn["guide_at"] is not None:
        g = turn["guide_at"]
        if not (
            isinstance(g, list) and len(g) == 2 and all(isinstance(v, (int, float)) for v in g)
        ):
            fail("'guide_at' must be [x, y] in metres or null")
    if "pose" in turn:
        p = turn["pose"]
        if not (
            isinstance(p, list) and len(p) == 3 and all(isinstance(v, (int, float)) for v in p)
        ):
            fail("'pose' must be [x, y, theta] (m, m, rad)")
    if "wait" in turn and not isinstance(turn["wait"], (int, float)):
        fail("'wait' must be a number of seconds")
    if "regions" in turn:
        regions = turn["regions"]
        if not isinstance(regions, list) or not regions:
            fail("'regions' must be a non-empty list of {label, box: [x0, y0, x1, y1]}")
        for r in regions:
            box = r.get("box") if isinstance(r, dict) else None
            if not (isinstance(box, list) and len(box) == 4):
                fail(f"region {r!r}: 'box' must be [x0, y0, x1, y1]")
    if "tags" in turn and not isinstance(turn["tags"], list):
        fail("'tags' must be a list of {label, kind, ...}")
    if "moving" in turn and not isinstance(turn["moving"], bool):
        fail("'moving' must be true or false")


def semantic_map_from_boxes(regions: list[dict[str, Any]], resolution: float = 0.1) -> SemanticMap:
    """A SemanticMap of axis-aligned boxes (m, map frame), for transcripts and tests."""
    x0 = min(r["box"][0] for r in regions) - 1.0
    y0 = min(r["box"][1] for r in regions) - 1.0
    x1 = max(r["box"][2] for r in regions) + 1.0
    y1 = max(r["box"][3] for r in regions) + 1.0
    w, h = int(np.ceil((x1 - x0) / resolution)), int(np.ceil((y1 - y0) / resolution))
    grid = OccupancyGrid(np.ones((h, w)), resolution, Pose2D(x0, y0, 0.0))
    labels = np.zeros((h, w), dtype=np.int32)
    out = []
    for i, r in enumerate(regions, 1):
        bx0, by0, bx1, by1 = r["box"]
        c0, c1 = int((bx0 - x0) / resolution), int((bx1 - x0) / resolution)
        r0, r1 = int((by0 - y0) / resolution), int((by1 - y0) / resolution)
        grid.data[r0:r1, c0:c1] = 0.0
        labels[r0:r1, c0:c1] = i
        centre = ((bx0 + bx1) / 2, (by0 + by1) / 2)
        objects = [Tag(o, kind="object", pose=Pose2D(*centre)) for o in r.get("objects", [])]
        out.append(
            Region(
                i,
                str(r.get("label", "")),
                str(r.get("type", "room")),
                centre,
                (bx1 - bx0) * (by1 - by0),
                [],
                objects,
                [],
                centre,
            )
        )
    return SemanticMap(grid, labels, out, floor=str(regions[0].get("floor", "1")))


def _matches(expected: str, actual: str, regex: bool) -> bool:
    return bool(re.fullmatch(expected, actual)) if regex else expected == actual


class TranscriptRunner:
    """Runs one transcript on a fresh text-body session."""

    def __init__(self, transcript: Transcript, bundle_dir: Path) -> None:
        self.t = transcript
        config = text_config(transcript.config)
        config["dialog"]["bundle_dir"] = str(bundle_dir)
        config["dialog"]["start_mode"] = transcript.mode
        self.body = TextBody()
        self.guide, plugins = text_stage_plugins(self.body)
        self.session = Session(config, self.body, extra_plugins=plugins)

    def run(self) -> list[TurnResult]:
        return [self._turn(turn) for turn in self.t.turns]

    def _turn(self, turn: dict[str, Any]) -> TurnResult:
        s = self.session
        line = turn.get("__line__", 0)
        directive = next((k for k in DIRECTIVES if k in turn), "")
        n_lines, n_actions, n_events = len(s.transcript), len(s.dialog.actions), len(s.events)
        seconds = float(turn.get("seconds", 0.5))
        if directive == "guide":
            s.hear(turn["guide"])
        elif directive == "utterance":
            u = turn["utterance"]
            alts = tuple(s.parse(Utterance(a, intent="")) for a in u.get("alternatives", []))
            best = s.parse(Utterance(u["text"], intent=""))
            s.hear(
                Utterance(
                    best.text,
                    best.intent,
                    best.slots,
                    float(u.get("confidence", 1.0)),
                    "asr",
                    s.now,
                    s.now,
                    alts,
                )
            )
        elif directive == "guide_at":
            g = turn["guide_at"]
            self.guide.set_guide(None if g is None else (float(g[0]), float(g[1])))
        elif directive == "pose":
            self.body.set_pose(Pose2D(*map(float, turn["pose"])))
        elif directive == "wait":
            seconds = float(turn["wait"])
        elif directive == "regions":
            regions = _strip_lines(turn["regions"])
            floors = sorted({str(r.get("floor", "1")) for r in regions})
            s.dialog.semantic_maps = [
                semantic_map_from_boxes([r for r in regions if str(r.get("floor", "1")) == f])
                for f in floors
            ]
        elif directive == "finish_tour":
            s.dialog.finish_tour()
        s.advance(seconds)
        said = s.robot_lines(n_lines)
        result = TurnResult(line, directive, said)
        self._check(turn, result, s.dialog.actions[n_actions:], s.events[n_events:])
        return result

    def _check(self, turn, result: TurnResult, actions, events) -> None:
        s = self.session
        for key, regex in (("robot", False), ("robot_re", True)):
            if key not in turn:
                continue
            expected = [str(e) for e in _as_list(turn[key])]
            got = result.robot
            if len(expected) != len(got) or not all(
                _matches(e, a, regex) for e, a in zip(expected, got, strict=True)
            ):
                result.failures.append(f"{key}: expected {expected}, the chair said {got}")
        if "state" in turn and s.dialog.state != turn["state"]:
            result.failures.append(f"state: expected {turn['state']!r}, got {s.dialog.state!r}")
        if "mode" in turn and s.dialog.mode != turn["mode"]:
            result.failures.append(f"mode: expected {turn['mode']!r}, got {s.dialog.mode!r}")
        if "action" in turn and not any(str(turn["action"]) in a for _, a in actions):
            result.failures.append(
                f"action: expected one containing {turn['action']!r}, got {[a for _, a in actions]}"
            )
        if "event" in turn and not any(e.kind.value == turn["event"] for e in events):
            result.failures.append(
                f"event: expected {turn['event']!r}, got {[e.kind.value for e in events]}"
            )
        if "tags" in turn:
            want = _strip_lines(turn["tags"])
            have = s.dialog.tags
            if len(want) != len(have):
                result.failures.append(f"tags: expected {len(want)}, got {[t.label for t in have]}")
            else:
                for w, h in zip(want, have, strict=True):
                    for k, v in w.items():
                        if getattr(h, k, None) != v:
                            result.failures.append(
                                f"tags: {h.label}: {k} expected {v!r}, got {getattr(h, k, None)!r}"
                            )
        if "moving" in turn:
            moving = not s.last_command.is_stop
            if moving != turn["moving"]:
                result.failures.append(
                    f"moving: expected {turn['moving']}, last command {s.last_command}"
                )


def run_transcript(path: str | Path, bundle_dir: str | Path) -> tuple[Transcript, list[TurnResult]]:
    """Load and run one transcript; tour records and maps go to ``bundle_dir``."""
    transcript = load_transcript(path)
    runner = TranscriptRunner(transcript, Path(bundle_dir))
    try:
        return transcript, runner.run()
    finally:
        runner.session.close()
