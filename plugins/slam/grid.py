"""A growing log-odds occupancy grid filled by ray casting (map frame, row 0 at the bottom).

Each inserted scan marks the cells its beams cross as free and the cells its returns fall in
as occupied (log-odds increments, clamped). Beams are sampled at the cell size along their
length (vectorized over all beams, in cell units); a cell is updated at most once per scan
(de-duplicated with a stamp array rather than a sort: 84 → 27 ms CPU for a simulator node's
2 × 1081 beams), and a cell hit by the scan is never also marked free by it. The grid grows in ``grow`` metre steps when a scan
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
        self._stamp = np.zeros(0, dtype=np.int32)  # scratch for de-duplicating cells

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
        h, w = self.logodds.shape
        if self._stamp.size != h * w:
            self._stamp = np.zeros(h * w, dtype=np.int32)
        stamp = self._stamp
        free_len = np.minimum(length, self.max_range) - res  # stop short of the hit cell
        steps = np.maximum(np.ceil(free_len / (0.7 * res)).astype(np.int64), 0)
        total = int(steps.sum())
        hit_cells = np.floor((e[hit] - self.origin) / res).astype(np.int64)
        hit_flat = np.unique(hit_cells[:, 1] * w + hit_cells[:, 0])
        if total:
            # samples every 0.7 cell along each beam, in cell units (float32 is exact enough:
            # cell coordinates stay far below 2^24)
            beam = np.repeat(np.arange(len(o)), steps)
            start = np.cumsum(steps) - steps
            k = (np.arange(total) - np.repeat(start, steps)).astype(np.float32)
            step_cells = (0.7 * d / np.maximum(length, 1e-9)[:, None]).astype(np.float32)
            o_cells = ((o - self.origin) / res).astype(np.float32)
            kk = k + np.float32(0.5)
            cx = (o_cells[beam, 0] + kk * step_cells[beam, 0]).astype(np.int64)
            cy = (o_cells[beam, 1] + kk * step_cells[beam, 1]).astype(np.int64)
            idx = cy * w + cx
            # de-duplicate without sorting: the last sample to stamp a cell keeps it
            order = np.arange(1, total + 1, dtype=np.int32)
            stamp[idx] = order
            free_flat = idx[stamp[idx] == order]
            # a cell hit by this scan is not also marked free by it
            stamp[hit_flat] = 0
            free_flat = free_flat[stamp[free_flat] != 0]
        else:
            free_flat = np.zeros(0, dtype=np.int64)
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
