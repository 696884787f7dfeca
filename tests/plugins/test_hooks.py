"""How the Session and dialog manager use each hook, with small plug-ins standing in for stages.

Every hook in tourguide.plugins.hookspecs is exercised here (the meta-test in
test_hook_docs.py checks that each has a test and a docs/plugins.md entry).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.dialog.session import Session
from tourguide.plugins import hookimpl
from tourguide.plugins.manager import DEFAULT_PLUGINS, PluginError, make_plugin_manager
from tourguide.robot.body import TextBody
from tourguide.robot.mapio import OccupancyGrid
from tourguide.robot.messages import (
    ControlOutput,
    Event,
    EventKind,
    PersonEstimate,
    Pose2D,
    Question,
    SlamState,
    TrackingResult,
    Utterance,
    VelocityCommand,
)
from tourguide.robot.semantic_map import Region, SemanticMap


def utt(intent: str, **slots: str) -> Utterance:
    return Utterance(intent.replace("_", " "), intent=intent, slots=slots)


def make_session(tmp_path: Path, *plugins: object, mode: str = "tour") -> Session:
    config = default_config()
    config["plugins"]["autoload"] = False
    config["plugins"]["disable"] = list(DEFAULT_PLUGINS)  # only the stand-ins below answer
    config["dialog"]["bundle_dir"] = str(tmp_path / "map")
    config["dialog"]["start_mode"] = mode
    return Session(config, TextBody(), extra_plugins=[(f"p{i}", p) for i, p in enumerate(plugins)])


class Guide:
    """A tracker that always sees one person 1.5 m ahead."""

    def __init__(self) -> None:
        self.locked = False
        self.person = PersonEstimate(7, 0.0, 1.5, 0.0)

    @hookimpl
    def tourguide_tracking_update(self, frame):
        guide = self.person if self.locked else None
        return TrackingResult(frame.time, (self.person,), guide, ("scan-without-legs",))

    @hookimpl
    def tourguide_tracking_lock_guide(self, time):
        self.locked = True
        return self.person

    @hookimpl
    def tourguide_tracking_guide(self):
        return self.person if self.locked else None


def test_session_start_and_end_reach_every_plugin(tmp_path):
    seen = {}

    class P:
        @hookimpl
        def tourguide_session_start(self, config, clock, rng, body):
            seen["start"] = (
                config["loop"]["rate_hz"],
                isinstance(rng, np.random.Generator),
                body.name,
            )

        @hookimpl
        def tourguide_session_end(self):
            seen["end"] = True

    s = make_session(tmp_path, P())
    s.close()
    assert seen == {"start": (40.0, True, "text"), "end": True}


def test_tracking_update_scans_go_to_slam_update_and_pose_to_dialog(tmp_path):
    got = {}

    class Slam:
        @hookimpl
        def tourguide_slam_update(self, frame, tracking):
            got["scans"] = tracking.scans_without_guide
            return SlamState(frame.time, Pose2D(3.0, 4.0, 0.5), None, "2")

    s = make_session(tmp_path, Guide(), Slam())
    s.step()
    assert got["scans"] == ("scan-without-legs",)
    assert s.dialog.pose == Pose2D(3.0, 4.0, 0.5) and s.dialog.floor == "2"


def test_tracking_lock_guide_and_tracking_guide_answer_the_guide(tmp_path):
    s = make_session(tmp_path, Guide())
    s.hear(utt("query_tracking"))
    s.hear(utt("init_tracking"))
    s.hear(utt("query_tracking"))
    s.step()
    assert s.robot_lines() == ["No, I can't see you.", "I see you.", "Yes, I see you."]
    assert s.dialog.state == "locked"


def test_following_command_is_sent_only_while_following(tmp_path):
    class Follower:
        @hookimpl
        def tourguide_following_command(self, frame, tracking):
            assert tracking.guide is not None
            return ControlOutput(
                VelocityCommand(0.7, 0.1, "follow"), (Event(frame.time, EventKind.GUIDE_TOO_FAR),)
            )

    s = make_session(tmp_path, Guide(), Follower())
    s.hear(utt("init_tracking"))
    s.step()
    assert s.body.last_command.is_stop
    s.hear(utt("follow"))
    s.step()
    assert s.body.last_command == VelocityCommand(0.7, 0.1, "follow")
    assert "Please slow down." in s.robot_lines()


def test_slam_mark_at_utterance_start_and_slam_locate_place_the_tag(tmp_path):
    calls = []

    class Slam:
        @hookimpl
        def tourguide_slam_mark(self, time, guide):
            calls.append(("mark", time, guide.id if guide else None))
            return 42

        @hookimpl
        def tourguide_slam_locate(self, node, perspective):
            calls.append(("locate", node, perspective))
            return Pose2D(5.0, 6.0, 0.0)

    s = make_session(tmp_path, Guide(), Slam())
    s.hear(utt("init_tracking"))
    s.advance(0.5)
    said = Utterance(
        "we are in the kitchen",
        "tag_place",
        {"label": "kitchen", "view": "both", "pos": "at"},
        start_time=0.3,
        end_time=0.4,
    )
    s.hear(said)
    s.step()
    s.hear(utt("answer", value="yes"))
    s.step()
    assert ("mark", 0.3, 7) in calls and ("locate", 42, "both") in calls
    tag = s.dialog.tags[0]
    assert (tag.label, tag.node, tag.pose) == ("kitchen", 42, Pose2D(5.0, 6.0, 0.0))
    assert (tmp_path / "map" / "tour.json").exists(), "the tour record is saved at once"


def test_slam_set_floor_is_broadcast(tmp_path):
    floors = []

    class A:
        @hookimpl
        def tourguide_slam_set_floor(self, floor, time):
            floors.append(("a", floor, time))

    class B:
        @hookimpl
        def tourguide_slam_set_floor(self, floor, time):
            floors.append(("b", floor, time))

    s = make_session(tmp_path, A(), B())
    s.hook.tourguide_slam_set_floor(floor="2", time=1.0)
    assert sorted(floors) == [("a", "2", 1.0), ("b", "2", 1.0)]


def _grid() -> OccupancyGrid:
    data = np.zeros((40, 40))
    return OccupancyGrid(data, 0.1, Pose2D(-2.0, -2.0, 0.0))


def test_slam_finalize_and_segmentation_segment_build_the_semantic_map(tmp_path):
    class Slam:
        @hookimpl
        def tourguide_slam_finalize(self, out_dir):
            assert Path(out_dir) == tmp_path / "map"
            return {"1": _grid()}

        @hookimpl
        def tourguide_slam_grid(self, floor):
            return _grid()

    class Seg:
        @hookimpl
        def tourguide_segmentation_segment(self, grid, tags, method, floor):
            labels = np.ones(grid.shape, dtype=int)
            return SemanticMap(grid, labels, [Region(1, tags[0].label, centroid=(0.0, 0.0))], floor)

    s = make_session(tmp_path, Guide(), Slam(), Seg())
    assert s.hook.tourguide_slam_grid(floor=None).shape == (40, 40)
    s.hear(utt("tag_place", label="kitchen"))
    s.hear(utt("answer", value="yes"))
    s.hear(utt("end_tour"))
    s.hear(utt("answer", value="yes"))
    s.step()
    assert s.dialog.mode == "navigation"
    assert [r.label for r in s.dialog.semantic_maps[0].regions] == ["kitchen"]


def test_a_failing_stage_at_the_end_of_the_tour_keeps_the_tags(tmp_path):
    class Broken:
        @hookimpl
        def tourguide_slam_finalize(self, out_dir):
            raise RuntimeError("optimizer diverged")

    s = make_session(tmp_path, Guide(), Broken())
    for u in (
        utt("tag_place", label="kitchen"),
        utt("answer", value="yes"),
        utt("end_tour"),
        utt("answer", value="yes"),
    ):
        s.hear(u)
    s.step()
    assert any("optimizer diverged" in line for line in s.robot_lines())
    assert "kitchen" in (tmp_path / "map" / "tour.json").read_text()


def test_grounding_describe_gets_the_confirmed_description(tmp_path):
    got = []

    class Grounding:
        @hookimpl
        def tourguide_grounding_describe(self, description):
            got.append(description)
            return len(got)

        @hookimpl
        def tourguide_grounding_distribution(self, description_id):
            return {1: 0.75, 2: 0.25} if description_id == 1 else None

    s = make_session(tmp_path, Guide(), Grounding())
    s.hear(utt("describe", figure="lounge", relation="down", landmark="hallway"))
    s.hear(utt("answer", value="yes"))
    s.step()
    assert [(d.figure, d.relation, d.landmark) for d in got] == [("lounge", "down", "hallway")]
    assert s.hook.tourguide_grounding_distribution(description_id=1) == {1: 0.75, 2: 0.25}


def test_questions_are_asked_when_free_and_answers_routed_back(tmp_path):
    answers = []

    class Questions:
        asked = 0

        @hookimpl
        def tourguide_questions_select(self, time, pose):
            if self.asked:
                return None
            self.asked += 1
            return Question("Is the lounge behind me?", "lounge", "behind", "robot", 1, "q1")

        @hookimpl
        def tourguide_questions_answer(self, question, answer, time):
            answers.append((question.key, answer))

    s = make_session(tmp_path, Guide(), Questions())
    s.step()
    assert s.robot_lines() == ["Is the lounge behind me?"]
    s.hear(utt("answer", value="no"))
    s.step()
    assert answers == [("q1", "no")]


def test_no_question_during_a_tagging_confirmation(tmp_path):
    class Questions:
        @hookimpl
        def tourguide_questions_select(self, time, pose):
            return Question("Is the lounge behind me?")

    s = make_session(tmp_path, Guide(), Questions())
    s.hear(utt("tag_place", label="kitchen"))
    s.advance(3.0)
    assert s.robot_lines() == ["Did you say we are in the kitchen?"]


def test_navigation_start_command_cancel(tmp_path):
    log = []

    class Nav:
        @hookimpl
        def tourguide_navigation_start(self, destination, semantic_map, time):
            log.append(("start", destination.label))
            return True

        @hookimpl
        def tourguide_navigation_command(self, frame, tracking):
            return ControlOutput(VelocityCommand(0.5, 0.0, "nav"))

        @hookimpl
        def tourguide_navigation_cancel(self, time):
            log.append(("cancel",))

    s = make_session(tmp_path, Nav(), mode="navigation")
    grid = _grid()
    s.dialog.semantic_maps = [
        SemanticMap(grid, np.ones(grid.shape, int), [Region(1, "lounge", centroid=(0.0, 0.0))])
    ]
    s.hear(utt("goto", label="lounge", keyword="yes"))
    s.hear(utt("answer", value="yes"))
    s.step()
    assert s.body.last_command.v == 0.5
    s.hear(utt("stop"))
    s.step()
    assert log == [("start", "lounge"), ("cancel",)] and s.body.last_command.is_stop


def test_observer_hooks_see_utterances_speech_and_events(tmp_path):
    seen = []

    class Observer:
        @hookimpl
        def tourguide_utterance_heard(self, utterance):
            seen.append(("heard", utterance.intent))

        @hookimpl
        def tourguide_robot_said(self, text, time, end_time):
            assert end_time > time
            seen.append(("said", text))

        @hookimpl
        def tourguide_event_raised(self, event):
            seen.append(("event", event.kind.value))

    class Loser(Guide):
        @hookimpl
        def tourguide_tracking_update(self, frame):
            return TrackingResult(frame.time, events=(Event(frame.time, EventKind.GUIDE_LOST),))

    s = make_session(tmp_path, Loser(), Observer())
    s.hear(utt("init_tracking"))
    s.step()
    assert ("heard", "init_tracking") in seen and ("said", "I see you.") in seen
    assert ("event", "guide_lost") in seen


def test_an_implementation_without_a_spec_is_rejected():
    class Typo:
        @hookimpl
        def tourguide_tracking_updte(self, frame):
            return None

    config = default_config()
    config["plugins"]["autoload"] = False
    with pytest.raises(PluginError, match="tourguide_tracking_updte"):
        make_plugin_manager(config, extra=[("typo", Typo())])


def test_disabled_plugins_are_not_registered():
    config = default_config()
    config["plugins"]["autoload"] = False
    config["plugins"]["disable"] = ["mine"]
    pm = make_plugin_manager(config, extra=[("mine", Guide())])
    assert pm.get_plugin("mine") is None


def test_autoload_can_be_turned_off_by_the_environment(monkeypatch):
    import tourguide.plugins.manager as manager

    called = []
    monkeypatch.setattr(
        manager.pluggy.PluginManager,
        "load_setuptools_entrypoints",
        lambda self, group: called.append(group),
    )
    config = default_config()
    monkeypatch.setenv(manager.AUTOLOAD_ENV, "1")
    manager.make_plugin_manager(config)
    assert called == []
    monkeypatch.setenv(manager.AUTOLOAD_ENV, "0")
    manager.make_plugin_manager(config)
    assert called == ["tourguide"]


def test_frame_processed_observes_every_frame_after_tracking_and_slam(tmp_path):
    seen = []

    class Slam:
        @hookimpl
        def tourguide_slam_update(self, frame, tracking):
            return SlamState(frame.time, Pose2D(frame.time, 0.0, 0.0))

    class Observer:
        @hookimpl
        def tourguide_frame_processed(self, frame, tracking, slam):
            seen.append((frame.time, tracking.guide is not None, slam.pose.x))

    s = make_session(tmp_path, Guide(), Slam(), Observer())
    s.step()
    s.hear(utt("init_tracking"))
    s.step()
    s.step()
    assert [t for t, _, _ in seen] == [x for _, _, x in seen] and len(seen) == 3
    assert [g for _, g, _ in seen] == [False, False, True]  # locked while handling frame 2


def test_navigation_resolve_answers_requests_and_none_falls_back_to_labels(tmp_path):
    grid = _grid()
    smap = SemanticMap(
        grid,
        np.ones(grid.shape, int),
        [Region(1, "lounge", centroid=(0.0, 0.0)), Region(2, "kitchen")],
    )

    class Resolver:
        @hookimpl
        def tourguide_navigation_resolve(self, request, semantic_maps, pose, floor):
            if request == "watch television":
                return [(semantic_maps[0].regions[0], semantic_maps[0])]
            return None

    s = make_session(tmp_path, Resolver(), mode="navigation")
    s.dialog.semantic_maps = [smap]
    assert [r.label for r, _ in s.dialog.resolve("watch television")] == ["lounge"]
    assert [r.label for r, _ in s.dialog.resolve("kitchen")] == ["kitchen"]  # fallback: labels


def test_navigation_set_pose_gets_the_last_tour_pose_and_start_reasons_are_spoken(tmp_path):
    poses = []

    class Slam:
        @hookimpl
        def tourguide_slam_update(self, frame, tracking):
            return SlamState(frame.time, Pose2D(2.0, 3.0, 0.1), None, "1")

        @hookimpl
        def tourguide_slam_finalize(self, out_dir):
            return {"1": _grid()}

    class Seg:
        @hookimpl
        def tourguide_segmentation_segment(self, grid, tags, method, floor):
            return SemanticMap(grid, np.ones(grid.shape, int), [Region(1, "lounge")], floor)

    class Nav:
        @hookimpl
        def tourguide_navigation_set_pose(self, pose, floor, time):
            poses.append((pose, floor))

        @hookimpl
        def tourguide_navigation_start(self, destination, semantic_map, time):
            return "the goal is inside an obstacle"

    s = make_session(tmp_path, Slam(), Seg(), Nav())
    s.step()
    s.hear(utt("end_tour"))
    s.hear(utt("answer", value="yes"))
    s.step()
    assert poses == [(Pose2D(2.0, 3.0, 0.1), "1")]
    s.hear(utt("goto", label="lounge", keyword="yes"))
    s.hear(utt("answer", value="yes"))
    s.step()
    assert s.robot_lines()[-1] == "I can't go to the lounge: the goal is inside an obstacle."
    assert s.dialog.state == "idle"


def test_each_floor_is_segmented_with_its_own_tags(tmp_path):
    seen = {}

    class Slam:
        @hookimpl
        def tourguide_slam_finalize(self, out_dir):
            return {"1": _grid(), "2": _grid()}

    class Seg:
        @hookimpl
        def tourguide_segmentation_segment(self, grid, tags, method, floor):
            seen[floor] = [t.label for t in tags]
            return None

    s = make_session(tmp_path, Guide(), Slam(), Seg())
    for u in (
        utt("tag_place", label="kitchen"),
        utt("answer", value="yes"),
        utt("floor", floor="2"),
        utt("tag_place", label="lounge"),
        utt("answer", value="yes"),
        utt("end_tour"),
        utt("answer", value="yes"),
    ):
        s.hear(u)
    s.step()
    assert seen == {"1": ["kitchen"], "2": ["lounge"]}
    assert [t.floor for t in s.dialog.tags] == ["1", "2"]
