"""The simulated tour guide: walks a tour script, talks, listens to the chair and answers.

The guide's tour (thesis §5.1.8 and chapter 7):

1. ``approach``: walk from the guide's start to ``front_distance`` m in front of the chair and
   face it (``start_in_front: false`` starts there);
2. ``announce``: say "I am in front of you" and wait for the chair to say "... see you";
   if the chair asks the guide to stand in front (or says it cannot see or lost the guide),
   step in front again and repeat; after ``ack_timeout`` s without an answer repeat, and
   after three tries go on anyway;
3. say "follow me", then walk the route stop by stop, saying each stop's lines where the
   script says (``enter``: when entering the stop's room; ``arrive``: on arrival, after the
   chair has caught up; ``depart``: when leaving). While walking the guide waits when the
   chair falls more than ``wait_distance`` m behind and goes on when it is within
   ``resume_distance`` m; after ``lost_timeout`` s of waiting the guide walks back in front of
   the chair and starts again at step 2 ("I am in front of you").
   At random (rates per minute of walking) the guide stops for a few seconds, turns back
   toward the chair, or walks past it, as real guides do;
4. at the end say "we are done with the tour" and answer the chair's confirmation.

The guide hears the chair through ``GuidePlugin`` (a pluggy plug-in with
``tourguide_robot_said``) and answers questions with an ``AnswerModel``: the default one is
truthful from ground truth (what the guide really said; where rooms really are), and
``NoisyAnswers`` flips a fraction of answers. The guide's lines reach the dialog through
``SimGuideSource`` (an utterance source: ``poll(now)``), optionally through a
recognition-error model (word substitutions and deletions).
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..dialog import replies
from ..plugins import hookimpl
from ..robot.messages import Pose2D, Utterance
from .people import Agent, Gait, SimContext

__all__ = [
    "Line",
    "TourStop",
    "GuideSettings",
    "Guide",
    "SpokenLine",
    "AnswerModel",
    "TruthfulAnswers",
    "NoisyAnswers",
    "RecognitionErrors",
    "SimGuideSource",
    "GuidePlugin",
    "speech_duration",
]

WORDS_PER_SECOND = 2.6

_CANT_SEE = r"(can ?not|can't|cannot|don't|do not) see you"
# the chair's lines the guide reacts to, in the lead's wording (dialog/replies.py); the
# keyword patterns in ``Guide.hear`` catch paraphrases
_ACK_LINES = (replies.I_SEE_YOU, replies.YES_I_SEE_YOU)
_FRONT_LINES = (replies.STAND_IN_FRONT, replies.NO_I_DONT_SEE_YOU, replies.GUIDE_LOST)
_VIEW_LINES = (replies.STAY_IN_VIEW,)


def _norm(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9']+", text.lower()))


def _matches(text: str, lines: tuple[str, ...]) -> bool:
    """Whether ``text`` contains one of ``lines`` (case and punctuation ignored)."""
    t = _norm(text)
    return any(_norm(line) and _norm(line) in t for line in lines)


#: The guide re-plans its way to the chair's front every this many seconds (s) ...
APPROACH_REPLAN_S = 5.0
#: ... and announces from where it stands after this long without getting there (s).
APPROACH_GIVE_UP_S = 20.0
#: A walking guide whose way to the stop has not got 0.5 m shorter in this long (s), with
#: the chair within 3 m, is blocked by the chair (it stands in the door the guide must go
#: back through) ...
BLOCKED_S = 6.0
#: ... and steps aside, away from the chair, waiting this long (s) there for it to come in.
MAKE_WAY_WAIT_S = 3.0
#: A detour (a make-way step, a turn back, a walk past) not reached after this long (s) of
#: walking is given up and the guide walks on to its stop: other people may stand on or
#: across it (the office tour jammed for good at t = 1106 s, seventh pass).
DETOUR_TIMEOUT_S = 8.0
#: Asked to stay in view ("Please stay in view.", the chair's GUIDE_HIDDEN notice), the guide
#: walks back toward the chair until one of its lidars sees it, for at most this long (s).
SEEK_VIEW_TIMEOUT_S = 15.0
#: A make-way spot keeps this gap (m, between body circles) to every other person, and the
#: straight walk to it passes no one closer than ``MAKE_WAY_PASS_GAP`` (m).
MAKE_WAY_PEOPLE_GAP = 0.3
MAKE_WAY_PASS_GAP = 0.05
#: A make-way spot the guide gave up on is not chosen again within this distance (m) ...
MAKE_WAY_FAILED_RADIUS = 1.0
#: ... for this long (s).
MAKE_WAY_FAILED_S = 30.0


def _front_candidates() -> np.ndarray:
    """(distance m, bearing rad) of the spots a guide may stand at to be seen, for a
    ``front_distance`` of 1.6 m, in order of preference (straight ahead at 1.9 m first)."""
    rows = [
        (d, b)
        for d in (1.9, 1.6, 2.2, 1.2)
        for b in (0.0, 0.25, -0.25, 0.5, -0.5, 0.75, -0.75, 1.0, -1.0)
    ]
    rows.sort(key=lambda r: abs(r[1]) + 0.5 * abs(r[0] - 1.9))
    return np.array(rows)


_FRONT_CANDIDATES = _front_candidates()
#: (distance m, bearing rad) of the spots beside the chair (``Guide._near_spot``), in
#: order of preference
_BESIDE = np.array([(d, sgn * b) for b in (1.2, 1.4, 1.6) for d in (1.1, 1.3) for sgn in (1, -1)])
#: (distance m, bearing rad) of the spots behind the chair (``Guide._near_spot``), in order
#: of preference, after ``_BESIDE``
_BEHIND = np.array(
    [(d, sgn * b) for b in (2.2, 2.6, math.pi) for d in (1.1, 1.3) for sgn in (1, -1)]
)
_NEAR = np.vstack([_BESIDE, _BEHIND])
#: Where the simulated chair's lidars stand (robot frame, m): front, rear (``SimBody``'s
#: default mounts)
_FRONT_LIDAR = (0.75, 0.0)
_REAR_LIDAR = (-0.05, 0.0)
_FRONT_SAMPLES = np.linspace(0.1, 1.0, 10)


def _in_sight(world, pts: np.ndarray, lidars: tuple[np.ndarray, ...]) -> np.ndarray:
    """Whether each of ``pts`` (N×2, map frame, m; spots 1-2 m from the chair) is in sight
    of one of ``lidars`` (map frame, m): ten samples of the straight line from the lidar to
    the point, from a tenth of the way on, keep 0.12 m (about a leg's radius) from the
    walls and furniture. Other people are not considered."""
    k = _FRONT_SAMPLES[None, :, None]
    seen = np.zeros(len(pts), bool)
    for lidar in lidars:
        line = lidar[None, None, :] + k * (pts[:, None, :] - lidar[None, None, :])
        seen |= (world.clearance(line.reshape(-1, 2)) >= 0.12).reshape(len(pts), -1).all(1)
    return seen


def speech_duration(text: str) -> float:
    """How long (s) the guide takes to say ``text``: 2.6 words/s plus 0.3 s."""
    return 0.3 + len(text.split()) / WORDS_PER_SECOND


def _words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9']+", text.lower())


@dataclass(frozen=True)
class Line:
    """A line the guide says at a stop: ``when`` is "enter", "arrive" or "depart"."""

    text: str
    when: str = "arrive"


@dataclass
class TourStop:
    """One stop of the route: the walkable ``point`` (x, y, m), the ``target`` as written
    (room or object name, or "" for a bare point), the lines and the ``pause`` (s) there."""

    point: tuple[float, float]
    target: str = ""
    lines: list[Line] = field(default_factory=list)
    pause: float = 1.0
    room: str = ""


@dataclass
class GuideSettings:
    """The guide's behaviour (tour YAML ``guide:`` section; see docs/formats.md).

    ``speed`` (m/s) is the guide's *leading* pace: a person showing a wheelchair user round a
    building walks slower than they would alone (free walking is 1.2-1.4 m/s) and at a pace
    the chair can exceed, so that a metre lost at a door can be made up. The thesis builds
    this in: the chair asks the guide to slow down beyond 5 m (§5.2.1), and seed 001's
    reference for tour time is a person *driving* the chair behind the same guide (7 %
    faster than autonomous). 0.8 m/s leaves the simulated chair (``[sim] max_v`` 1.0 m/s)
    25 % headroom; at 1.0 m/s (before the seventh pass) the chair could never catch up
    after any lag (docs/tracking.md, "Seventh pass")."""

    speed: float = 0.8
    wait_distance: float = 4.0
    resume_distance: float = 3.0
    lost_timeout: float = 20.0
    front_distance: float = 1.6
    start_in_front: bool = True
    ack_timeout: float = 10.0
    listen: bool = True
    reply_delay: float = 0.8
    turn_gap: float = 0.3
    pause_per_min: float = 0.0
    turn_back_per_min: float = 0.0
    walk_past_per_min: float = 0.0
    announce: str = "I am in front of you"
    follow: str = "follow me"
    finish: str = "we are done with the tour"


@dataclass(frozen=True)
class SpokenLine:
    """What the guide said: ``intended`` words, the ``heard`` (recognized) text, the time
    span (s) and where the guide stood (map frame)."""

    intended: str
    heard: str
    start: float
    end: float
    x: float
    y: float
    kind: str = "line"


class AnswerModel(Protocol):
    """Answers one of the chair's questions: return the words to say ("yes", "no", ...) or
    None when this model has no answer (the next model is asked)."""

    def answer(self, question: str, guide: Guide, ctx: SimContext) -> str | None: ...


_STOP = {
    "the", "a", "an", "we", "are", "is", "i", "am", "you", "in", "this", "now", "here",
    "at", "of", "to", "my", "me", "it", "s", "on", "right", "just", "by",
}  # fmt: skip

_REL = re.compile(
    r"\bis (?:the )?(?P<fig>[a-z0-9' ]+?) (?P<rel>behind|in front of|to the left of|on the left of|"
    r"to the right of|on the right of|left of|right of|near|close to|next to|down the hall from|"
    r"away from|across from) (?P<lm>me|you|us|the [a-z0-9' ]+)\s*\??$"
)


def _box(room) -> np.ndarray | None:
    """(x_min, y_min, x_max, y_max) of a room's outline (m), None without a polygon."""
    if room is None or room.polygon is None or len(room.polygon) < 3:
        return None
    pts = np.asarray(room.polygon, dtype=float)
    return np.concatenate([pts.min(axis=0), pts.max(axis=0)])


#: Two rooms share a wall when their outlines are at most this far apart (m: a wall is 0.15
#: m thick, outlines are drawn inside it) along that wall for at least ``SHARED_WALL`` (m).
WALL_GAP = 0.5
SHARED_WALL = 1.0


def rooms_next_to(world, a: str, b: str) -> bool:
    """How a person judges "the A is next to the B" (sixth pass, geometric): the two rooms
    share a wall (outlines within ``WALL_GAP`` across it, overlapping by ``SHARED_WALL``
    along it), so a room and its neighbour along the hallway are next to each other and
    rooms facing across the hallway are not. Rooms without an outline: centroids within 6 m.
    """
    ra, rb = world.rooms.get(a), world.rooms.get(b)
    if ra is None or rb is None or a == b:
        return False
    ba, bb = _box(ra), _box(rb)
    if ba is None or bb is None:
        return float(np.hypot(*(np.subtract(ra.centroid, rb.centroid)))) <= 6.0
    gap = np.maximum(ba[:2] - bb[2:], bb[:2] - ba[2:])  # per axis: > 0 apart, < 0 overlap
    return bool(
        (gap[0] <= WALL_GAP and -gap[1] >= SHARED_WALL)
        or (gap[1] <= WALL_GAP and -gap[0] >= SHARED_WALL)
    )


def rooms_across(world, a: str, b: str) -> bool:
    """How a person judges "the A is across (the hallway) from the B" (sixth pass): both
    rooms border one corridor (outlines within ``WALL_GAP`` of its outline), lie on its two
    sides, and face each other: their extents along the corridor overlap by at least
    ``SHARED_WALL``. Rooms without an outline: farther than 6 m apart (the old rule)."""
    ra, rb = world.rooms.get(a), world.rooms.get(b)
    if ra is None or rb is None or a == b:
        return False
    ba, bb = _box(ra), _box(rb)
    if ba is None or bb is None:
        return float(np.hypot(*(np.subtract(ra.centroid, rb.centroid)))) > 6.0
    for hall in world.rooms.values():
        bh = _box(hall) if hall.type == "corridor" else None
        if bh is None:
            continue
        ax = 0 if bh[2] - bh[0] >= bh[3] - bh[1] else 1  # the corridor's long axis
        lat = 1 - ax

        def borders(bx, bh=bh, ax=ax, lat=lat):
            g_lat = max(bx[lat] - bh[2 + lat], bh[lat] - bx[2 + lat])
            g_ax = max(bx[ax] - bh[2 + ax], bh[ax] - bx[2 + ax])
            return g_lat <= WALL_GAP and g_ax < 0

        if not (borders(ba) and borders(bb)):
            continue
        mid = 0.5 * (bh[lat] + bh[2 + lat])
        ca, cb = 0.5 * (ba[lat] + ba[2 + lat]), 0.5 * (bb[lat] + bb[2 + lat])
        overlap = min(ba[2 + ax], bb[2 + ax]) - max(ba[ax], bb[ax])
        if (ca - mid) * (cb - mid) < 0 and overlap >= SHARED_WALL:
            return True
    return False


class TruthfulAnswers:
    """Answers from ground truth.

    - "did you say X?": yes when X's content words all occur in one of the guide's last
      three intended lines, else no;
    - "are we done / do you want to end the tour / is the tour over?": yes once the guide
      has said the finishing line;
    - "is the F behind | in front of | left of | right of | near | down the hall from me | you
      | the L?" (the last sentence of the question): from the true positions (room centroid
      or object) in the frame of the chair ("me", "us": the chair is asking), the guide
      ("you") or landmark L (its direction from the guide); "near"
      means within 6 m, "down the hall"/"away" beyond 6 m; "next to" / "across from" a
      room L are judged from the rooms' outlines (``rooms_next_to``: a shared wall;
      ``rooms_across``: facing each other across a corridor), from the chair by distance;
    - "are we in the F / is this the F?": the room the guide stands in.
    """

    near_distance = 6.0

    def answer(self, question: str, guide: Guide, ctx: SimContext) -> str | None:
        q = " ".join(_words(question))
        m = re.search(r"did you say (.*)$", q)
        if m:
            said = {w for w in m.group(1).split() if w not in _STOP}
            for line in list(guide.said)[-3:]:
                if said and said <= set(_words(line.intended)):
                    return "yes"
            return "no"
        if re.search(
            r"(done with the tour|end the tour|tour (is )?over|finish the tour|are we done)", q
        ):
            return "yes" if guide.finished_speaking else "no"
        # the relation question is the last sentence: the chair may repeat the description
        # first ("You said the lounge is down the hallway. Is the lounge behind me?")
        last = " ".join(_words(re.split(r"[.!?]\s+", question.strip().rstrip("?.! "))[-1]))
        m = _REL.search(last)
        if m:
            return self._relation(m.group("fig"), m.group("rel"), m.group("lm"), guide, ctx)
        m = re.search(r"(?:are we in|is this) (?:the )?([a-z0-9' ]+)$", q)
        if m:
            room = ctx.world.room_at(guide.x, guide.y)
            return "yes" if room is not None and room.name.lower() == m.group(1).strip() else "no"
        return None

    def _where(self, name: str, ctx: SimContext) -> tuple[float, float] | None:
        name = name.strip()
        for room in ctx.world.rooms.values():
            if room.name.lower() == name:
                return room.centroid
        for obj in ctx.world.objects.values():
            if obj.name.lower() == name:
                return obj.position
        return None

    @staticmethod
    def _room_name(name: str, ctx: SimContext) -> str | None:
        name = name.strip()
        for room in ctx.world.rooms.values():
            if room.name.lower() == name:
                return room.name
        return None

    def _relation(self, fig: str, rel: str, lm: str, guide: Guide, ctx: SimContext) -> str | None:
        p = self._where(fig, ctx)
        if p is None:
            return "no"
        # the chair asks: "me" is the chair, "you" the guide, "us" the chair (the two together)
        if lm in ("me", "us"):
            frame = ctx.chair
        elif lm == "you":
            frame = Pose2D(guide.x, guide.y, guide.heading)
        else:
            q = self._where(lm[4:], ctx)
            if q is None:
                return "no"
            frame = Pose2D(q[0], q[1], math.atan2(q[1] - guide.y, q[0] - guide.x))
        if lm not in ("me", "us", "you") and rel in ("next to", "across from"):
            a, b = self._room_name(fig, ctx), self._room_name(lm[4:], ctx)
            if a is not None and b is not None:
                ok = rooms_next_to(ctx.world, a, b) if rel == "next to" else rooms_across(
                    ctx.world, a, b)  # fmt: skip
                return "yes" if ok else "no"
        local = frame.inverse_transform_points(np.array([p]))[0]
        dist = float(np.hypot(*local))
        ang = math.atan2(local[1], local[0])
        if rel == "behind":
            ok = abs(ang) > 3 * math.pi / 4
        elif rel == "in front of":
            ok = abs(ang) < math.pi / 4
        elif "left" in rel:
            ok = math.pi / 4 <= ang <= 3 * math.pi / 4
        elif "right" in rel:
            ok = -3 * math.pi / 4 <= ang <= -math.pi / 4
        elif rel in ("near", "close to", "next to"):
            ok = dist <= self.near_distance
        else:  # down the hall from, away from, across from
            ok = dist > self.near_distance
        return "yes" if ok else "no"


class NoisyAnswers:
    """Wraps a model and flips yes/no with probability ``wrong_rate`` (the 10% variant)."""

    def __init__(self, base: AnswerModel, wrong_rate: float, rng: np.random.Generator):
        self.base, self.wrong_rate, self.rng = base, float(wrong_rate), rng

    def answer(self, question: str, guide: Guide, ctx: SimContext) -> str | None:
        a = self.base.answer(question, guide, ctx)
        if a in ("yes", "no") and self.rng.random() < self.wrong_rate:
            return "no" if a == "yes" else "yes"
        return a


@dataclass
class RecognitionErrors:
    """Word-level recognition errors: each word is deleted with probability ``deletion`` or
    replaced by a random ``vocabulary`` word with probability ``substitution``."""

    substitution: float = 0.0
    deletion: float = 0.0
    vocabulary: tuple[str, ...] = ()

    def apply(self, text: str, rng: np.random.Generator) -> str:
        if self.substitution <= 0 and self.deletion <= 0:
            return text
        out = []
        for w in text.split():
            u = rng.random()
            if u < self.deletion:
                continue
            if u < self.deletion + self.substitution and self.vocabulary:
                out.append(str(self.vocabulary[int(rng.integers(len(self.vocabulary)))]))
            else:
                out.append(w)
        return " ".join(out)


@dataclass
class Guide(Agent):
    """The guide agent (see the module docstring). ``stops`` is the route; ``said`` every
    SpokenLine; ``phase`` the current step ("approach", "announce", "lead", "finish",
    "done"); ``activity`` what the guide is doing now (for logs: walking, waiting, ...)."""

    kind: str = "guide"
    stops: list[TourStop] = field(default_factory=list)
    settings: GuideSettings = field(default_factory=GuideSettings)
    answers: list[AnswerModel] = field(default_factory=lambda: [TruthfulAnswers()])
    errors: RecognitionErrors = field(default_factory=RecognitionErrors)
    phase: str = "approach"
    activity: str = "idle"
    said: list[SpokenLine] = field(default_factory=list)
    heard: list[tuple[float, str]] = field(default_factory=list)
    outbox: deque = field(default_factory=deque)
    finished_speaking: bool = False
    wait_count: int = 0
    wait_time: float = 0.0
    announce_count: int = 0
    _stop_index: int = 0
    _path: np.ndarray | None = None
    _busy_until: float = 0.0
    _pending_lines: list[Line] = field(default_factory=list)
    _replies: list[tuple[float, str]] = field(default_factory=list)
    _acked: bool = False
    _need_front: bool = False
    _announced_at: float = -1.0
    _tries: int = 0
    _waiting_since: float | None = None
    _arrived: bool = False
    _entered: bool = False
    _detour: list[tuple[float, float]] = field(default_factory=list)
    _pause_until: float = 0.0
    _done_at: float | None = None
    _rng: np.random.Generator | None = None
    _approach_since: float | None = None
    _approach_replan_at: float = 0.0
    _approach_via: list[tuple[float, float]] = field(default_factory=list)
    chair_speaking_until: float = 0.0
    make_way_count: int = 0
    _stuck_ref: tuple[float, float, int] | None = None
    _last_walk_t: float = -1.0
    _making_way: bool = False
    #: walking time (s) spent on the current detour (``DETOUR_TIMEOUT_S``)
    _detour_walked: float = 0.0
    #: make-way spots given up on: (x, y, time given up), m and s
    _failed_ways: list[tuple[float, float, float]] = field(default_factory=list)
    #: detours given up after ``DETOUR_TIMEOUT_S`` (for logs and tests)
    detour_give_ups: int = 0
    #: when the chair last asked the guide to stay in view (s; None: no request pending)
    _view_asked_at: float | None = None
    #: where the guide walks to be seen when asked (map frame, m; ``_seek_view``)
    _view_goal: tuple[float, float] = (0.0, 0.0)
    #: times the guide walked back into the chair's view when asked (for logs and tests)
    view_seeks: int = 0

    # ------------------------------------------------------------------ speech
    def chair_said(self, text: str, start: float, end: float) -> None:
        """The chair speaks ``text`` from ``start`` to ``end`` (s; from GuidePlugin): the
        guide hears it once it has been said, and takes its turn only after ``end``."""
        self.chair_speaking_until = max(self.chair_speaking_until, float(end))
        self.hear(text, float(end))

    def say(self, text: str, t: float, kind: str = "line") -> None:
        """Say ``text`` at ``t``, or, while the chair is still talking, ``turn_gap`` s after
        it stops (people take turns; the half-duplex chair would not hear the line):
        queued for SimGuideSource; the guide is busy until the line ends."""
        heard = self.errors.apply(text, self._rng) if self._rng is not None else text
        if t < self.chair_speaking_until:
            t = self.chair_speaking_until + self.settings.turn_gap
        line = SpokenLine(text, heard, t, t + speech_duration(text), self.x, self.y, kind)
        self.said.append(line)
        self.outbox.append(line)
        self._busy_until = line.end

    def hear(self, text: str, t: float) -> None:
        """The chair said ``text`` at ``t`` (from GuidePlugin)."""
        self.heard.append((t, text))
        low = text.lower()
        is_question = low.rstrip().endswith("?") or bool(
            re.match(r"\s*(did|do|is|are|should|shall|can|could|was|were|would)\b", low)
        )
        if is_question:
            self._replies.append((t, text))
            return
        if _matches(low, _ACK_LINES) or (
            re.search(r"\bsee you\b", low) and not re.search(_CANT_SEE, low)
        ):
            self._acked = True
        if _matches(low, _FRONT_LINES) or re.search(
            _CANT_SEE + r"|stand in front|lost you|where are you", low
        ):
            self._need_front = True
        elif _matches(low, _VIEW_LINES) or re.search(r"\b(in|into) (my )?view\b", low):
            self._view_asked_at = t

    def _answer(self, question: str, ctx: SimContext) -> str:
        for model in self.answers:
            a = model.answer(question, self, ctx)
            if a is not None:
                return a
        return "no"

    # ------------------------------------------------------------------ geometry
    def _front_spot(self, ctx: SimContext) -> tuple[float, float]:
        """Where the guide stands to be seen: ``front_distance`` + 0.3 m straight ahead of
        the chair when that spot has room (0.3 m to walls) and a clear line from the front
        lidar; else the nearest such spot 1.2-2.2 m away within ±57° of straight ahead
        (least turned first): a real guide stands where the chair can see it and drive
        to it, not behind the wall in front of it. Only when none is clear, the clear
        spot nearest the straight-ahead one. Spots in the guide's own room are preferred."""
        d0 = self.settings.front_distance + 0.3
        local = _FRONT_CANDIDATES * np.array([d0 / 1.9, 1.0])  # (distance, bearing) rows
        xy = np.column_stack([local[:, 0] * np.cos(local[:, 1]), local[:, 0] * np.sin(local[:, 1])])
        pts = ctx.chair.transform_points(xy)
        world = ctx.world
        room = world.clearance(pts) >= 0.3
        lidar = ctx.chair.transform_points(np.array([_FRONT_LIDAR]))[0]
        if room.any():
            good = np.flatnonzero(room & _in_sight(world, pts, (lidar,)))
            if len(good):
                # candidates are in order of preference; those in the room the guide stands
                # in come first: a spot beyond a door the chair itself blocks (the chair at
                # a doorway, the guide behind it) cannot be reached, and a guide aiming for
                # it stood behind the chair announcing for good
                ids = world.room_ids(np.vstack([[self.x, self.y], pts[good]]))
                if ids[0] > 0:
                    same = good[(ids[1:] == ids[0]) | (ids[1:] == 0)]
                    if len(same):
                        good = same
                    else:
                        beside = self._near_spot(ctx, _BESIDE, (lidar,), int(ids[0]))
                        if beside is not None:
                            return beside
                p = pts[good[0]]
                return (float(p[0]), float(p[1]))
        # no spot in front is in the front lidar's sight (the chair faces a wall close up):
        # beside or behind the chair, where a lidar sees the guide
        rear = ctx.chair.transform_points(np.array([_REAR_LIDAR]))[0]
        near = self._near_spot(ctx, _NEAR, (lidar, rear))
        if near is not None:
            return near
        spot = pts[0]
        if not room[0]:
            spot = np.array(world.nearest_clear((spot[0], spot[1]), 0.3))
        return (float(spot[0]), float(spot[1]))

    def _near_spot(
        self,
        ctx: SimContext,
        candidates: np.ndarray,
        lidars: tuple[np.ndarray, ...],
        room_id: int | None = None,
    ) -> tuple[float, float] | None:
        """The first of ``candidates`` ((distance m, bearing rad) rows, robot frame) with
        room to stand (0.3 m to walls), off the chair (the body radius + 0.1 m from its
        footprint), in sight of one of ``lidars`` (map frame, m) and, when ``room_id`` is
        given, in that room or a door; None if none. The chair locks on a person this close
        at any bearing (``[tracking] lock_near_distance`` 1.5 m).

        Two uses (:meth:`_front_spot`): beside the chair (``_BESIDE``: 1.1-1.3 m, 69-92° to
        either side; the front lidar; the guide's room) when every spot in front lies in
        another room past the chair (the chair just inside a door, facing the wall beside
        it: the office tour's copy room, seventh pass); and beside or behind it (``_NEAR``;
        either lidar; any room) when no spot in front is in the front lidar's sight at all
        (the chair in a room's corner, its front 0.3 m from a wall: the guide announced from
        the next room, behind that wall, and was never seen; office tour, eleventh pass)."""
        xy = np.column_stack(
            [
                candidates[:, 0] * np.cos(candidates[:, 1]),
                candidates[:, 0] * np.sin(candidates[:, 1]),
            ]
        )
        pts = ctx.chair.transform_points(xy)
        world = ctx.world
        ok = world.clearance(pts) >= 0.3
        if room_id is not None:
            ids = world.room_ids(pts)
            ok &= (ids == room_id) | (ids == 0)
        for i in np.flatnonzero(ok & _in_sight(world, pts, lidars)):
            x, y = float(pts[i, 0]), float(pts[i, 1])
            if ctx.chair_gap(x, y)[0] >= self.body_radius + 0.1:
                return (x, y)
        return None

    def chair_distance(self, ctx: SimContext) -> float:
        return math.hypot(ctx.chair.x - self.x, ctx.chair.y - self.y)

    def _face(self, x: float, y: float) -> None:
        self.heading = math.atan2(y - self.y, x - self.x)

    def _walk_path(
        self, goal: tuple[float, float], dt: float, ctx: SimContext, speed: float
    ) -> bool:
        """Walk along a planned path to ``goal``; True on arrival."""
        if self._path is None:
            self._path = np.array([goal])
            for clearance in (0.55, 0.45):  # through the middle of doors where they allow
                try:
                    self._path = ctx.world.plan((self.x, self.y), goal, clearance=clearance)[1:]
                    break
                except ValueError:
                    continue
        if len(self._path) == 0:
            return True
        self._path = self._skip_chair_points(self._path, ctx)
        target = self._path[0]
        if len(self._path) == 1 and self._under_chair(target[0], target[1], ctx):
            # the goal is where the chair stands: near enough is there
            if math.hypot(self.x - target[0], self.y - target[1]) < 1.5 or (
                ctx.chair_gap(self.x, self.y)[0] < self.body_radius + 0.3
            ):
                self._path = self._path[1:]
                return True
        self._move_towards(np.asarray(target), speed, dt, ctx, avoid=True)
        if math.hypot(self.x - target[0], self.y - target[1]) < 0.2:
            self._path = self._path[1:]
        return len(self._path) == 0

    # ------------------------------------------------------------------ the tour
    def step(self, t: float, dt: float, ctx: SimContext) -> None:
        if self._rng is None:
            self._rng = ctx.rng
        # answers first: a person replies to a question even while walking, once the chair
        # has finished talking (a notice right after the question delays the answer)
        if self._replies and t >= self._busy_until:
            qt, q = self._replies[0]
            if t >= max(qt, self.chair_speaking_until) + self.settings.reply_delay:
                self._replies.pop(0)
                self.say(self._answer(q, ctx), t, kind="answer")
        if t < self._busy_until:
            self.speed = 0.0 if self.phase != "lead" or self.activity != "walking" else self.speed
            if self.activity != "walking":
                return
        getattr(self, f"_phase_{self.phase}")(t, dt, ctx)

    def _phase_approach(self, t: float, dt: float, ctx: SimContext) -> None:
        self.activity = "approaching"
        if self._approach_since is None:
            self._approach_since = self._approach_replan_at = t
        spot = self._front_spot(ctx)
        waited = t - self._approach_since
        if t - self._approach_replan_at > APPROACH_REPLAN_S:
            self._approach_replan_at = t
            self._path = None  # the spot moved with the chair, or the way was blocked: re-plan
            if not self._approach_via and waited > APPROACH_REPLAN_S:
                # still not in front after 5 s: go round the chair's other side (the side
                # the guide is on may be too narrow to pass, e.g. against a hallway wall)
                self._approach_via = self._other_side(ctx)
        if self._approach_via and self.settings.start_in_front:
            if self._walk_path(self._approach_via[0], dt, ctx, self.settings.speed) or (
                math.hypot(self.x - self._approach_via[0][0], self.y - self._approach_via[0][1])
                < 0.3
            ):
                self._approach_via.pop(0)
                self._path = None
            if waited <= 2 * APPROACH_GIVE_UP_S:
                return
        if (
            not self.settings.start_in_front
            or self._walk_path(spot, dt, ctx, self.settings.speed)
            or (math.hypot(self.x - spot[0], self.y - spot[1]) < 0.3)
            # a real guide who cannot get round to the front says so from where they stand
            or (waited > APPROACH_GIVE_UP_S and not self._approach_via)
            or waited > 2 * APPROACH_GIVE_UP_S
        ):
            self._approach_via = []
            self._approach_since = None
            self._path = None
            self.speed = 0.0
            self._face(ctx.chair.x, ctx.chair.y)
            self.phase = "announce"
            self._acked = False
            self._need_front = False
            self._announced_at = -1.0

    def _other_side(self, ctx: SimContext) -> list[tuple[float, float]]:
        """Waypoints round the chair's side away from the guide (beside its back, then
        beside its front, 0.6 m out), if both have room (0.35 m to walls); else []."""
        if ctx.chair_rect is None:
            return []
        b, f, h = ctx.chair_rect
        local = ctx.chair.inverse_transform_points(np.array([[self.x, self.y]]))[0]
        side = -1.0 if local[1] >= 0 else 1.0
        out = h + self.body_radius + 0.35
        pts = ctx.chair.transform_points(np.array([[b - 0.2, side * out], [f + 0.2, side * out]]))
        if local[0] > (b + f) / 2:  # the guide is beside the front already: one waypoint
            pts = pts[1:]
        if (ctx.world.clearance(pts) < 0.35).any():
            return []
        return [(float(x), float(y)) for x, y in pts]

    def _phase_announce(self, t: float, dt: float, ctx: SimContext) -> None:
        self.activity = "announcing"
        self.speed = 0.0
        s = self.settings
        if self._announced_at < 0:
            self.say(s.announce, t, kind="announce")
            self.announce_count += 1
            self._announced_at = t
            self._tries += 1
            return
        if self._need_front:
            self._need_front = False
            self.phase = "approach"
            return
        if self._acked or not s.listen or self._tries >= 4:
            self._tries = 0
            self.say(s.follow, t, kind="follow")
            self.phase = "lead"
            self._path = None
            self._drop_detour()
            self._arrived = False
            self._entered = False
            self._pending_lines = []
            return
        if t - self._announced_at > s.ack_timeout:
            self._announced_at = -1.0

    def _random_behaviour(self, t: float, dt: float, ctx: SimContext) -> None:
        """At random (``pause_per_min``, ``turn_back_per_min``, ``walk_past_per_min``: rates
        per minute of walking) pause, turn back to 1.8 m in front of the chair or walk past
        it. Only called while no detour is under way: a random turn back used to replace a
        make-way step half done (and, still "making way", paused 3 s where it ended)."""
        s, rng = self.settings, self._rng
        assert rng is not None
        minutes = dt / 60.0
        if rng.random() < s.pause_per_min * minutes:
            self._pause_until = t + float(rng.uniform(2.0, 5.0))
        elif rng.random() < s.turn_back_per_min * minutes and self.chair_distance(ctx) > 2.5:
            back = ctx.chair.transform_points(np.array([[1.8, 0.0]]))[0]
            self._set_detour((float(back[0]), float(back[1])))
        elif rng.random() < s.walk_past_per_min * minutes and self.chair_distance(ctx) > 2.5:
            past = ctx.chair.transform_points(np.array([[-1.5, 0.0]]))[0]
            if ctx.world.clearance(past[None])[0] > 0.45:
                self._set_detour((float(past[0]), float(past[1])))

    def _phase_lead(self, t: float, dt: float, ctx: SimContext) -> None:
        s = self.settings
        if self._need_front:  # the chair lost the guide: start again in front of it
            self._need_front = False
            self._view_asked_at = None
            self._path = None
            self._drop_detour()
            self.phase = "approach"
            return
        if self._pending_lines:  # speaking at a stop, one line at a time
            line = self._pending_lines.pop(0)
            self.say(line.text, t)
            self.activity = "speaking"
            self.speed = 0.0
            return
        if self._view_asked_at is not None and self._seek_view(t, dt, ctx):
            return
        if self._stop_index >= len(self.stops):
            self.phase = "finish"
            return
        stop = self.stops[self._stop_index]
        if self._arrived:
            self.activity = "dwelling"
            if t >= self._busy_until + stop.pause and not self._replies:
                self._pending_lines = [ln for ln in stop.lines if ln.when == "depart"]
                self._stop_index += 1
                self._arrived = self._entered = False
                self._path = None
            return
        dist = self.chair_distance(ctx)
        # wait for a chair that fell behind
        if self._waiting_since is not None:
            if dist <= s.resume_distance:
                self.wait_time += t - self._waiting_since
                self._waiting_since = None
            else:
                self.activity = "waiting"
                self.speed = 0.0
                self._face(ctx.chair.x, ctx.chair.y)
                if t - self._waiting_since > s.lost_timeout:
                    self.wait_time += t - self._waiting_since
                    self._waiting_since = None
                    self._path = None
                    self._drop_detour()
                    self.phase = "approach"
                return
        elif dist > s.wait_distance:
            self._waiting_since = t
            self.wait_count += 1
            self.speed = 0.0
            return
        if t < self._pause_until:
            self.activity = "paused"
            self.speed = 0.0
            return
        if not self._detour:  # a guide stepping aside or turning back finishes that first
            self._random_behaviour(t, dt, ctx)
        self.activity = "walking"
        if self._detour:
            self._detour_walked += dt
            if self._detour_walked > DETOUR_TIMEOUT_S:
                self._give_up_detour(t)  # and walk on to the stop below
            else:
                if self._walk_path(self._detour[0], dt, ctx, s.speed):
                    self._detour.pop(0)
                    self._path = None
                    self._detour_walked = 0.0
                    if self._making_way and not self._detour:
                        self._making_way = False
                        self._pause_until = t + MAKE_WAY_WAIT_S
                        self._face(ctx.chair.x, ctx.chair.y)
                return
        if self._blocked_by_chair(t, dt, ctx):
            spot = self._make_way_spot(ctx, t)
            self._stuck_ref = None
            if spot is not None:
                self.make_way_count += 1
                self._set_detour(spot)
                self._making_way = True
                return
        if not self._entered and stop.room:
            here = ctx.world.room_at(self.x, self.y)
            if here is not None and here.name == stop.room:
                self._entered = True
                enter = [ln for ln in stop.lines if ln.when == "enter"]
                if enter:
                    self._pending_lines = enter
        if self._walk_path(stop.point, dt, ctx, s.speed):
            self.speed = 0.0
            # a guide waits for the chair to come close before talking
            if dist <= s.resume_distance + 0.5:
                self._arrived = True
                self._pending_lines = [ln for ln in stop.lines if ln.when == "arrive"]
                self._face(ctx.chair.x, ctx.chair.y)
            else:
                self.activity = "waiting"

    def _seek_view(self, t: float, dt: float, ctx: SimContext) -> bool:
        """The chair asked the guide to stay in view (it has not seen the guide for a while:
        the guide walked on round a door jamb, behind the wall). The guide walks back to
        where it would stand to be seen (:meth:`_front_spot`, chosen when the walk starts
        and again if the chair moved on before the guide got there) and stops as soon as
        one of the chair's lidars sees it (:meth:`_seen_by_chair`) or it gets there; then it
        waits while the chair is farther than ``resume_distance``, as for a chair that fell
        behind. A guide already in sight does not walk; after ``SEEK_VIEW_TIMEOUT_S`` s the
        guide gives up and leads on. True when this step was the seek's (the guide walked).
        """
        s = self.settings
        seen = self._seen_by_chair(ctx)
        walking = self.activity == "seeking view"
        arrived = False
        if walking and not seen and t - self._view_asked_at <= SEEK_VIEW_TIMEOUT_S:
            arrived = self._walk_path(self._view_goal, dt, ctx, s.speed)
            if arrived:
                # the chair moved on meanwhile (the spot may now be under it): pick again
                goal = self._front_spot(ctx)
                if math.hypot(goal[0] - self.x, goal[1] - self.y) > 0.3:
                    self._view_goal, self._path, arrived = goal, None, False
            if not arrived:
                return True
        if seen or arrived or t - self._view_asked_at > SEEK_VIEW_TIMEOUT_S:
            self._view_asked_at = None
            if walking:
                self._path = None
                self.speed = 0.0
            if (seen or arrived) and self._waiting_since is None:
                if self.chair_distance(ctx) > s.resume_distance:
                    self._waiting_since = t
                    self.wait_count += 1
            return walking
        self.view_seeks += 1
        self._path = None
        self._drop_detour()
        self.activity = "seeking view"
        self._view_goal = self._front_spot(ctx)
        self._walk_path(self._view_goal, dt, ctx, s.speed)
        return True

    def _seen_by_chair(self, ctx: SimContext) -> bool:
        """Whether a straight line from one of the chair's lidars to the guide keeps 0.15 m
        from every wall and piece of furniture, so that both legs (0.1 m either side of the
        line) are in sight; other people are not considered. Sampled along the whole line
        (``World.segment_clear``), not like :func:`_in_sight`'s ten samples for spots 1-2 m
        away: the guide may be several metres off, behind a wall thinner than the gaps."""
        lidars = ctx.chair.transform_points(np.array([_FRONT_LIDAR, _REAR_LIDAR]))
        here = np.array([self.x, self.y])
        return any(ctx.world.segment_clear(lidar, here, 0.15) for lidar in lidars)

    def _set_detour(self, spot: tuple[float, float]) -> None:
        """Walk to ``spot`` (map frame, m) before going on; its ``DETOUR_TIMEOUT_S`` clock
        starts now."""
        self._detour = [spot]
        self._path = None
        self._detour_walked = 0.0

    def _drop_detour(self) -> None:
        """Forget the current detour (the guide starts again in front of the chair: a
        make-way step or a turn back from before no longer applies)."""
        self._detour = []
        self._detour_walked = 0.0
        self._making_way = False
        self._stuck_ref = None

    def _give_up_detour(self, t: float) -> None:
        """Drop the current detour (not reached in ``DETOUR_TIMEOUT_S`` s of walking); a
        make-way spot given up on is remembered so the next make-way step goes elsewhere."""
        if self._making_way and self._detour:
            x, y = self._detour[-1]
            self._failed_ways.append((x, y, t))
        self.detour_give_ups += 1
        self._drop_detour()
        self._path = None

    def _blocked_by_chair(self, t: float, dt: float, ctx: SimContext) -> bool:
        """Whether the walking guide has been stuck (its way left to the stop not 0.5 m
        shorter in ``BLOCKED_S`` s of walking; a guide shuffling beside the chair moves but
        gets nowhere) with the chair within 3 m: it stands where the guide's way goes."""
        path = self._path
        if path is None:
            # no way planned yet (a new stop, a detour just reached): no reference to measure
            # progress from. (Taken as 0 m, every leg of 6 s walked with the chair following
            # within 3 m counted as blocked: the care-home tour made way 63 times, eighth pass.)
            self._stuck_ref = None
            self._last_walk_t = t
            return False
        rem = 0.0
        if len(path):
            rem = math.hypot(self.x - path[0][0], self.y - path[0][1])
            if len(path) > 1:
                rem += float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
        ref = self._stuck_ref
        if ref is None or t - self._last_walk_t > 2.5 * dt or ref[2] != self._stop_index:
            ref = self._stuck_ref = (rem, t, self._stop_index)  # walking (again) from here
        self._last_walk_t = t
        if rem < ref[0] - 0.5:
            self._stuck_ref = (rem, t, self._stop_index)
            return False
        return t - ref[1] > BLOCKED_S and self.chair_distance(ctx) < 3.0

    def _make_way_spot(self, ctx: SimContext, t: float = 0.0) -> tuple[float, float] | None:
        """Where a guide blocked by the chair steps to: 2-3.5 m away in a straight, clear
        line, farther from the chair than now (so the chair comes on, out of the way),
        with room to stand (0.5 m from walls) and clear of the other people (a gap of
        ``MAKE_WAY_PEOPLE_GAP`` m at the spot, ``MAKE_WAY_PASS_GAP`` m along the way; not
        within ``MAKE_WAY_FAILED_RADIUS`` m of a spot given up on in the last
        ``MAKE_WAY_FAILED_S`` s at time ``t``); the farthest such spot from the chair.
        All positions in the map frame (m)."""
        ang = np.linspace(0.0, 2 * math.pi, 32, endpoint=False)
        d0 = self.chair_distance(ctx)
        cand = np.vstack(
            [np.column_stack([self.x + r * np.cos(ang), self.y + r * np.sin(ang)])
             for r in (2.0, 2.75, 3.5)]
        )  # fmt: skip
        d_chair = np.hypot(cand[:, 0] - ctx.chair.x, cand[:, 1] - ctx.chair.y)
        ok = (ctx.world.clearance(cand) >= 0.5) & (d_chair >= d0 + 0.8)
        others = [a for a in ctx.agents if a is not self]
        if others:
            oxy = np.array([(a.x, a.y) for a in others])
            orad = np.array([a.body_radius for a in others]) + self.body_radius
            gap = np.hypot(*(cand[:, None, :] - oxy[None, :, :]).transpose(2, 0, 1)) - orad
            ok &= (gap >= MAKE_WAY_PEOPLE_GAP).all(axis=1)
        self._failed_ways = [f for f in self._failed_ways if t - f[2] <= MAKE_WAY_FAILED_S]
        for fx, fy, _ in self._failed_ways:
            ok &= np.hypot(cand[:, 0] - fx, cand[:, 1] - fy) > MAKE_WAY_FAILED_RADIUS
        best = None
        frac = np.linspace(0.0, 1.0, 12)[1:, None]
        for k in np.flatnonzero(ok)[np.argsort(-d_chair[ok], kind="stable")]:
            cx, cy = cand[k]
            line = np.array([self.x, self.y]) + frac * (cand[k] - [self.x, self.y])
            # (0.6 body radii: a guide squeezed against furniture may stand closer)
            if (ctx.world.clearance(line) < 0.6 * self.body_radius).any():
                continue
            if any(ctx.chair_gap(px, py)[0] < self.body_radius for px, py in line):
                continue
            if others:
                gl = np.hypot(*(line[:, None, :] - oxy[None, :, :]).transpose(2, 0, 1)) - orad
                if (gl < MAKE_WAY_PASS_GAP).any():
                    continue
            best = (float(cx), float(cy))
            break
        return best

    def _phase_finish(self, t: float, dt: float, ctx: SimContext) -> None:
        self.activity = "finishing"
        self.speed = 0.0
        self.say(self.settings.finish, t, kind="finish")
        self.finished_speaking = True
        self.phase = "done"
        self._done_at = t

    def _phase_done(self, t: float, dt: float, ctx: SimContext) -> None:
        self.activity = "done"
        self.speed = 0.0

    def done_since(self) -> float | None:
        """When the guide said the finishing line (s), None before."""
        return self._done_at

    def state(self) -> dict:
        d = super().state()
        d.update(phase=self.phase, activity=self.activity, stop=self._stop_index)
        return d

    # ------------------------------------------------------------------ console
    def walk_to(
        self, point: tuple[float, float], lines: list[str] | None = None, target: str = ""
    ) -> None:
        """Send the guide to ``point`` next (the console's ``:walk kitchen``), optionally
        saying ``lines`` on arrival. Starts leading if the guide was done."""
        self.stops.insert(
            self._stop_index, TourStop(point, target, [Line(x) for x in (lines or [])], 0.5)
        )
        self._path = None
        self._arrived = False
        if self.phase in ("done", "finish"):
            self.phase = "lead"


def make_guide(
    name: str,
    pose: Pose2D,
    stops: list[TourStop],
    settings: GuideSettings,
    rng: np.random.Generator,
    **kw,
) -> Guide:
    """A guide with a random gait at ``pose``."""
    return Guide(
        name,
        pose.x,
        pose.y,
        pose.theta,
        gait=Gait.random(rng),
        stops=stops,
        settings=settings,
        **kw,
    )


class SimGuideSource:
    """The guide's speech as an utterance source: ``poll(now)`` returns, once each, the lines
    whose speech has ended by ``now``, as text Utterances (intent "" so the session parses
    them; source "sim"; start/end times of the speech)."""

    def __init__(self, guide: Guide):
        self.guide = guide

    def poll(self, now: float) -> list[Utterance]:
        out = []
        box = self.guide.outbox
        while box and box[0].end <= now + 1e-9:
            line = box.popleft()
            if line.heard.strip():
                out.append(
                    Utterance(
                        text=line.heard,
                        intent="",
                        source="sim",
                        start_time=line.start,
                        end_time=line.end,
                    )
                )
        return out

    def close(self) -> None:
        self.guide.outbox.clear()


class GuidePlugin:
    """Registered in the session as ``("sim.guide", plugin)``: the guide hears the chair."""

    def __init__(self, guide: Guide):
        self.guide = guide

    @hookimpl
    def tourguide_robot_said(self, text: str, time: float, end_time: float) -> None:
        # a person answers once the chair has finished speaking (it does not listen before)
        self.guide.chair_said(text, time, end_time)
