"""The fused scan kernel against the per-lidar reference, dropout statistics, people keeping
off the chair, the oracle follower's safety, and the guide reacting to the chair's wording."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.dialog import replies
from tourguide.robot.messages import Pose2D, VelocityCommand
from tourguide.sim.body import SimBody, SimSettings
from tourguide.sim.guide import Guide
from tourguide.sim.people import OtherWheelchair, SimContext, Walker
from tourguide.sim.raycast import cast_circles, cast_rays, cast_scans, compact_distance
from tourguide.sim.scenario import OracleFollower


def quiet(**kw) -> SimSettings:
    s = SimSettings(range_noise=0.0, dropout_rate=0.0, odom_scale_sigma=0.0,
                    odom_drift_deg_per_m=0.0, odom_noise_dist=0.0, odom_noise_heading_deg=0.0,
                    odom_noise_rot=0.0)  # fmt: skip
    for k, v in kw.items():
        setattr(s, k, v)
    return s


def _hallway(width: float):
    """A 14 m hallway ``width`` m wide: free x in [0, 14), y in [0, width) (0.05 m cells)."""
    from tourguide.robot.mapio import OccupancyGrid
    from tourguide.sim.world import World

    res = 0.05
    data = np.ones((int((width + 2) / res), int(16 / res)))
    data[int(1 / res) : int((width + 1) / res), int(1 / res) : int(15 / res)] = 0.0
    return World("hall", OccupancyGrid(data, res, Pose2D(-1.0, -1.0, 0.0)), start=Pose2D(5, 1, 0))


def test_fused_scans_match_the_reference_casts(box_world):
    g = box_world.grid
    dist = compact_distance(box_world.distance / g.resolution)
    rng = np.random.default_rng(5)
    a_min, inc, n = -math.radians(135), math.radians(0.25), 1081
    for _ in range(20):
        sensors = np.column_stack(
            [rng.uniform(0.5, 9.5, 2), rng.uniform(0.5, 5.5, 2), rng.uniform(-math.pi, math.pi, 2)]
        )
        circles = np.column_stack(
            [rng.uniform(0, 10, 6), rng.uniform(0, 6, 6), rng.uniform(0.05, 0.07, 6)]
        )
        fused = cast_scans(dist, (g.origin.x, g.origin.y), g.resolution, sensors, a_min, inc, n,
                           0.02, 30.0, circles)  # fmt: skip
        for s in range(2):
            x, y, th = sensors[s]
            ang = th + a_min + inc * np.arange(n)
            ref = cast_rays(dist, (x - g.origin.x) / g.resolution, (y - g.origin.y) / g.resolution,
                            ang, 30.0 / g.resolution) * g.resolution  # fmt: skip
            cast_circles(x, y, ang, circles, ref)
            ref = np.clip(np.where(ref >= 30.0 - 1e-9, 30.0, ref), 0.02, 30.0)
            assert np.allclose(fused[s], ref, atol=1e-9)


def test_dropouts_happen_at_the_configured_rate(box_world):
    body = SimBody(box_world, np.random.default_rng(2), quiet(dropout_rate=0.01))
    frames = 100
    drops = sum(int(np.sum(~sc.valid)) for _ in range(frames) for sc in body.read().scans)
    expect = frames * 2 * 1081 * 0.01  # every beam hits a wall of the closed box
    assert abs(drops - expect) < 4 * math.sqrt(expect)


def test_a_walker_walks_round_a_stopped_chair(box_world):
    # the chair stands across the middle of the box; the walker's goal is straight behind it
    walker = Walker("p", 2.0, 3.0, 0.0, goals=[(8.5, 3.0)], walk_speed=1.0, loop=False)
    body = SimBody(box_world, np.random.default_rng(0), quiet(), agents=[walker],
                   pose=Pose2D(5.0, 3.0, math.pi / 2))  # fmt: skip
    closest = 9.0
    for _ in range(40 * 20):
        body.read()
        closest = min(closest, math.hypot(walker.x - 5.0, walker.y - 3.0))
    assert math.hypot(walker.x - 8.5, walker.y - 3.0) < 0.3  # got there
    assert body.people_contacts == [] and body.collisions == []
    assert closest > 0.35 + 0.25  # never nearer than the footprint's half width + body


def test_a_chair_driving_into_a_person_is_the_chairs_collision(box_world):
    walker = Walker("p", 7.0, 3.0, 0.0)  # standing still (no goals)
    body = SimBody(box_world, np.random.default_rng(0), quiet(), agents=[walker],
                   pose=Pose2D(4.0, 3.0, 0.0))  # fmt: skip
    body.send(VelocityCommand(0.5, 0.0))
    for _ in range(40 * 8):
        body.read()
    assert [c.what for c in body.collisions] == ["p"]
    assert body.people_contacts == []


def test_the_oracle_never_commands_a_move_into_a_wall(box_world):
    # guide beyond the wall the chair faces: the only way is to turn, never to drive on
    chair = Pose2D(9.0, 3.0, 0.0)
    guide = Walker("g", 9.5, 5.5, 0.0)
    oracle = OracleFollower()
    body = SimBody(box_world, np.random.default_rng(0), quiet(), pose=chair)
    for _ in range(40 * 10):
        body.read()
        body.send(oracle.command(body.pose, guide, body.bumped, box_world, (), (body.v, body.w)))
    assert body.collisions == []
    assert math.hypot(body.pose.x - guide.x, body.pose.y - guide.y) < 2.5


def test_the_guide_reacts_to_the_chairs_wording():
    for line, acked, front in (
        (replies.I_SEE_YOU, True, False),
        (replies.YES_I_SEE_YOU, True, False),
        (replies.STAND_IN_FRONT, False, True),
        (replies.NO_I_DONT_SEE_YOU, False, True),
        (replies.GUIDE_LOST, False, True),
        (replies.FOLLOWING, False, False),
    ):
        g = Guide("g", 0.0, 0.0)
        g.hear(line, 0.0)
        assert (g._acked, g._need_front) == (acked, front), line


def test_a_walker_pressed_against_a_door_jamb_slides_through(two_rooms):
    # regression: a walker beside the jamb whose straight step to the next path point cuts
    # the jamb's corner used to stand there for good (seen as walkers frozen in doorways)
    walker = Walker("p", 9.75, 5.5, 0.0, goals=[(14.0, 7.0)], walk_speed=1.0, loop=False)
    walker.path = np.array([[10.5, 6.2], [14.0, 7.0]])
    body = SimBody(two_rooms, np.random.default_rng(0), quiet(), agents=[walker],
                   pose=Pose2D(3.0, 2.0, 0.0))  # fmt: skip
    for _ in range(40 * 10):
        body.read()
        assert two_rooms.clearance_at(walker.x, walker.y) >= 0.5 * walker.body_radius
    assert math.hypot(walker.x - 14.0, walker.y - 7.0) < 0.3  # through the door and there


def test_a_walker_behind_the_chair_gets_round_to_its_front(box_world):
    # regression (care-home tour stall): a guide behind the chair's right corner, heading for
    # the spot in front of it, jittered for good ~0.2 m off the corner it aimed for (the
    # chair's push keeps people a little off its corners; 0.15 m counted as "there")
    walker = Walker("p", 4.1, 2.2, 0.0, goals=[(6.9, 2.6)], walk_speed=1.0, loop=False)
    body = SimBody(box_world, np.random.default_rng(0), quiet(), agents=[walker],
                   pose=Pose2D(5.0, 3.0, -0.19))  # fmt: skip
    for _ in range(40 * 6):
        body.read()
    assert math.hypot(walker.x - 6.9, walker.y - 2.6) < 0.3
    assert body.people_contacts == []


def test_a_walker_that_cannot_get_past_the_chair_steps_back():
    # the office tour's deadlock: a 2.3 m hallway, the chair across it at an angle, the
    # other wheelchair parked beside it; the walker squeezing past on the other side gets
    # no closer to its goal. It steps back 1.2 m (so the chair, which waits for people in
    # its path, can go on) instead of pressing on for good.
    hall = _hallway(2.3)
    parked = OtherWheelchair("wc", 6.7, 0.55, 0.0)
    walker = Walker("p", 7.1, 2.0, math.pi, goals=[(0.5, 1.2)], walk_speed=1.0, loop=False)
    chair = Pose2D(5.9, 1.3, 0.97)
    body = SimBody(hall, np.random.default_rng(0), quiet(), agents=[walker, parked], pose=chair)
    away = longest = 0.0
    for _ in range(40 * 20):
        body.read()
        away = away + 0.025 if math.hypot(walker.x - chair.x, walker.y - chair.y) > 2.0 else 0.0
        longest = max(longest, away)
    assert longest >= 2.5  # it stood back, 2 m or more from the chair, letting it go first
    assert body.people_contacts == [] and body.collisions == []


@pytest.mark.parametrize(
    "chair", [Pose2D(6.0, 0.9, 1.2), Pose2D(6.0, 1.2, 0.0), Pose2D(6.0, 1.5, 0.0)]
)
def test_another_wheelchair_keeps_its_castors_off_the_chair(chair):
    # the office tour's stall: the other wheelchair, squeezing past the chair in a 2.4 m
    # hallway, pressed a castor (0.68 m from its centre, beyond its 0.6 m body radius) into
    # the chair's side; the chair saw a point inside its footprint and stood for good
    wc = OtherWheelchair("wc", 1.0, 0.6, 0.0, goals=[(13.0, 1.8)], loop=False)
    walker = Walker("p", 12.0, 1.2, math.pi, goals=[(1.0, 1.2)], walk_speed=1.0, loop=False)
    body = SimBody(_hallway(2.4), np.random.default_rng(0), quiet(), agents=[wc, walker],
                   pose=chair)  # fmt: skip
    ctx = SimContext(body.world, chair, body._fp_radius, body.agents, None, body._fp_rect)
    gaps = []
    for _ in range(40 * 30):
        body.read()
        gaps.append(min(ctx.chair_gap(x, y)[0] - r for x, y, r in wc.circle_list()))
    assert [c.what for c in body.people_contacts] == []
    assert min(gaps) >= 0.0
