"""The dialog manager: tour and navigation modes (thesis §4.1, §3.5.3, §5.3.4).

It turns parsed utterances and stage events into replies and actions. It never touches the
body: the Session asks it each frame for the ``control_state`` (following, navigating or
still) and calls the matching hook. Everything it says goes through the ``say`` callback.

States (``state``):
  tour mode        ``waiting`` (no guide locked) · ``locked`` (guide seen, not following)
                   · ``following``
  navigation mode  ``idle`` · ``navigating``
A *pending* confirmation or question (``pending``) sits on top of any state: the next yes/no
answers it; any other utterance drops it and is handled afresh (a tagging utterance after a
"no" re-uses the original utterance's time, so the tag still lands where it was said).
"""

from __future__ import annotations

import json
import logging
import math
from collections import deque
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from ..grammars.requests import relation_request
from ..robot.messages import (
    Event,
    EventKind,
    PersonEstimate,
    Pose2D,
    Question,
    SlamState,
    SpatialDescription,
    Tag,
    TrackingResult,
    Utterance,
)
from ..robot.semantic_map import Region, SemanticMap
from . import replies

__all__ = ["DialogManager", "Pending", "TourRecord"]

log = logging.getLogger(__name__)


@dataclass
class Pending:
    """What the dialog waits for an answer to: ``kind`` is one of "tag", "describe",
    "end_tour", "goto", "command" (a low-confidence utterance), "question", "choose"."""

    kind: str
    utterance: Utterance | None = None
    node: int | None = None
    guide: PersonEstimate | None = None
    question: Question | None = None
    region: Region | None = None
    semantic_map: SemanticMap | None = None
    options: list[tuple[Region, SemanticMap]] = field(default_factory=list)
    tried: list[str] = field(default_factory=list)


@dataclass
class TourRecord:
    """Everything the tour has learned so far; saved after every change (nothing is lost)."""

    tags: list[Tag] = field(default_factory=list)
    descriptions: list[SpatialDescription] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        def tag_dict(t: Tag) -> dict[str, Any]:
            d = asdict(t)
            d["pose"] = None if t.pose is None else list(t.pose.as_tuple())
            return d

        def desc_dict(d: SpatialDescription) -> dict[str, Any]:
            out = asdict(d)
            out["pose"] = None if d.pose is None else list(d.pose.as_tuple())
            return out

        return {
            "tags": [tag_dict(t) for t in self.tags],
            "descriptions": [desc_dict(d) for d in self.descriptions],
        }


class DialogManager:
    """The tour/navigation dialog (see the module docstring).

    ``hook`` is the plug-in manager's hook relay; ``say(text)`` speaks; ``config`` is the
    merged configuration. ``bundle_dir`` is where the tour record and map bundle are written.
    """

    def __init__(
        self,
        hook: Any,
        say: Callable[[str], None],
        config: dict[str, Any],
        *,
        on_mode_change: Callable[[str, list[str], list[str]], None] | None = None,
    ) -> None:
        self.hook = hook
        self._say = say
        self.config = config
        dialog_cfg = config.get("dialog", {})
        self.keyword = str(dialog_cfg.get("keyword", "wheelchair"))
        self.min_confidence = float(dialog_cfg.get("min_confidence", 0.5))
        self.answer_timeout = float(dialog_cfg.get("answer_timeout_s", 10.0))
        self.notice_interval = float(dialog_cfg.get("notice_interval_s", 20.0))
        # notices whose kind repeats on its own interval (s) instead of notice_interval
        self._notice_intervals = {
            EventKind.GUIDE_HIDDEN: float(dialog_cfg.get("hidden_notice_interval_s", 5.0))
        }
        self.bundle_dir = Path(dialog_cfg.get("bundle_dir", "runs/map"))
        self.mode = str(dialog_cfg.get("start_mode", "tour"))
        self.state = "waiting" if self.mode == "tour" else "idle"
        self.listening = True
        self.pending: Pending | None = None
        self.record = TourRecord()
        self.semantic_maps: list[SemanticMap] = []
        self.destination: Region | None = None
        self.now = 0.0
        self.pose: Pose2D | None = None
        self.floor = "1"
        self.guide: PersonEstimate | None = None
        self.actions: list[tuple[float, str]] = []
        self._notice_times: dict[EventKind, float] = {}
        self._history: deque[tuple[float, Pose2D, PersonEstimate | None]] = deque(maxlen=4000)
        self._on_mode_change = on_mode_change
        self._utterance_node: int | None = None
        # the pending prompt: the Pending it belongs to, its text, when it was last spoken
        # and whether it has been repeated (see check_pending)
        self._prompted: Pending | None = None
        self._prompt_text = ""
        self._prompt_repeated = False
        self._spoken_until = 0.0

    # ------------------------------------------------------------------ properties
    @property
    def tags(self) -> list[Tag]:
        return self.record.tags

    @property
    def control_state(self) -> str:
        """ "follow", "navigate" or "still": what the Session should command this frame."""
        if self.mode == "tour" and self.state == "following":
            return "follow"
        if self.mode == "navigation" and self.state == "navigating":
            return "navigate"
        return "still"

    @property
    def is_free(self) -> bool:
        """True when nothing is pending, so a question may be asked."""
        return self.pending is None and self.listening

    def say(self, text: str) -> None:
        """Speak ``text``. The first line said after a new ``pending`` is set is its prompt
        (the question or confirmation), repeated by :meth:`check_pending` when unanswered."""
        if self.pending is not None and self.pending is not self._prompted:
            self._prompted, self._prompt_text, self._prompt_repeated = self.pending, text, False
        end = self._say(text)
        self._spoken_until = max(self.now, float(end) if isinstance(end, (int, float)) else 0.0)

    def check_pending(self, now: float) -> None:
        """Repeat an unanswered question or confirmation once, then drop it.

        A pending prompt that gets no answer within ``dialog.answer_timeout_s`` seconds after
        the chair last finished speaking (a notice spoken after the question could have
        drowned the answer) is said again; after a second timeout it is dropped, so the
        dialog is free again (an unanswered question counts as "invalid": nothing learned).
        0 disables the timeout.
        """
        pending = self.pending
        if pending is None or self.answer_timeout <= 0 or pending is not self._prompted:
            return
        if now - self._spoken_until < self.answer_timeout:
            return
        self.now = max(self.now, now)
        if not self._prompt_repeated:
            self._act("repeat prompt")
            text = self._prompt_text
            self.say(text)
            self._prompt_repeated = True
            return
        self.pending = None
        self._prompted = None
        self._act("prompt unanswered")
        if pending.kind == "question" and pending.question is not None:
            self.hook.tourguide_questions_answer(
                question=pending.question, answer="invalid", time=self.now
            )
        else:
            self.say(replies.NEVER_MIND)

    def _act(self, action: str) -> None:
        self.actions.append((self.now, action))
        log.info("action %s at %.2f", action, self.now)

    # ------------------------------------------------------------------ per frame
    def on_frame(
        self, now: float, tracking: TrackingResult | None, slam: SlamState | None, odom_pose: Pose2D
    ) -> None:
        """Keep the context current: time, the chair's pose (map frame when SLAM runs, else the
        odometry frame), the floor and the guide's latest estimate (robot frame)."""
        self.now = now
        self.pose = slam.pose if slam is not None else odom_pose
        if slam is not None:
            self.floor = slam.floor
        self.guide = tracking.guide if tracking is not None else None
        self._history.append((now, self.pose, self.guide))

    def pose_at(self, t: float) -> tuple[Pose2D | None, PersonEstimate | None]:
        """The chair's pose and the guide's estimate at the last frame at or before ``t``."""
        best: tuple[Pose2D | None, PersonEstimate | None] = (self.pose, self.guide)
        for time, pose, guide in reversed(self._history):
            best = (pose, guide)
            if time <= t:
                break
        return best

    # ------------------------------------------------------------------ events
    def handle_event(self, event: Event) -> None:
        """Spoken notices and state changes for stage events."""
        kind = event.kind
        if kind == EventKind.GUIDE_LOST:
            if self.mode == "tour" and self.state in ("locked", "following"):
                self.state = "waiting"
                self._act("stop following (guide lost)")
                self.say(replies.GUIDE_LOST)
            return
        if kind == EventKind.ARRIVED and self.mode == "navigation":
            label = self.destination.label if self.destination else event.data.get("label", "")
            self.state = "idle"
            self._act(f"arrived {label}")
            self.say(replies.arrived(label) if label else "We have arrived.")
            self.destination = None
            return
        if kind == EventKind.NAVIGATION_FAILED and self.mode == "navigation":
            self.state = "idle"
            self._act("navigation failed")
            label = self.destination.label if self.destination else ""
            self.say(event.message or replies.no_way(label))
            self.destination = None
            return
        notice = {
            EventKind.GUIDE_TOO_FAR: replies.SLOW_DOWN,
            EventKind.GUIDE_HIDDEN: replies.STAY_IN_VIEW if self.mode == "tour" else None,
            EventKind.NO_PATH: replies.NO_PATH if self.mode == "tour" else None,
            EventKind.COLLISION_STOP: replies.COLLISION_STOP,
            EventKind.SCAN_TIMEOUT: replies.SCAN_TIMEOUT,
        }.get(kind)
        if notice is None:
            return
        last = self._notice_times.get(kind)
        interval = self._notice_intervals.get(kind, self.notice_interval)
        if last is not None and self.now - last < interval:
            return
        self._notice_times[kind] = self.now
        self.say(notice)

    # ------------------------------------------------------------------ questions
    def maybe_ask(self) -> None:
        """Ask the question plug-in's question when the dialog is free (tour mode only)."""
        if self.mode != "tour" or not self.is_free:
            return
        question = self.hook.tourguide_questions_select(time=self.now, pose=self.pose)
        if question is None:
            return
        self.pending = Pending("question", question=question)
        self._act(f"ask {question.key or question.text}")
        self.say(question.text)

    # ------------------------------------------------------------------ utterances
    def hear(self, utt: Utterance, node: int | None = None) -> None:
        """Handle one parsed utterance (intent and slots set). ``node`` is the SLAM node the
        Session added at the utterance's start (None when no SLAM runs)."""
        self._utterance_node = node
        if not self.listening:
            if utt.intent == "resume_listening":
                self.listening = True
                self.say(replies.RESUMED)
            return
        if self.mode == "navigation":
            self._hear_navigation(utt)
        else:
            self._hear_tour(utt)

    def _answer_value(self, utt: Utterance) -> str | None:
        if utt.intent == "answer":
            return utt.slots.get("value", "invalid")
        return None

    def _low_confidence(self, utt: Utterance) -> bool:
        return utt.intent not in ("none", "answer", "stop") and utt.confidence < self.min_confidence

    def _hear_tour(self, utt: Utterance) -> None:
        answer = self._answer_value(utt)
        if self.pending is not None and answer is not None:
            self._resolve_pending(answer)
            return
        if answer is not None:
            self.say(replies.NOTHING_PENDING)
            return
        if utt.intent == "none":
            self.say(replies.SORRY)
            return
        previous = self.pending
        self.pending = None
        if self._low_confidence(utt) and utt.intent not in ("tag_place", "tag_object", "describe"):
            self.pending = Pending("command", utterance=utt)
            self.say(replies.did_you_say(utt.text))
            return
        self._execute_tour(utt, previous)

    def _execute_tour(self, utt: Utterance, previous: Pending | None = None) -> None:
        intent = utt.intent
        if intent == "init_tracking":
            guide = self.hook.tourguide_tracking_lock_guide(time=self.now)
            if guide is None:
                self.state = "waiting"
                self.say(replies.STAND_IN_FRONT)
            else:
                self.guide = guide
                if self.state != "following":
                    self.state = "locked"
                self._act("guide locked")
                self.say(replies.I_SEE_YOU)
        elif intent == "query_tracking":
            seen = self.hook.tourguide_tracking_guide()
            self.say(replies.YES_I_SEE_YOU if seen is not None else replies.NO_I_DONT_SEE_YOU)
        elif intent == "follow":
            if (
                self.state in ("locked", "following")
                and self.hook.tourguide_tracking_guide() is not None
            ):
                self.state = "following"
                self._act("start following")
                self.say(replies.FOLLOWING)
            else:
                self.state = "waiting"
                self.say(replies.STAND_IN_FRONT)
        elif intent == "stop":
            if self.state == "following":
                self.state = "locked"
            self._act("stop")
            self.say(replies.STOPPED)
        elif intent == "stop_listening":
            self.listening = False
            self.say(replies.STOP_LISTENING)
        elif intent == "resume_listening":
            self.say(replies.RESUMED)
        elif intent in ("tag_place", "tag_object"):
            self._begin_tag(utt, previous)
        elif intent == "describe":
            self._begin_describe(utt, previous)
        elif intent == "end_tour":
            self.pending = Pending("end_tour", utterance=utt)
            self.say(replies.CONFIRM_END_TOUR)
        elif intent == "floor":
            floor = utt.slots.get("floor", "")
            if floor:
                self.floor = floor
                self.hook.tourguide_slam_set_floor(floor=floor, time=utt.start_time)
                self._act(f"floor {floor}")
                self.say(replies.on_floor(floor))
            else:
                self.say(replies.SORRY)
        elif intent == "goto":
            self.say(replies.STILL_ON_TOUR)
        elif intent == "where":
            self.say(replies.where_we_are(self._nearest_tag_label()))
        else:
            self.say(replies.SORRY)

    # -- tagging
    def _begin_tag(self, utt: Utterance, previous: Pending | None) -> None:
        label = utt.slots.get("label", "").strip()
        if not label:
            self.say(replies.SORRY)
            return
        if previous is not None and previous.kind == "tag" and previous.tried:
            # A correction after "no": keep the original time and node.
            node, guide, start = previous.node, previous.guide, previous.utterance.start_time
            utt = Utterance(
                utt.text,
                utt.intent,
                utt.slots,
                utt.confidence,
                utt.source,
                start,
                utt.end_time,
                utt.alternatives,
            )
            tried = previous.tried
        else:
            _, guide = self.pose_at(utt.start_time)
            node = self._utterance_node
            if node is None:
                node = self.hook.tourguide_slam_mark(time=utt.start_time, guide=guide)
            tried = []
        self.pending = Pending("tag", utterance=utt, node=node, guide=guide, tried=tried)
        kind = "object" if utt.intent == "tag_object" else "place"
        self.say(
            replies.confirm_tag(
                label, kind, utt.slots.get("view", "both"), utt.slots.get("pos", "at")
            )
        )

    def _record_tag(self, pending: Pending) -> None:
        utt = pending.utterance
        assert utt is not None
        kind = "object" if utt.intent == "tag_object" else "place"
        view = utt.slots.get("view", "both")
        perspective = view if view in ("guide", "robot", "both") else "both"
        pose = self._tag_pose(pending.node, perspective, utt.start_time, pending.guide)
        tag = Tag(
            label=utt.slots["label"],
            kind=kind,
            perspective=perspective,
            position=utt.slots.get("pos", "at"),
            time=utt.start_time,
            pose=pose,
            node=pending.node,
            floor=self.floor,
        )
        self.record.tags.append(tag)
        self._act(f"tag {kind} {tag.label}")
        self._save_record()
        self.hook.tourguide_event_raised(
            event=Event(
                self.now,
                EventKind.TAG_RECORDED,
                tag.label,
                {
                    "kind": kind,
                    "floor": self.floor,
                    # where the tag lies (map frame, m, rad); None before SLAM gives a pose
                    "pose": None if pose is None else list(pose.as_tuple()),
                },
            )
        )
        self.say(replies.tag_recorded(tag.label, kind))

    def _tag_pose(
        self, node: int | None, perspective: str, t: float, guide: PersonEstimate | None
    ) -> Pose2D | None:
        if node is not None:
            located = self.hook.tourguide_slam_locate(node=node, perspective=perspective)
            if located is not None:
                return located
        robot, guide_then = self.pose_at(t)
        guide = guide or guide_then
        if robot is None:
            return None
        if perspective in ("guide", "both") and guide is not None:
            gx, gy = robot.transform_points([[guide.x, guide.y]])[0]
            return Pose2D(float(gx), float(gy), robot.theta)
        return robot

    # -- descriptions of distant places (seed 000)
    def _begin_describe(self, utt: Utterance, previous: Pending | None) -> None:
        figure = utt.slots.get("figure", "")
        relation = utt.slots.get("relation", "")
        landmark = utt.slots.get("landmark", "")
        if not (figure and relation and landmark):
            self.say(replies.SORRY)
            return
        self.pending = Pending("describe", utterance=utt)
        self.say(replies.confirm_description(figure, relation, landmark))

    def _record_description(self, utt: Utterance) -> None:
        robot, _ = self.pose_at(utt.start_time)
        desc = SpatialDescription(
            figure=utt.slots["figure"],
            relation=utt.slots["relation"],
            landmark=utt.slots["landmark"],
            time=utt.start_time,
            pose=robot,
            text=utt.text,
        )
        self.record.descriptions.append(desc)
        self._save_record()
        self._act(f"describe {desc.figure} {desc.relation} {desc.landmark}")
        self.hook.tourguide_grounding_describe(description=desc)
        self.say(replies.described(desc.figure))

    def _nearest_tag_label(self) -> str | None:
        if self.pose is None:
            return None
        places = [t for t in self.record.tags if t.kind == "place" and t.pose is not None]
        if not places:
            return None
        best = min(places, key=lambda t: math.hypot(t.pose.x - self.pose.x, t.pose.y - self.pose.y))
        return best.label

    # -- answers
    def _resolve_pending(self, answer: str) -> None:
        pending = self.pending
        assert pending is not None
        self.pending = None
        if pending.kind == "question":
            assert pending.question is not None
            self._act(f"answer {answer}")
            self.hook.tourguide_questions_answer(
                question=pending.question, answer=answer, time=self.now
            )
            self.say(replies.THANK_YOU if answer != "invalid" else replies.NEVER_MIND)
            return
        if answer == "invalid":
            self.say(replies.NEVER_MIND)
            return
        if pending.kind == "tag":
            if answer == "yes":
                self._record_tag(pending)
            else:
                self._reask_tag(pending)
        elif pending.kind == "describe":
            if answer == "yes":
                assert pending.utterance is not None
                self._record_description(pending.utterance)
            else:
                self.say(replies.SAY_AGAIN)
        elif pending.kind == "end_tour":
            if answer == "yes":
                self.finish_tour()
            else:
                self.say(replies.CONTINUE_TOUR)
        elif pending.kind == "command":
            if answer == "yes":
                assert pending.utterance is not None
                if self.mode == "tour":
                    self._execute_tour(pending.utterance)
                else:
                    self._execute_navigation(pending.utterance)
            else:
                self.say(replies.SAY_AGAIN)
        elif pending.kind == "goto":
            if answer == "yes":
                self._start_navigation(pending.region, pending.semantic_map)
            else:
                self.say("Okay. Where do you want to go?")
        elif pending.kind == "choose":
            self.say("Okay. Where do you want to go?")

    def _reask_tag(self, pending: Pending) -> None:
        """After "no": offer the recognizer's next-best tagging hypothesis, else ask again."""
        utt = pending.utterance
        assert utt is not None
        tried = pending.tried + [utt.slots.get("label", "")]
        for alt in utt.alternatives:
            label = alt.slots.get("label", "")
            if alt.intent in ("tag_place", "tag_object") and label and label not in tried:
                alt = Utterance(
                    alt.text,
                    alt.intent,
                    alt.slots,
                    alt.confidence,
                    alt.source,
                    utt.start_time,
                    utt.end_time,
                    tuple(a for a in utt.alternatives if a is not alt),
                )
                self.pending = Pending(
                    "tag", utterance=alt, node=pending.node, guide=pending.guide, tried=tried
                )
                kind = "object" if alt.intent == "tag_object" else "place"
                self.say(
                    replies.confirm_tag(
                        label, kind, alt.slots.get("view", "both"), alt.slots.get("pos", "at")
                    )
                )
                return
        self.pending = Pending(
            "tag", utterance=utt, node=pending.node, guide=pending.guide, tried=tried
        )
        self.say(replies.REASK_PLACE if utt.intent == "tag_place" else replies.REASK_OBJECT)

    # ------------------------------------------------------------------ end of tour
    def _save_record(self) -> None:
        try:
            self.bundle_dir.mkdir(parents=True, exist_ok=True)
            path = self.bundle_dir / "tour.json"
            tmp = path.with_suffix(".json.tmp")
            tmp.write_text(json.dumps(self.record.to_json(), indent=1), encoding="utf-8")
            tmp.replace(path)
        except OSError as exc:  # the tour goes on; the failure is logged and spoken once
            log.error("cannot save the tour record in %s: %s", self.bundle_dir, exc)

    def finish_tour(self) -> None:
        """Finalize the map, segment each floor, save the bundle, switch to navigation mode.

        The tour record (tags, descriptions) is saved first; a failing stage is spoken and
        leaves it intact.
        """
        self._act("finish tour")
        self._save_record()
        places = sorted({t.label for t in self.record.tags if t.kind == "place"})
        objects = sorted({t.label for t in self.record.tags if t.kind == "object"})
        try:
            self.semantic_maps = self._build_semantic_maps()
        except Exception as exc:  # a stage failed: keep what was recorded, say why
            log.exception("finishing the tour failed")
            self._save_record()
            self.say(replies.tour_finish_failed(str(exc) or type(exc).__name__))
            self.semantic_maps = []
        self.mode = "navigation"
        self.state = "idle"
        self.hook.tourguide_event_raised(
            event=Event(self.now, EventKind.TOUR_FINISHED, "", {"places": places})
        )
        if self._on_mode_change is not None:
            self._on_mode_change("navigation", places, objects)
        self.say(replies.tour_finished(len(places), len(objects)))

    def _build_semantic_maps(self) -> list[SemanticMap]:
        grids = self.hook.tourguide_slam_finalize(out_dir=self.bundle_dir)
        if not grids:
            return []
        # Tag positions always come from the optimized graph.
        refreshed = []
        for tag in self.record.tags:
            pose = tag.pose
            if tag.node is not None:
                pose = (
                    self.hook.tourguide_slam_locate(node=tag.node, perspective=tag.perspective)
                    or pose
                )
            refreshed.append(replace(tag, pose=pose))
        self.record.tags[:] = refreshed
        self._save_record()
        method = str(self.config.get("segmentation", {}).get("method", "semantic"))
        maps = []
        for floor, grid in grids.items():
            floor_tags = [t for t in refreshed if t.pose is not None and t.floor == floor]
            smap = self.hook.tourguide_segmentation_segment(
                grid=grid, tags=floor_tags, method=method, floor=floor
            )
            if smap is not None:
                maps.append(smap)
        if maps:
            from ..robot import semantic_map as sm

            save = getattr(sm, "save_bundle", None)
            if save is not None:
                save(maps, self.bundle_dir)
        return maps

    # ------------------------------------------------------------------ navigation mode
    def _hear_navigation(self, utt: Utterance) -> None:
        answer = self._answer_value(utt)
        if utt.intent == "stop":
            self.pending = None
            if self.state == "navigating":
                self.hook.tourguide_navigation_cancel(time=self.now)
                self.state = "idle"
                self.destination = None
            self._act("stop")
            self.say(replies.STOPPED)
            return
        if self.pending is not None and answer is not None:
            self._resolve_pending(answer)
            return
        if self.pending is not None and self.pending.kind == "choose" and utt.intent == "floor":
            self._choose_floor(utt.slots.get("floor", ""))
            return
        has_keyword = utt.slots.get("keyword") == "yes"
        if not has_keyword:
            return  # keyword spotting: not addressed to the chair
        if utt.intent in ("none", "answer"):
            self.say(replies.SORRY)
            return
        self.pending = None
        if self._low_confidence(utt):
            self.pending = Pending("command", utterance=utt)
            self.say(replies.did_you_say(utt.text))
            return
        self._execute_navigation(utt)

    def _execute_navigation(self, utt: Utterance) -> None:
        if utt.intent == "goto":
            label = utt.slots.get("label", "")
            if not label and utt.slots.get("relation") and utt.slots.get("landmark"):
                # "the room across from the nurse's station": the resolver grounds it
                label = relation_request(utt.slots["relation"], utt.slots["landmark"])
            found = self.resolve(label)
            if not found:
                self.say(replies.unknown_place(label))
                return
            same_place = len({r.label for r, _ in found}) == 1
            if len(found) > 1 and same_place:
                # the same named place on several floors: ask which one
                options = [f"{article_or(r)} on floor {m.floor}" for r, m in found]
                self.pending = Pending("choose", options=found)
                self.say(replies.which_one(found[0][0].label or label, options))
                return
            # an activity or a type: the resolver's best (the current floor first)
            region, smap = found[0]
            self.pending = Pending("goto", region=region, semantic_map=smap)
            self.say(replies.going_to(region.label or label))
        elif utt.intent == "where":
            label = None
            for smap in self.semantic_maps:
                if self.pose is not None and smap.floor == self.floor:
                    region = smap.region_at(self.pose.x, self.pose.y)
                    if region is not None and region.label:
                        label = region.label
            self.say(replies.where_we_are(label))
        else:
            self.say(replies.SORRY)

    def resolve(self, label: str) -> list[tuple[Region, SemanticMap]]:
        """Regions named ``label`` (or holding an object so named), one per floor: on the
        current floor the nearest, on other floors the first."""
        found = self.hook.tourguide_navigation_resolve(
            request=label, semantic_maps=self.semantic_maps, pose=self.pose, floor=self.floor
        )
        if found is not None:
            return list(found)
        hits: list[tuple[Region, SemanticMap]] = []
        for smap in self.semantic_maps:
            regions = smap.find(label)
            if not regions:
                continue
            if self.pose is not None and smap.floor == self.floor:
                p = self.pose
                regions.sort(key=lambda r: math.hypot(r.centroid[0] - p.x, r.centroid[1] - p.y))
            hits.append((regions[0], smap))
        return hits

    def _choose_floor(self, floor: str) -> None:
        """The answer to "which one ... on floor 1 or floor 2?"."""
        pending = self.pending
        assert pending is not None
        for region, smap in pending.options:
            if smap.floor == floor:
                self.pending = Pending("goto", region=region, semantic_map=smap)
                self.say(replies.going_to(f"{region.label} on floor {floor}"))
                return
        floors = " or ".join(sorted({m.floor for _, m in pending.options}))
        self.say(f"Sorry, it is on floor {floors}. Which floor?")

    def _start_navigation(self, region: Region | None, smap: SemanticMap | None) -> None:
        if region is None or smap is None:
            return
        started = self.hook.tourguide_navigation_start(
            destination=region, semantic_map=smap, time=self.now
        )
        if started is None:
            self.say(replies.NO_NAVIGATION)
            return
        if started is not True:
            reason = started if isinstance(started, str) and started else ""
            self.say(replies.no_way(region.label, reason))
            return
        self.destination = region
        self.state = "navigating"
        self._act(f"navigate {region.label}")
        self.say(replies.on_my_way(region.label))


def article_or(region: Region) -> str:
    return replies.article(region.label) if region.label else f"region {region.id}"
