"""Navigation on the simulator: kidnapping recovery and "stop" (slow: ``pytest -m slow``),
and the benchmark's placed-chair start (``--from-every-room``).

The figures themselves are measured by ``tourguide bench`` (``navigation`` entry); these
check the issue's bounds on one seeded run each.
"""

from __future__ import annotations

import pytest

from tourguide.plugins.navigation.bench import kidnap_recovery, stop_to_rest
from tourguide.sim.world import builtin_world_path, load_world


@pytest.mark.slow
def test_kidnapped_chair_relocalizes_within_30_s():
    world = load_world(builtin_world_path("care_home"))
    assert kidnap_recovery(world, seed=3) < 30.0


@pytest.mark.slow
def test_stop_near_people_halts_within_half_a_second():
    # 0.35 m/s is the speed cap while someone is within 3 m ([navigation] people_max_vel)
    world = load_world(builtin_world_path("care_home"))
    assert stop_to_rest(world, max_vel=0.35) <= 0.5


def test_from_every_room_needs_a_world_and_a_room(capsys):
    from tourguide.plugins.navigation.bench import main

    assert main(["--from-every-room", "mail room"]) == 2
    assert "--world" in capsys.readouterr().err
    assert main(["--world", "office", "--from-every-room", "ballroom"]) == 2
    assert "no room 'ballroom'" in capsys.readouterr().err


def test_a_placed_chair_is_localized_where_it_was_put():
    """``NavRun.place`` (used by ``from_every_room``): body and MCL start at the pose."""
    from tourguide.plugins.navigation.bench import NavRun
    from tourguide.robot.messages import Pose2D

    world = load_world(builtin_world_path("office"))
    nr = NavRun(world, 1, pedestrians=0)
    start = world.rooms["restroom"].goal
    nr.place(Pose2D(start[0], start[1], 1.0))
    est = nr.nav.pose()
    assert abs(est.x - start[0]) < 0.05 and abs(est.y - start[1]) < 0.05
    assert abs(est.theta - 1.0) < 0.05
    assert nr.body.pose.x == start[0]
