"""A growing log-odds occupancy grid filled by ray casting (map frame, row 0 at the bottom).

Each inserted scan marks the cells its beams cross as free and the cells its returns fall in
as occupied (log-odds increments, clamped). Beams are sampled at the cell size along their
length (vectorized over all beams); a cell is updated at most once per scan, and a cell hit by
the scan is never also marked free by it. The grid grows in ``grow`` metre steps when a scan
reaches past its edge.
"""

from __future__ import annotations

import numpy as np

from ...robot.mapio import OccupancyGrid
from ...robot.messages import Pose2D

__all__ = ["LogOddsGrid"]


class LogOddsGrid:
    """Log-odds occupancy in ``resolution``-metre cells; ``to_occupancy()`` gives the map."""

    def __init__(
        self,
        resolution: float = 0.05,
        l_occ: float = 0.85,
        l_free: float = -0.4,
        l_clamp: float = 5.0,
        max_range: float = 25.0,
        grow: float = 10.0,
    ) -> None:
        self.resolution = resolution
        self.l_occ, self.l_free, self.l_clamp = l_occ, l_free, l_clamp
        self.max_range = max_range
        self.grow = grow
        self.origin = np.zeros(2)  # map-frame (x, y) of cell (0, 0)'s lower-left corner
        self.logodds = np.zeros((0, 0), dtype=np.float32)
        self.seen = np.zeros((0, 0), dtype=bool)

    def clear(self) -> None:
        self.logodds = np.zeros((0, 0), dtype=np.float32)
        self.seen = np.zeros((0, 0), dtype=bool)

    def _ensure(self, lo: np.ndarray, hi: np.ndarray) -> None:
        res = self.resolution
        h, w = self.logodds.shape
        if h == 0:
            self.origin = np.floor((lo - self.grow / 2) / self.grow) * self.grow
            top = np.ceil((hi + self.grow / 2) / self.grow) * self.grow
            shape = np.round((top - self.origin) / res).astype(int)
            self.logodds = np.zeros((shape[1], shape[0]), dtype=np.float32)
            self.seen = np.zeros((shape[1], shape[0]), dtype=bool)
            return
        cur_hi = self.origin + np.array([w, h]) * res
        if np.all(lo >= self.origin) and np.all(hi < cur_hi):
            return
        new_lo = np.where(
            lo < self.origin, np.floor((lo - self.grow / 2) / self.grow) * self.grow, self.origin
        )
        new_hi = np.where(
            hi >= cur_hi, np.ceil((hi + self.grow / 2) / self.grow) * self.grow, cur_hi
        )
        shape = np.round((new_hi - new_lo) / res).astype(int)
        off = np.round((self.origin - new_lo) / res).astype(int)
        lo_arr = np.zeros((shape[1], shape[0]), dtype=np.float32)
        seen = np.zeros((shape[1], shape[0]), dtype=bool)
        lo_arr[off[1] : off[1] + h, off[0] : off[0] + w] = self.logodds
        seen[off[1] : off[1] + h, off[0] : off[0] + w] = self.seen
        self.origin, self.logodds, self.seen = new_lo, lo_arr, seen

    def insert(self, pose: Pose2D, origins: np.ndarray, endpoints: np.ndarray) -> None:
        """Ray-cast beams from sensor ``origins`` to ``endpoints`` (both N×2, robot frame) with
        the robot at map-frame ``pose``. Beams longer than ``max_range`` mark free space up to
        it and no hit."""
        if len(endpoints) == 0:
            return
        o = pose.transform_points(origins)
        e = pose.transform_points(endpoints)
        d = e - o
        length = np.hypot(d[:, 0], d[:, 1])
        hit = length <= self.max_range
        scale = np.minimum(1.0, self.max_range / np.maximum(length, 1e-9))
        e_free = o + d * scale[:, None]
        lo = np.minimum(o.min(axis=0), e_free.min(axis=0))
        hi = np.maximum(o.max(axis=0), e_free.max(axis=0))
        self._ensure(lo, hi)
        res = self.resolution
        w = self.logodds.shape[1]
        free_len = np.minimum(length, self.max_range) - res  # stop short of the hit cell
        steps = np.maximum(np.ceil(free_len / (0.7 * res)).astype(int), 0)
        total = int(steps.sum())
        if total:
            beam = np.repeat(np.arange(len(o)), steps)
            start = np.cumsum(steps) - steps
            k = np.arange(total) - np.repeat(start, steps)
            frac = (k + 0.5) * 0.7 * res / np.maximum(length[beam], 1e-9)
            pts = o[beam] + d[beam] * frac[:, None]
            cells = np.floor((pts - self.origin) / res).astype(np.int64)
            free_flat = np.unique(cells[:, 1] * w + cells[:, 0])
        else:
            free_flat = np.zeros(0, dtype=np.int64)
        hit_cells = np.floor((e[hit] - self.origin) / res).astype(np.int64)
        hit_flat = np.unique(hit_cells[:, 1] * w + hit_cells[:, 0])
        free_flat = np.setdiff1d(free_flat, hit_flat, assume_unique=True)
        flat = self.logodds.reshape(-1)
        seen = self.seen.reshape(-1)
        flat[free_flat] = np.maximum(flat[free_flat] + self.l_free, -self.l_clamp)
        flat[hit_flat] = np.minimum(flat[hit_flat] + self.l_occ, self.l_clamp)
        seen[free_flat] = True
        seen[hit_flat] = True

    def to_occupancy(self) -> OccupancyGrid:
        """The grid as an OccupancyGrid (probabilities; -1 where never observed)."""
        prob = 1.0 - 1.0 / (1.0 + np.exp(self.logodds.astype(float)))
        data = np.where(self.seen, prob, -1.0)
        return OccupancyGrid(
            data=data,
            resolution=self.resolution,
            origin=Pose2D(float(self.origin[0]), float(self.origin[1]), 0.0),
        )

    @property
    def size_m(self) -> tuple[float, float]:
        h, w = self.logodds.shape
        return (w * self.resolution, h * self.resolution)
