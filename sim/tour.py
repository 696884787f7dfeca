"""Tour scripts: the YAML format of a simulated narrated tour (docs/formats.md, "Tours").

::

    name: care_home_tour
    world: care_home              # built-in world name, or a world.yaml path relative to this file
    seed: 7                       # default seed of the run (the CLI's --seed overrides it)
    max_time: 1500                # s of simulated time before the run is stopped
    robot: {start: [x, y, theta]} # optional; default the world's start
    guide:                        # optional; any GuideSettings field, plus:
      start: [x, y, theta]        #   where the guide starts (default 3 m ahead, 1 m left)
      wrong_answer_rate: 0.0      #   fraction of yes/no answers flipped
      recognition: {substitution: 0.0, deletion: 0.0}
    route:                        # the guide's stops, in order
      - to: nurses station        # room or object name, or [x, y]
        say: we are now at the nurses station     # one line (spoken on arrival) or a list
        pause: 2                  # s to stay after the lines
      - to: dining room
        say:
          - {text: we are entering the dining room, when: enter}   # enter | arrive | depart
          - this is the piano
    pedestrians:
      - {kind: walker, route: [dining room, tv room], speed: 1.1, start_time: 30}
      - {kind: standing, at: activities room}
      - {kind: wheelchair, route: [lobby, dining room]}
      - {kind: walker, random: 3}             # three walkers between random rooms

Errors (unknown fields, wrong types, unknown places, unreachable stops) raise
``TourFormatError`` naming the file and the field, before any simulation starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..robot.messages import Pose2D
from .guide import GuideSettings, Line, TourStop
from .world import BUILTIN_WORLDS, World, WorldFormatError, load_world

__all__ = [
    "TourFormatError",
    "TourScript",
    "PedestrianSpec",
    "load_tour",
    "builtin_tour_path",
    "BUILTIN_TOURS",
]

TOURS_DIR = Path(__file__).parent / "tours"
BUILTIN_TOURS = {"care_home": "care_home_tour.yaml", "office": "office_tour.yaml"}
GUIDE_CLEARANCE = 0.45  # m: the guide's planned path keeps this far from walls
CHAIR_CLEARANCE = 0.4  # m: a stop the chair cannot reach with this clearance is an error


class TourFormatError(ValueError):
    """A tour script is malformed or unreachable (message names file and field)."""


@dataclass
class PedestrianSpec:
    """A pedestrian entry: ``kind`` walker | standing | wheelchair, its route (points),
    standing position, speed (m/s), start time (s), pause (s) and whether it loops."""

    kind: str
    route: list[tuple[float, float]] = field(default_factory=list)
    at: tuple[float, float] | None = None
    speed: float = 1.0
    start_time: float = 0.0
    pause: float = 2.0
    loop: bool = True
    random: int = 0


@dataclass
class TourScript:
    """A parsed, validated tour (see the module docstring)."""

    name: str
    world: World
    stops: list[TourStop]
    guide: GuideSettings = field(default_factory=GuideSettings)
    guide_start: Pose2D | None = None
    robot_start: Pose2D | None = None
    wrong_answer_rate: float = 0.0
    substitution: float = 0.0
    deletion: float = 0.0
    pedestrians: list[PedestrianSpec] = field(default_factory=list)
    seed: int = 0
    max_time: float = 1800.0
    path: Path | None = None

    @property
    def places(self) -> list[str]:
        """Distinct place (room) labels the guide names at stops."""
        return sorted({s.target for s in self.stops if s.target in self.world.rooms})


def builtin_tour_path(name: str) -> Path:
    """The YAML of a built-in tour (``care_home``, ``office``)."""
    if name not in BUILTIN_TOURS:
        raise TourFormatError(f"no built-in tour {name!r} (built-in: {', '.join(BUILTIN_TOURS)})")
    return TOURS_DIR / BUILTIN_TOURS[name]


class _Ctx:
    def __init__(self, path: Path | str):
        self.path = path

    def err(self, where: str, msg: str) -> TourFormatError:
        return TourFormatError(f"{self.path}: field '{where}': {msg}")

    def check_keys(self, d: Any, where: str, known: set[str]) -> dict:
        if not isinstance(d, dict):
            raise self.err(where, "must be a mapping")
        for k in d:
            if k not in known:
                raise self.err(
                    f"{where}.{k}" if where else k,
                    f"unknown field (known: {', '.join(sorted(known))})",
                )
        return d

    def number(self, v: Any, where: str, lo: float | None = None) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.err(where, f"must be a number, got {v!r}")
        if lo is not None and v < lo:
            raise self.err(where, f"must be >= {lo}, got {v}")
        return float(v)

    def pose(self, v: Any, where: str) -> Pose2D:
        if not (isinstance(v, list) and len(v) in (2, 3)):
            raise self.err(where, "must be [x, y] or [x, y, theta]")
        nums = [self.number(x, f"{where}[{i}]") for i, x in enumerate(v)]
        return Pose2D(nums[0], nums[1], nums[2] if len(nums) == 3 else 0.0)

    def place(self, v: Any, where: str, world: World) -> tuple[tuple[float, float], str]:
        if isinstance(v, str):
            try:
                return world.place(v), v
            except KeyError as exc:
                raise self.err(where, str(exc.args[0])) from None
        p = self.pose(v, where)
        if world.clearance(np.array([[p.x, p.y]]))[0] < 0.25:
            raise self.err(where, f"point ({p.x}, {p.y}) is in or against a wall")
        return (p.x, p.y), ""


def _guide_settings(ctx: _Ctx, d: dict) -> tuple[GuideSettings, dict]:
    names = {f.name: f for f in fields(GuideSettings)}
    extra_keys = {"start", "wrong_answer_rate", "recognition"}
    ctx.check_keys(d, "guide", set(names) | extra_keys)
    kw = {}
    for k, v in d.items():
        if k in extra_keys:
            continue
        default = getattr(GuideSettings, k)
        if isinstance(default, bool):
            if not isinstance(v, bool):
                raise ctx.err(f"guide.{k}", "must be true or false")
            kw[k] = v
        elif isinstance(default, str):
            if not isinstance(v, str):
                raise ctx.err(f"guide.{k}", "must be text")
            kw[k] = v
        else:
            kw[k] = ctx.number(v, f"guide.{k}", 0.0)
    s = GuideSettings(**kw)
    if not 0.3 <= s.speed <= 2.0:
        raise ctx.err("guide.speed", f"must be between 0.3 and 2.0 m/s, got {s.speed}")
    if s.resume_distance >= s.wait_distance:
        raise ctx.err("guide.resume_distance", "must be smaller than guide.wait_distance")
    return s, d


def parse_tour(doc: Any, path: Path | str, base: Path | None = None) -> TourScript:
    """Validate a loaded YAML document (see the module docstring)."""
    ctx = _Ctx(path)
    ctx.check_keys(
        doc, "", {"name", "world", "seed", "max_time", "robot", "guide", "route", "pedestrians"}
    )
    if "world" not in doc:
        raise TourFormatError(f"{path}: missing field 'world'")
    wname = doc["world"]
    if not isinstance(wname, str):
        raise ctx.err("world", "must be a built-in world name or a path")
    wpath: str | Path = wname if wname in BUILTIN_WORLDS else (base or Path(".")) / wname
    try:
        world = load_world(wpath)
    except WorldFormatError as exc:
        raise TourFormatError(f"{path}: field 'world': {exc}") from exc
    return parse_tour_in_world(doc, path, world)


def parse_tour_in_world(doc: dict, path: Path | str, world: World) -> TourScript:
    """Validate a tour document against an already loaded ``world``."""
    ctx = _Ctx(path)
    ctx.check_keys(
        doc, "", {"name", "world", "seed", "max_time", "robot", "guide", "route", "pedestrians"}
    )
    tour = TourScript(str(doc.get("name", Path(str(path)).stem)), world, [])
    if "seed" in doc:
        if isinstance(doc["seed"], bool) or not isinstance(doc["seed"], int):
            raise ctx.err("seed", "must be an integer")
        tour.seed = int(doc["seed"])
    if "max_time" in doc:
        tour.max_time = ctx.number(doc["max_time"], "max_time", 1.0)
    robot = ctx.check_keys(doc.get("robot", {}) or {}, "robot", {"start"})
    if "start" in robot:
        tour.robot_start = ctx.pose(robot["start"], "robot.start")
    start = tour.robot_start or world.start
    if world.clearance(np.array([[start.x, start.y]]))[0] < 0.35:
        raise ctx.err(
            "robot.start", f"the chair would start in or against a wall at ({start.x}, {start.y})"
        )
    gd = doc.get("guide", {}) or {}
    tour.guide, gd = _guide_settings(ctx, gd)
    if "start" in gd:
        tour.guide_start = ctx.pose(gd["start"], "guide.start")
    if "wrong_answer_rate" in gd:
        tour.wrong_answer_rate = ctx.number(gd["wrong_answer_rate"], "guide.wrong_answer_rate", 0.0)
        if tour.wrong_answer_rate > 1:
            raise ctx.err("guide.wrong_answer_rate", "must be at most 1")
    rec = ctx.check_keys(
        gd.get("recognition", {}) or {}, "guide.recognition", {"substitution", "deletion"}
    )
    tour.substitution = ctx.number(
        rec.get("substitution", 0.0), "guide.recognition.substitution", 0.0
    )
    tour.deletion = ctx.number(rec.get("deletion", 0.0), "guide.recognition.deletion", 0.0)
    if tour.substitution + tour.deletion > 1:
        raise ctx.err("guide.recognition", "substitution + deletion must be at most 1")
    route = doc.get("route")
    if not isinstance(route, list) or not route:
        raise ctx.err("route", "must be a non-empty list of stops")
    prev = (start.x, start.y)
    for i, item in enumerate(route):
        where = f"route[{i}]"
        if isinstance(item, str):
            item = {"to": item}
        ctx.check_keys(item, where, {"to", "say", "pause"})
        if "to" not in item:
            raise ctx.err(f"{where}.to", "missing")
        point, target = ctx.place(item["to"], f"{where}.to", world)
        if not world.reachable(prev, point, CHAIR_CLEARANCE):
            raise ctx.err(
                f"{where}.to",
                f"{item['to']!r} at ({point[0]:.2f}, {point[1]:.2f}) is not reachable by the chair "
                f"from ({prev[0]:.2f}, {prev[1]:.2f})",
            )
        says = item.get("say", [])
        if isinstance(says, str | dict):
            says = [says]
        if not isinstance(says, list):
            raise ctx.err(
                f"{where}.say", "must be a line, a {text, when} mapping or a list of them"
            )
        lines = []
        for j, s in enumerate(says):
            if isinstance(s, str):
                lines.append(Line(s))
                continue
            ctx.check_keys(s, f"{where}.say[{j}]", {"text", "when"})
            if not isinstance(s.get("text"), str):
                raise ctx.err(f"{where}.say[{j}].text", "missing or not text")
            when = s.get("when", "arrive")
            if when not in ("enter", "arrive", "depart"):
                raise ctx.err(
                    f"{where}.say[{j}].when", f"must be enter, arrive or depart, got {when!r}"
                )
            lines.append(Line(s["text"], when))
        pause = ctx.number(item.get("pause", 1.0), f"{where}.pause", 0.0)
        room = world.room_at(*point)
        tour.stops.append(TourStop(point, target, lines, pause, room.name if room else ""))
        prev = point
    for i, p in enumerate(doc.get("pedestrians", []) or []):
        tour.pedestrians.append(_pedestrian(ctx, p, f"pedestrians[{i}]", world))
    tour.path = Path(path) if not isinstance(path, Path) else path
    return tour


def _pedestrian(ctx: _Ctx, p: Any, where: str, world: World) -> PedestrianSpec:
    ctx.check_keys(
        p, where, {"kind", "route", "at", "speed", "start_time", "pause", "loop", "random"}
    )
    kind = p.get("kind", "walker")
    if kind not in ("walker", "standing", "wheelchair"):
        raise ctx.err(f"{where}.kind", f"must be walker, standing or wheelchair, got {kind!r}")
    spec = PedestrianSpec(kind)
    if "random" in p:
        n = p["random"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ctx.err(f"{where}.random", "must be a non-negative integer")
        spec.random = n
    if "route" in p:
        if not isinstance(p["route"], list) or len(p["route"]) < 1:
            raise ctx.err(f"{where}.route", "must be a list of places")
        spec.route = [
            ctx.place(x, f"{where}.route[{j}]", world)[0] for j, x in enumerate(p["route"])
        ]
    if "at" in p:
        spec.at = ctx.place(p["at"], f"{where}.at", world)[0]
    if kind == "standing" and spec.at is None and not spec.random:
        raise ctx.err(f"{where}.at", "a standing person needs 'at'")
    if kind != "standing" and not spec.route and not spec.random:
        raise ctx.err(f"{where}.route", f"a {kind} needs a route (or 'random: N')")
    spec.speed = ctx.number(
        p.get("speed", 0.6 if kind == "wheelchair" else 1.0), f"{where}.speed", 0.0
    )
    spec.start_time = ctx.number(p.get("start_time", 0.0), f"{where}.start_time", 0.0)
    spec.pause = ctx.number(p.get("pause", 2.0), f"{where}.pause", 0.0)
    if "loop" in p and not isinstance(p["loop"], bool):
        raise ctx.err(f"{where}.loop", "must be true or false")
    spec.loop = bool(p.get("loop", True))
    return spec


def load_tour(path: str | Path) -> TourScript:
    """Load and validate a tour YAML file (or a built-in tour name)."""
    if isinstance(path, str) and path in BUILTIN_TOURS:
        path = builtin_tour_path(path)
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise TourFormatError(f"{path}: cannot read tour: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}: " if mark is not None else ""
        raise TourFormatError(f"{path}: {line}not valid YAML") from exc
    return parse_tour(doc, path, path.parent)


def tour_length_estimate(tour: TourScript) -> float:
    """Length (m) of the guide's planned route from the chair's start through every stop."""
    start = tour.robot_start or tour.world.start
    prev = (start.x, start.y)
    total = 0.0
    for s in tour.stops:
        p = tour.world.plan(prev, s.point, GUIDE_CLEARANCE)
        total += float(np.sum(np.hypot(*np.diff(p, axis=0).T)))
        prev = s.point
    return total
