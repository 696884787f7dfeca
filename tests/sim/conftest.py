"""Shared fixtures of the simulator tests: tiny worlds built with the floor-plan builder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tourguide.robot.mapio import OccupancyGrid
from tourguide.robot.messages import Pose2D
from tourguide.sim.floorplan import FloorPlan
from tourguide.sim.world import World

REPO = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
DATA = REPO.parent / "shared" / "data"


@pytest.fixture
def shared_data() -> Path:
    """``../shared/data`` relative to the repository root (may be absent)."""
    return DATA


@pytest.fixture
def box_world() -> World:
    """An empty 10 m x 6 m box: free cells x in [0, 10), y in [0, 6) (0.05 m cells), walls
    one metre thick around it (so wall faces are at x = 0, x = 10, y = 0, y = 6)."""
    res = 0.05
    data = np.ones((int(8 / res), int(12 / res)))
    data[int(1 / res) : int(7 / res), int(1 / res) : int(11 / res)] = 0.0
    grid = OccupancyGrid(data, res, Pose2D(-1.0, -1.0, 0.0))
    return World("box", grid, start=Pose2D(5.0, 3.0, 0.0))


@pytest.fixture
def two_rooms() -> World:
    plan = FloorPlan(20, 10, name="two_rooms")
    plan.room("kitchen", (0, 0, 10, 10))
    plan.room("lounge", (10, 0, 20, 10))
    plan.door((10, 5), vertical=True, width=1.4)
    plan.object("fridge", (9.0, 9.5))
    return plan.to_world(start=(3.0, 5.0, 0.0))
