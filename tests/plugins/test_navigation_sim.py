"""Navigation on the simulator (slow: ``pytest -m slow``): kidnapping recovery and "stop".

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
