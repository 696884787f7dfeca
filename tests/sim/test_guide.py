"""The guide: waiting for a chair that falls behind, hearing the chair, truthful answers,
speech timing and the recognition-error model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.robot.messages import Pose2D
from tourguide.sim.body import SimBody, SimSettings
from tourguide.sim.guide import (
    GuidePlugin,
    GuideSettings,
    Line,
    NoisyAnswers,
    RecognitionErrors,
    SimGuideSource,
    TourStop,
    TruthfulAnswers,
    make_guide,
)
from tourguide.sim.people import SimContext


def make(world, stops, **settings):
    rng = np.random.default_rng(1)
    s = GuideSettings(listen=False, **settings)
    guide = make_guide("guide", Pose2D(5.0, 5.0, math.pi), stops, s, rng)
    body = SimBody(world, rng, SimSettings(), agents=[guide], pose=Pose2D(3.0, 5.0, 0.0))
    return body, guide


def test_guide_waits_when_the_chair_falls_behind_and_resumes(two_rooms):
    stops = [
        TourStop(
            two_rooms.rooms["lounge"].goal, "lounge", [Line("this is the lounge")], room="lounge"
        )
    ]
    body, guide = make(two_rooms, stops)
    gaps = []
    for _ in range(40 * 20):  # the chair never moves
        body.read()
        gaps.append(math.hypot(guide.x - body.pose.x, guide.y - body.pose.y))
    assert guide.wait_count == 1 and guide.activity == "waiting"
    assert 3.9 < max(gaps) < 4.3  # waited about 4 m ahead
    assert guide._stop_index == 0  # never got to the lounge
    # the chair catches up: the guide walks on and reaches the stop
    body.pose = Pose2D(guide.x - 2.0, guide.y, 0.0)
    for _ in range(40 * 3):
        body.read()
        body.pose = Pose2D(guide.x - 2.0, guide.y, 0.0)  # a perfect follower 2 m behind
    assert guide.activity != "waiting"
    assert guide.wait_time > 10.0


def test_guide_walks_back_in_front_when_lost(two_rooms):
    stops = [TourStop(two_rooms.rooms["lounge"].goal, "lounge", [Line("this is the lounge")])]
    body, guide = make(two_rooms, stops, lost_timeout=5.0)
    for _ in range(40 * 30):
        body.read()
    said = [s.intended for s in guide.said]
    assert said.count("I am in front of you") >= 2  # announced again after being lost


def test_guide_speech_reaches_the_source_when_it_ends(two_rooms):
    stops = [TourStop((6.0, 5.0), "", [Line("we are now in the kitchen")], pause=0.5)]
    body, guide = make(two_rooms, stops, start_in_front=False)
    src = SimGuideSource(guide)
    heard = []
    for _ in range(40 * 15):
        f = body.read()
        body.pose = Pose2D(guide.x - 2.0, guide.y, 0.0)
        heard += src.poll(f.time)
    texts = [u.text for u in heard]
    assert texts[:3] == ["I am in front of you", "follow me", "we are now in the kitchen"]
    assert texts[-1] == "we are done with the tour"
    for u in heard:
        assert u.intent == "" and u.source == "sim" and u.end_time > u.start_time


def test_guide_hears_the_chair_and_answers_truthfully(two_rooms):
    stops = [TourStop((6.0, 5.0), "", [Line("we are now in the kitchen")])]
    body, guide = make(two_rooms, stops, start_in_front=False)
    guide.settings.listen = True
    plugin = GuidePlugin(guide)
    for _ in range(40 * 2):
        body.read()
    assert guide.phase == "announce"
    plugin.tourguide_robot_said("I see you.", body.time, body.time + 0.8)
    for _ in range(40 * 8):
        body.read()
        body.pose = Pose2D(guide.x - 2.0, guide.y, 0.0)
    assert any(s.intended == "we are now in the kitchen" for s in guide.said)
    plugin.tourguide_robot_said("Did you say we are in the kitchen?", body.time, body.time + 2.0)
    plugin.tourguide_robot_said("Did you say we are in the lounge?", body.time, body.time + 2.0)
    for _ in range(40 * 5):
        body.read()
    answers = [s.intended for s in guide.said if s.kind == "answer"]
    assert answers == ["yes", "no"]


def test_spatial_answers_come_from_ground_truth(two_rooms):
    rng = np.random.default_rng(0)
    guide = make_guide("g", Pose2D(5.0, 5.0, 0.0), [], GuideSettings(), rng)  # facing +x
    ctx = SimContext(two_rooms, Pose2D(3.0, 5.0, 0.0), 0.9, [guide], rng)
    truth = TruthfulAnswers()
    assert truth.answer("Is the lounge in front of me?", guide, ctx) == "yes"
    assert truth.answer("Is the lounge behind me?", guide, ctx) == "no"
    assert truth.answer("Are we in the kitchen?", guide, ctx) == "yes"
    noisy = NoisyAnswers(truth, 1.0, rng)
    assert noisy.answer("Is the lounge behind me?", guide, ctx) == "yes"


def test_recognition_errors_follow_their_rates():
    rng = np.random.default_rng(0)
    model = RecognitionErrors(substitution=0.1, deletion=0.05, vocabulary=("banana",))
    words = "we are now in the kitchen near the big fridge".split() * 200
    out = model.apply(" ".join(words), rng).split()
    deleted = len(words) - len(out)
    assert 0.03 < deleted / len(words) < 0.07
    assert 0.07 < out.count("banana") / len(words) < 0.13
    assert RecognitionErrors().apply("follow me", rng) == "follow me"


def test_guide_answers_after_the_chair_has_finished_talking(two_rooms):
    """A notice right after the question: the answer waits for the notice's end (it used to
    come 0.8 s after the question, during the notice, and the half-duplex chair lost it)."""
    stops = [TourStop((6.0, 5.0), "", [Line("we are now in the kitchen")], pause=30.0)]
    body, guide = make(two_rooms, stops, start_in_front=False)
    guide.settings.listen = True
    plugin = GuidePlugin(guide)
    for _ in range(40 * 2):
        body.read()
    plugin.tourguide_robot_said("I see you.", body.time, body.time + 0.8)
    for _ in range(40 * 8):
        body.read()
        body.pose = Pose2D(guide.x - 2.0, guide.y, 0.0)
    assert guide._arrived and guide.activity == "dwelling"
    t0 = body.time
    plugin.tourguide_robot_said("Did you say we are in the kitchen?", t0, t0 + 2.0)
    plugin.tourguide_robot_said("Okay, I will remember the kitchen.", t0 + 2.0, t0 + 5.0)
    for _ in range(40 * 8):
        body.read()
    (answer,) = [s for s in guide.said if s.kind == "answer"]
    assert answer.intended == "yes"
    assert answer.start >= t0 + 5.0 + guide.settings.reply_delay - 1e-6
    assert answer.start < t0 + 5.0 + guide.settings.reply_delay + 0.1  # and not much later


def test_guide_does_not_start_a_line_while_the_chair_talks(two_rooms):
    stops = [TourStop((6.0, 5.0), "", [Line("we are now in the kitchen")], pause=0.5)]
    body, guide = make(two_rooms, stops, start_in_front=False)
    guide.settings.listen = True
    plugin = GuidePlugin(guide)
    for _ in range(40 * 2):
        body.read()
    # the chair acknowledges and goes on talking: "follow me" waits for it to finish
    t0 = body.time
    plugin.tourguide_robot_said("I see you.", t0, t0 + 0.8)
    plugin.tourguide_robot_said("Please say follow me when you are ready.", t0 + 0.8, t0 + 4.0)
    for _ in range(40 * 6):
        body.read()
    follow = [s for s in guide.said if s.kind == "follow"]
    assert follow and follow[0].start >= t0 + 4.0 + guide.settings.turn_gap - 1e-6


def test_guide_blocked_by_the_chair_in_a_door_steps_aside(two_rooms):
    """The chair stands in the door the guide must go back through (the care-home tour's
    chapel): the guide does not shuffle against it for ever but steps away from it, to a
    clear spot, and waits there for the chair to come in."""
    from tourguide.sim.guide import BLOCKED_S

    stops = [TourStop((5.0, 5.0), "", [Line("we are now in the kitchen")])]
    rng = np.random.default_rng(1)
    s = GuideSettings(listen=False, start_in_front=False)
    guide = make_guide("guide", Pose2D(12.3, 5.0, math.pi), stops, s, rng)
    chair = Pose2D(10.0, 4.75, math.pi / 2)  # across the 1.4 m door: 0.15 m each side
    body = SimBody(two_rooms, rng, SimSettings(), agents=[guide], pose=chair)
    d0 = math.hypot(guide.x - chair.x, guide.y - chair.y)
    far = []
    for _ in range(int(40 * (BLOCKED_S + 8))):
        body.read()
        far.append(math.hypot(guide.x - chair.x, guide.y - chair.y))
    assert guide.make_way_count >= 1
    assert max(far) > d0 + 0.7  # it stepped away from the chair
    assert guide.x > 10.6  # still on the lounge side: it never walked through the chair
    assert not body.people_contacts and not body.collisions


def test_guide_stands_where_the_chair_can_see_it(two_rooms):
    """Straight ahead of the chair lies behind a wall (the office tour's restroom: the
    guide announced from the hallway, unseen, for 15 minutes): the guide picks a spot 1.2-2.2
    m away in sight of the front lidar instead."""
    rng = np.random.default_rng(0)
    guide = make_guide("g", Pose2D(3.0, 3.0, 0.0), [], GuideSettings(), rng)
    chair = Pose2D(8.6, 6.3, 0.0)  # facing the wall x = 10 above the door (y 4.3-5.7)
    ctx = SimContext(two_rooms, chair, 0.9, [guide], rng, (-0.3, 0.8, 0.35))
    spot = np.array(guide._front_spot(ctx))
    d = float(np.hypot(*(spot - [chair.x, chair.y])))
    assert 1.2 - 1e-6 <= d <= 2.2 + 1e-6
    assert two_rooms.clearance(spot[None])[0] >= 0.3
    lidar = np.array([chair.x + 0.75, chair.y])
    line = lidar + np.linspace(0, 1, 50)[:, None] * (spot - lidar)
    assert (two_rooms.clearance(line) > 0.05).all()  # no wall between the lidar and the guide
    # with the view clear, straight ahead it is
    open_chair = Pose2D(3.0, 5.0, 0.0)
    ctx = SimContext(two_rooms, open_chair, 0.9, [guide], rng, (-0.3, 0.8, 0.35))
    assert guide._front_spot(ctx) == pytest.approx((4.9, 5.0), abs=1e-9)


def test_guide_goes_round_the_other_side_to_get_in_front():
    """The office tour's stall: the chair stands near a hallway's wall, the guide behind it
    on that (too narrow) side. The guide used to give up after 20 s and announce from
    behind, where the chair cannot see it, for ever; it goes round the other side."""
    from tourguide.robot.mapio import OccupancyGrid
    from tourguide.sim.world import World

    res = 0.05
    data = np.ones((int(4.5 / res), int(22 / res)))
    data[int(1 / res) : int(3.5 / res), int(1 / res) : int(21 / res)] = 0.0  # y 0..2.5
    hall = World("hall", OccupancyGrid(data, res, Pose2D(-1.0, -1.0, 0.0)), start=Pose2D(5, 1, 0))
    rng = np.random.default_rng(1)
    stops = [TourStop((15.0, 1.25), "", [Line("we are in the hallway")])]
    guide = make_guide("guide", Pose2D(8.6, 2.2, 0.0), stops, GuideSettings(listen=False), rng)
    chair = Pose2D(10.0, 1.6, 0.3)
    body = SimBody(hall, rng, SimSettings(), agents=[guide], pose=chair)
    for _ in range(40 * 40):
        body.read()
        if guide.phase != "approach":
            break
    assert guide.phase == "announce"
    local = chair.inverse_transform_points(np.array([[guide.x, guide.y]]))[0]
    assert local[0] > 1.2 and abs(local[1]) < 0.6  # in front of the chair
    assert not body.people_contacts


def test_guide_behind_a_chair_at_a_door_stands_on_its_own_side(two_rooms):
    """The office tour's stall at david's office: the chair's nose is in a door, the guide
    behind it. Straight ahead (through the door, in sight) cannot be reached past the chair;
    the guide used to aim there and announce from behind the chair for ever. It picks a
    spot in its own room within the front lidar's view instead."""
    rng = np.random.default_rng(0)
    guide = make_guide("g", Pose2D(8.3, 4.4, 0.0), [], GuideSettings(), rng)
    chair = Pose2D(9.2, 4.6, 0.5)  # facing the 1.4 m door (x = 10, y 4.3-5.7) at an angle
    ctx = SimContext(two_rooms, chair, 0.9, [guide], rng, (-0.3, 0.8, 0.35))
    spot = guide._front_spot(ctx)
    assert two_rooms.room_at(*spot).name == "kitchen"
    local = chair.inverse_transform_points(np.array([spot]))[0]
    assert local[0] > 0.5 and abs(math.atan2(local[1], local[0])) <= 1.0 + 1e-6  # ahead of it


def _office_jam(extra=None):
    """The office tour's jam (default seed, 0.8 m/s pace, t = 1112 s, seventh pass) in a
    small plan: the chair stands in a 2.5 m hallway facing the guide 1.17 m ahead-left of
    it (the intermediate zone: it only turns to face the guide); the guide's way to its stop
    (john's office, through a door behind the chair) passes the chair's left side; another
    wheelchair, 0.97 m from the chair's corner, pushes west past both (``extra`` replaces
    it). Positions as traced (map frame, m)."""
    from tourguide.sim.floorplan import FloorPlan
    from tourguide.sim.people import OtherWheelchair

    plan = FloorPlan(34, 20, name="hall_jam")
    plan.corridor("hallway", (8, 12, 34, 14.5))
    plan.room("lab", (8, 6, 22, 12))
    plan.room("john's office", (14, 14.5, 18, 20), type="office")
    plan.door((16, 14.5), vertical=False, width=1.3)
    plan.door((15, 12), vertical=False, width=1.6)
    world = plan.to_world(start=(18.66, 12.98, -0.21))
    rng = np.random.default_rng(1)
    office = world.rooms["john's office"]
    stops = [TourStop(office.goal, office.name, [Line("this is john's office")], room=office.name)]
    guide = make_guide(
        "guide", Pose2D(19.815, 13.165, math.pi), stops, GuideSettings(listen=False), rng
    )
    other = extra or OtherWheelchair("wheelchair", 20.34, 14.08, math.pi, goals=[(11.73, 12.53)])
    chair = Pose2D(18.66, 12.98, -0.21)
    body = SimBody(world, rng, SimSettings(), agents=[guide, other], pose=chair)
    guide.phase = "lead"
    return body, guide, other


def test_make_way_spot_keeps_clear_of_other_people():
    """The jam's make-way step went east straight through the other wheelchair (a spot
    the guide could never reach); spots and the walk to them keep clear of other people."""
    from tourguide.sim.guide import MAKE_WAY_PASS_GAP, MAKE_WAY_PEOPLE_GAP

    body, guide, other = _office_jam()
    ctx = SimContext(body.world, body.pose, body._fp_radius, body.agents, body.rng, body._fp_rect)
    spot = guide._make_way_spot(ctx, 0.0)
    assert spot is not None
    reach = guide.body_radius + other.body_radius
    assert math.hypot(spot[0] - other.x, spot[1] - other.y) - reach >= MAKE_WAY_PEOPLE_GAP
    line = np.linspace((guide.x, guide.y), spot, 50)
    assert (
        np.hypot(line[:, 0] - other.x, line[:, 1] - other.y) - reach >= MAKE_WAY_PASS_GAP - 1e-3
    ).all()
    # a spot given up on is not chosen again (nor one within a metre of it) for a while
    guide._failed_ways = [(spot[0], spot[1], 0.0)]
    again = guide._make_way_spot(ctx, 1.0)
    assert again is None or math.hypot(again[0] - spot[0], again[1] - spot[1]) > 1.0


def test_guide_jammed_beside_the_chair_and_another_wheelchair_gets_free():
    """The office tour stalled for good at t = 1106 s: the guide stood "walking" against
    the chair's front corner (its slide along the footprint refused for a fraction of a
    millimetre) on a make-way step it could never reach (through the other wheelchair, no
    time-out). It now walks off within seconds and reaches its stop past the chair."""
    body, guide, other = _office_jam()
    guide._detour = [(23.2514, 13.8391)]  # the jam's make-way spot, beyond the wheelchair
    guide._making_way = True
    start = np.array([guide.x, guide.y])
    moved, entered = 0.0, None
    for _ in range(40 * 90):
        body.read()
        moved = max(moved, float(np.hypot(guide.x - start[0], guide.y - start[1])))
        if entered is None and guide.y > 14.6:
            entered = body.time
    assert moved > 1.5
    assert entered is not None  # through john's door, past the standing chair
    assert not body.people_contacts and not body.collisions


def test_an_unreachable_detour_is_given_up():
    """A make-way spot someone stands on is never reached: the guide gives it up after
    DETOUR_TIMEOUT_S s of walking and remembers it."""
    from tourguide.sim.guide import DETOUR_TIMEOUT_S
    from tourguide.sim.people import StandingPerson

    body, guide, _ = _office_jam(StandingPerson("someone", 23.0, 13.2))
    guide._detour = [(23.0, 13.2)]  # on the person
    guide._making_way = True
    for _ in range(int(40 * (DETOUR_TIMEOUT_S + 1.5))):
        body.read()
    assert guide.detour_give_ups == 1
    assert not (guide._making_way and guide._detour == [(23.0, 13.2)])
    assert guide._failed_ways and guide._failed_ways[0][:2] == (23.0, 13.2)


def test_guide_slides_along_the_chairs_corner():
    """A step into the chair's front corner slides along it (``Agent._keep_off_chair``,
    shared by the guide and the walkers; the jam: the normal at the step's end refused the
    slide by 0.1 mm and the guide froze; another wheelchair froze the same way by the
    chair's back corner in a later office run)."""
    body, guide, _ = _office_jam()
    ctx = SimContext(body.world, body.pose, body._fp_radius, body.agents, body.rng, body._fp_rect)
    px, py = 19.815, 13.165  # 0.2998 m from the footprint, by its front-left corner
    nx, ny = guide._keep_off_chair(px, py, px - 0.007, py + 0.008, ctx)
    assert math.hypot(nx - px, ny - py) > 0.005  # it moves
    assert ctx.chair_gap(nx, ny)[0] >= ctx.chair_gap(px, py)[0] - 1e-9  # not closer


def test_guide_outside_a_door_the_chair_stands_in_picks_a_spot_beside_it():
    """The office tour's copy room (seventh pass, after the jam fix): the chair stood just
    inside the door facing the wall beside it, every spot in front of it in the room, the
    way there past the chair; the guide walked against the wall outside for 400 s. It
    stands beside the chair instead, in its own room or the door, in the front lidar's
    sight and within the lock's near distance (1.5 m)."""
    from tourguide.sim.floorplan import FloorPlan

    plan = FloorPlan(36, 26, name="copy_jam")
    plan.corridor("hallway", (20, 12, 36, 14.5))
    plan.room("copy room", (26, 14.5, 32, 26))
    plan.door((29, 14.5), vertical=False, width=1.2)
    world = plan.to_world(start=(28.775, 15.395, -2.569))
    rng = np.random.default_rng(1)
    guide = make_guide("g", Pose2D(28.5, 14.03, 1.57), [], GuideSettings(), rng)
    chair = Pose2D(28.775, 15.395, -2.569)  # as traced
    body = SimBody(world, rng, SimSettings(), agents=[guide], pose=chair)
    ctx = SimContext(world, chair, body._fp_radius, body.agents, rng, body._fp_rect)
    spot = np.array(guide._front_spot(ctx))
    assert world.room_ids(spot[None])[0] in (0, world.room_ids(np.array([[28.5, 14.03]]))[0])
    assert float(np.hypot(*(spot - [chair.x, chair.y]))) < 1.5
    lidar = chair.transform_points(np.array([[0.75, 0.0]]))[0]
    line = lidar + np.linspace(0, 1, 50)[:, None] * (spot - lidar)
    assert (world.clearance(line) > 0.05).all()  # no wall between the lidar and the guide
    for _ in range(40 * 10):  # and it gets there
        body.read()
        if guide.phase != "approach":
            break
    assert guide.phase == "announce"
    assert float(np.hypot(guide.x - spot[0], guide.y - spot[1])) < 0.4


def test_guide_stands_beside_or_behind_a_chair_whose_front_faces_a_wall_close_up():
    """The office tour (eleventh pass): the chair in a room's corner, its front lidar 0.3 m
    from the wall it faces, so no spot in front is in its sight; the guide walked round to
    the next room, announced from behind that wall and was never seen ("I can't see you",
    for good). It stands beside or behind the chair instead, in a lidar's sight and within
    the lock's near distance (1.5 m), and gets there."""
    from tourguide.sim.floorplan import FloorPlan

    plan = FloorPlan(20, 10, name="corner")
    plan.room("kitchen", (0, 0, 10, 10))
    plan.room("lounge", (10, 0, 20, 10))
    plan.door((10, 2), vertical=True, width=1.4)
    world = plan.to_world(start=(3.0, 5.0, 0.0))
    rng = np.random.default_rng(1)
    guide = make_guide("g", Pose2D(6.0, 6.0, 0.0), [], GuideSettings(), rng)
    chair = Pose2D(8.95, 9.0, 0.48)  # the kitchen's north-east corner just ahead
    body = SimBody(world, rng, SimSettings(), agents=[guide], pose=chair)
    ctx = SimContext(world, chair, body._fp_radius, body.agents, rng, body._fp_rect)
    spot = np.array(guide._front_spot(ctx))
    assert world.room_ids(spot[None])[0] == world.room_ids(np.array([[8.95, 9.0]]))[0]
    assert float(np.hypot(*(spot - [chair.x, chair.y]))) < 1.5
    lidars = chair.transform_points(np.array([[0.75, 0.0], [-0.05, 0.0]]))
    seen = [
        (world.clearance(lidar + np.linspace(0, 1, 50)[:, None] * (spot - lidar)) > 0.05).all()
        for lidar in lidars
    ]
    assert any(seen)  # no wall between a lidar and the guide
    guide.phase = "approach"
    for _ in range(40 * 15):
        body.read()
        if guide.phase != "approach":
            break
    assert guide.phase == "announce"
    assert float(np.hypot(guide.x - spot[0], guide.y - spot[1])) < 0.4


def test_a_random_turn_back_does_not_replace_a_make_way_step(two_rooms):
    """A guide stepping aside for the chair finishes that step before doing anything at
    random: a turn back drawn on the way used to overwrite the make-way spot (and, the
    make-way flag still set, pause 3 s where the turn back ended)."""
    stops = [TourStop(two_rooms.rooms["lounge"].goal, "lounge", [Line("this is the lounge")])]
    body, guide = make(two_rooms, stops, turn_back_per_min=1e6, walk_past_per_min=1e6)
    guide.x, guide.y = 6.5, 5.0  # 3.5 m ahead of the chair: a turn back is allowed
    guide.phase = "lead"
    guide._detour = [(7.0, 7.5)]  # a make-way spot off to the side
    guide._making_way = True
    for _ in range(20):
        body.read()
    assert guide._detour == [(7.0, 7.5)] and guide._making_way


def test_a_guide_followed_closely_does_not_make_way():
    """Care-home tour, eighth pass: the stuck check took its reference before the way to a
    new stop was planned (0 m left), so every 6 s of walking with the chair following within
    3 m counted as "blocked by the chair" and the guide stepped aside and paused 3 s, 63
    times in one tour (one of them led to a loss). A guide walking away from a chair that
    follows 2 m behind never makes way."""
    from tourguide.sim.floorplan import FloorPlan

    plan = FloorPlan(30, 10, name="hall")
    plan.corridor("hall", (0, 0, 30, 10))
    world = plan.to_world(start=(2.0, 5.0, 0.0))
    rng = np.random.default_rng(1)
    stops = [
        TourStop((12.0, 5.0), "", [Line("here")], pause=1.0),
        TourStop((26.0, 5.0), "", [Line("there")], pause=1.0),
    ]
    guide = make_guide("guide", Pose2D(4.0, 5.0, 0.0), stops, GuideSettings(listen=False), rng)
    body = SimBody(world, rng, SimSettings(), agents=[guide], pose=Pose2D(2.0, 5.0, 0.0))
    for _ in range(40 * 45):
        body.read()
        h = math.atan2(guide.y - body.pose.y, guide.x - body.pose.x)
        body.pose = Pose2D(guide.x - 2.0 * math.cos(h), guide.y - 2.0 * math.sin(h), h)
    assert guide.phase == "done"  # walked the whole route
    assert guide.make_way_count == 0


def _lidars_see(world, body, xy):
    lidars = body.pose.transform_points(np.array([[0.75, 0.0], [-0.05, 0.0]]))
    return any(
        (
            world.clearance(lidar + np.linspace(0, 1, 50)[:, None] * (np.asarray(xy) - lidar)) > 0.1
        ).all()
        for lidar in lidars
    )


def test_a_guide_asked_to_stay_in_view_walks_back_into_sight_and_waits(two_rooms):
    """The door hairpin (twelfth pass): the guide went through the door and on behind the
    wall, out of both lidars' sight. Asked "Please stay in view." (the chair's GUIDE_HIDDEN
    notice), it walks back toward the chair until a lidar sees it, then waits there for the
    chair (4 m away) instead of leading on out of sight."""
    stops = [TourStop(two_rooms.rooms["lounge"].goal, "lounge", [Line("this is the lounge")])]
    body, guide = make(two_rooms, stops)
    body.pose = Pose2D(6.0, 5.0, 0.0)
    guide.phase = "lead"
    guide.x, guide.y = 11.5, 7.5  # in the lounge, behind the wall north of the door
    assert not _lidars_see(two_rooms, body, (guide.x, guide.y))
    guide.hear("Please stay in view.", 0.0)
    seen_at = None
    for k in range(40 * 15):
        body.read()
        if seen_at is None and _lidars_see(two_rooms, body, (guide.x, guide.y)):
            seen_at = (k, guide.x, guide.y)
    assert guide.view_seeks == 1
    assert seen_at is not None and seen_at[0] < 40 * 6  # in sight within 6 s
    assert _lidars_see(two_rooms, body, (guide.x, guide.y))  # and stayed in sight
    assert guide.activity == "waiting" and guide._stop_index == 0
    assert math.hypot(guide.x - seen_at[1], guide.y - seen_at[2]) < 0.3


def test_a_guide_in_sight_asked_to_stay_in_view_just_waits(two_rooms):
    """Already in the lidars' sight (something else hid it), the guide does not walk back:
    it stops and waits for the chair to come within ``resume_distance``."""
    stops = [TourStop(two_rooms.rooms["lounge"].goal, "lounge", [Line("this is the lounge")])]
    body, guide = make(two_rooms, stops)
    guide.phase = "lead"
    guide.x, guide.y = 6.8, 5.0  # 3.8 m straight ahead of the chair, in plain view
    guide.hear("Please stay in view.", 0.0)
    for _ in range(40 * 3):
        body.read()
    assert guide.view_seeks == 0
    assert guide.activity == "waiting"
    assert math.hypot(guide.x - 6.8, guide.y - 5.0) < 0.1
