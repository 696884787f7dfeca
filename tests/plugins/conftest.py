"""Shared helpers for the navigation tests: two 6 m x 8 m rooms joined by a 1.2 m door, and a
360° scan ray-marched on a grid."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from tourguide.robot.mapio import OccupancyGrid
from tourguide.robot.messages import LaserScan, Pose2D
from tourguide.robot.semantic_map import Region, SemanticMap

RES = 0.05  # m per cell


def make_door_grid() -> OccupancyGrid:
    """12 m x 8 m inside 0.2 m walls; a wall at x 5.9-6.1 with a door at y 5.6-6.8."""
    data = np.zeros((int(8.0 / RES), int(12.0 / RES)))
    data[:4, :] = data[-4:, :] = 1.0
    data[:, :4] = data[:, -4:] = 1.0
    mid = int(6.0 / RES)
    data[:, mid - 2 : mid + 2] = 1.0  # the wall: x 5.9 - 6.1
    data[int(5.6 / RES) : int(6.8 / RES), mid - 2 : mid + 2] = 0.0
    return OccupancyGrid(data, RES, Pose2D(0.0, 0.0, 0.0))


def make_door_map() -> SemanticMap:
    """``make_door_grid`` as a bundle: "lab" left of the wall, "lounge" right of it."""
    grid = make_door_grid()
    labels = np.zeros(grid.shape, dtype=np.int32)
    labels[:, : int(6.0 / RES)] = 1
    labels[:, int(6.0 / RES) :] = 2
    rooms = [
        Region(1, "lab", centroid=(3.0, 4.0), goal=(3.0, 4.0)),
        Region(2, "lounge", centroid=(9.0, 4.0), goal=(9.0, 4.0)),
    ]
    return SemanticMap(grid, labels, rooms, "1")


@pytest.fixture
def door_grid() -> Callable[[], OccupancyGrid]:
    """A factory: each call gives a fresh two-room grid (see ``make_door_grid``)."""
    return make_door_grid


@pytest.fixture
def door_map() -> Callable[[], SemanticMap]:
    """A factory: each call gives a fresh two-room bundle (see ``make_door_map``)."""
    return make_door_map


def ray_scan(grid: OccupancyGrid, pose: Pose2D, n: int = 181, rng=None) -> LaserScan:
    """A 360° scan of ``n`` beams (one sensor at the axle) ray-marched in 1 cm steps from
    ``pose`` (map frame, m; the grid's origin must be (0, 0)) up to 15 m; with ``rng``, 1 cm
    Gaussian range noise."""
    blocked = ~grid.free()
    res = grid.resolution
    angles = -math.pi + 2 * math.pi * np.arange(n) / n
    t = np.arange(0.0, 15.0, 0.01)
    xs = pose.x + np.cos(angles + pose.theta)[:, None] * t[None, :]
    ys = pose.y + np.sin(angles + pose.theta)[:, None] * t[None, :]
    rows = np.clip((ys / res).astype(int), 0, grid.height - 1)
    cols = np.clip((xs / res).astype(int), 0, grid.width - 1)
    hit = blocked[rows, cols]
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(t) - 1)
    r = t[first]
    if rng is not None:
        r = r + rng.normal(0.0, 0.01, n)
    return LaserScan(0.0, r, -math.pi, 2 * math.pi / n, 0.02, 30.0)


@pytest.fixture
def scan_at() -> Callable[..., LaserScan]:
    """``ray_scan`` (a function: ``scan_at(grid, pose, n=181, rng=None)``)."""
    return ray_scan
