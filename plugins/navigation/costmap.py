"""The planning cost map: the saved occupancy grid inflated by the chair's footprint.

Frames and units: the cost map shares the map frame of the ``OccupancyGrid`` it is built
from (row 0 at the bottom, metres). Planning runs on a coarser grid (``plan_resolution``,
0.1 m by default) whose cell is blocked when any fine cell inside it is closer than the
inscribed radius to a non-free cell, so the coarse map never lets the chair through a gap
the fine map would not.

Layers:

- *static*: distance (m) from each cell to the nearest non-free map cell (occupied or
  unknown: the chair never plans through unmapped space);
- *dynamic*: obstacles seen by the lidars during a run (map-frame points, stamped with the
  time they were seen, forgotten after ``dynamic_timeout_s``), inflated the same way.

Cost of a traversable cell = 1 + ``wall_weight`` · max(0, (preferred − d) / (preferred −
inscribed)), d its clearance: paths keep to the middle of corridors when that costs little,
and never enter cells closer than the inscribed radius (half the chair's width + margin).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ...robot.body import Footprint
from ...robot.mapio import OccupancyGrid

__all__ = ["CostMap", "CostMapParams", "INF"]

INF = np.inf


@dataclass(frozen=True)
class CostMapParams:
    """Cost map parameters (m): the inscribed margin added to half the chair's width, the
    clearance beyond which cells cost nothing extra, the wall weight and the planning cell."""

    inflation_margin: float = 0.05
    preferred_clearance: float = 0.9
    wall_weight: float = 3.0
    plan_resolution: float = 0.1
    dynamic_timeout_s: float = 6.0


@dataclass
class CostMap:
    """Cost map over ``grid`` for a chair with ``footprint`` (see the module docstring)."""

    grid: OccupancyGrid
    footprint: Footprint = field(default_factory=Footprint)
    params: CostMapParams = field(default_factory=CostMapParams)

    def __post_init__(self) -> None:
        g = self.grid
        self.factor = max(1, int(round(self.params.plan_resolution / g.resolution)))
        self.resolution = g.resolution * self.factor
        self.inscribed = self.footprint.width / 2 + self.params.inflation_margin
        free = g.free()
        #: fine clearance (m) to the nearest non-free cell, cell centre to cell edge
        self.clearance_fine = ndimage.distance_transform_edt(free) * g.resolution
        self.shape = (
            -(-g.height // self.factor),
            -(-g.width // self.factor),
        )
        self.static_clearance = self._coarsen_min(self.clearance_fine)
        self._dyn_cells = np.zeros(self.shape, dtype=np.float64) - np.inf  # time last seen
        self._dyn_dirty = True
        self._clearance = self.static_clearance
        self._cost: np.ndarray | None = None

    # ------------------------------------------------------------------ geometry
    def _coarsen_min(self, fine: np.ndarray) -> np.ndarray:
        f = self.factor
        h, w = self.shape
        padded = np.zeros((h * f, w * f), dtype=fine.dtype)
        padded[: fine.shape[0], : fine.shape[1]] = fine
        return padded.reshape(h, f, w, f).min(axis=(1, 3))

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """Map-frame points (N×2, m) → coarse (row, col) cells (N×2, may be out of range)."""
        pts = self.grid.origin.inverse_transform_points(np.asarray(xy, dtype=float))
        cols = np.floor(pts[:, 0] / self.resolution).astype(int)
        rows = np.floor(pts[:, 1] / self.resolution).astype(int)
        return np.column_stack([rows, cols])

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Coarse (row, col) cells (N×2) → map-frame centres (N×2, m)."""
        rc = np.asarray(cells, dtype=float).reshape(-1, 2)
        local = np.column_stack(
            [(rc[:, 1] + 0.5) * self.resolution, (rc[:, 0] + 0.5) * self.resolution]
        )
        return self.grid.origin.transform_points(local)

    def in_bounds(self, cells: np.ndarray) -> np.ndarray:
        rc = np.asarray(cells).reshape(-1, 2)
        h, w = self.shape
        return (rc[:, 0] >= 0) & (rc[:, 0] < h) & (rc[:, 1] >= 0) & (rc[:, 1] < w)

    # ------------------------------------------------------------------ dynamic layer
    def add_obstacles(self, points: np.ndarray, time: float) -> int:
        """Mark map-frame obstacle points (N×2, m) seen at ``time`` (s); returns how many
        fell on cells the static map holds free (new obstacles)."""
        if len(points) == 0:
            return 0
        rc = self.world_to_cell(points)
        rc = rc[self.in_bounds(rc)]
        if len(rc) == 0:
            return 0
        new = self.static_clearance[rc[:, 0], rc[:, 1]] > self.resolution
        rc = rc[new]
        if len(rc):
            self._dyn_cells[rc[:, 0], rc[:, 1]] = time
            self._dyn_dirty = True
        return int(len(rc))

    def expire(self, time: float) -> None:
        """Forget dynamic obstacles older than ``dynamic_timeout_s``."""
        old = (self._dyn_cells > -np.inf) & (self._dyn_cells < time - self.params.dynamic_timeout_s)
        if old.any():
            self._dyn_cells[old] = -np.inf
            self._dyn_dirty = True

    def clear_seen(
        self,
        origins: np.ndarray,
        ends: np.ndarray,
        keep_m: float = 0.15,
        protect: np.ndarray | None = None,
        protect_radius: float = 0.0,
    ) -> int:
        """Forget dynamic obstacles the lidars see through: for each ray from ``origins``
        (N×2, map frame, m: the sensor) to ``ends`` (N×2: the return, or the end of the
        cleared range for a beam without a return), the marked cells it crosses, except
        within ``keep_m`` (m) of its end (the cell of the return itself), are cleared.
        Cells within ``protect_radius`` (m) of a ``protect`` point (M×2: tracked people,
        whose marks stand for a body the beams pass beside) are kept. Returns how many
        cells were cleared. The obstacles still there are marked again from the same scan
        (``add_obstacles`` after this call), so only marks of what went away disappear."""
        if len(origins) == 0 or not np.any(self._dyn_cells > -np.inf):
            return 0
        o = np.asarray(origins, dtype=float).reshape(-1, 2)
        e = np.asarray(ends, dtype=float).reshape(-1, 2)
        d = e - o
        length = np.hypot(d[:, 0], d[:, 1])
        reach = length - keep_m
        step = self.resolution / 2
        n = int(np.ceil(max(float(reach.max(initial=0.0)), 0.0) / step)) + 1
        s = np.arange(n) * step  # distance along each ray (m)
        valid = s[None, :] <= reach[:, None]
        if not valid.any():
            return 0
        unit = d / np.maximum(length, 1e-9)[:, None]
        pts = o[:, None, :] + s[None, :, None] * unit[:, None, :]
        pts = pts[valid]
        if protect is not None and len(protect) and protect_radius > 0:
            pr = np.asarray(protect, dtype=float).reshape(-1, 2)
            near = np.zeros(len(pts), dtype=bool)
            for q in pr:
                near |= np.hypot(pts[:, 0] - q[0], pts[:, 1] - q[1]) <= protect_radius
            pts = pts[~near]
        rc = self.world_to_cell(pts)
        rc = rc[self.in_bounds(rc)]
        if len(rc) == 0:
            return 0
        hit = self._dyn_cells[rc[:, 0], rc[:, 1]] > -np.inf
        if not hit.any():
            return 0
        rc = np.unique(rc[hit], axis=0)
        self._dyn_cells[rc[:, 0], rc[:, 1]] = -np.inf
        self._dyn_dirty = True
        return int(len(rc))

    def clear_dynamic_near(self, xy: tuple[float, float], radius: float) -> int:
        """Forget dynamic obstacles whose cell centre lies within ``radius`` (m) of the
        map-frame point ``xy``; returns how many cells were cleared."""
        return self._clear_by_distance(xy, radius, within=True)

    def clear_dynamic_far(self, xy: tuple[float, float], radius: float) -> int:
        """Forget dynamic obstacles whose cell centre lies farther than ``radius`` (m) from
        the map-frame point ``xy`` (beyond what the lidars mark and clear from there);
        returns how many cells were cleared."""
        return self._clear_by_distance(xy, radius, within=False)

    def _clear_by_distance(self, xy: tuple[float, float], radius: float, within: bool) -> int:
        dyn = np.argwhere(self._dyn_cells > -np.inf)
        if len(dyn) == 0 or radius <= 0:
            return 0
        pts = self.cell_to_world(dyn)
        near = np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1]) <= radius
        drop = near if within else ~near
        if drop.any():
            rc = dyn[drop]
            self._dyn_cells[rc[:, 0], rc[:, 1]] = -np.inf
            self._dyn_dirty = True
        return int(drop.sum())

    def clear_dynamic(self) -> None:
        self._dyn_cells[:] = -np.inf
        self._dyn_dirty = True

    @property
    def clearance(self) -> np.ndarray:
        """Coarse clearance (m) to the nearest static or dynamic obstacle."""
        if self._dyn_dirty:
            dyn = self._dyn_cells > -np.inf
            if dyn.any():
                d = ndimage.distance_transform_edt(~dyn) * self.resolution
                self._clearance = np.minimum(self.static_clearance, d)
            else:
                self._clearance = self.static_clearance
            self._dyn_dirty = False
            self._cost = None
        return self._clearance

    @property
    def cost(self) -> np.ndarray:
        """Per-cell traversal cost (≥ 1), ``inf`` where the chair may not be."""
        clr = self.clearance
        if self._cost is None:
            p = self.params
            span = max(p.preferred_clearance - self.inscribed, 1e-6)
            extra = np.clip((p.preferred_clearance - clr) / span, 0.0, 1.0) * p.wall_weight
            cost = 1.0 + extra
            cost[clr < self.inscribed] = INF
            self._cost = cost
        return self._cost

    def lethal(self) -> np.ndarray:
        """Boolean mask of coarse cells the chair's centre may not occupy."""
        return ~np.isfinite(self.cost)

    def traversable_at(self, xy: tuple[float, float]) -> bool:
        rc = self.world_to_cell(np.array([xy]))
        if not self.in_bounds(rc)[0]:
            return False
        return bool(np.isfinite(self.cost[rc[0, 0], rc[0, 1]]))

    def clearance_at(self, xy: np.ndarray) -> np.ndarray:
        """Coarse clearance (m) at map-frame points (N×2); 0 off the map."""
        rc = self.world_to_cell(np.asarray(xy, dtype=float).reshape(-1, 2))
        ok = self.in_bounds(rc)
        out = np.zeros(len(rc))
        out[ok] = self.clearance[rc[ok, 0], rc[ok, 1]]
        return out

    def nearest_traversable(
        self, xy: tuple[float, float], max_distance: float, mask: np.ndarray | None = None
    ) -> tuple[float, float] | None:
        """The traversable coarse-cell centre nearest ``xy`` within ``max_distance`` (m),
        restricted to ``mask`` (coarse boolean) when given; None when there is none."""
        ok = np.isfinite(self.cost)
        if mask is not None:
            ok &= mask
        rc0 = self.world_to_cell(np.array([xy]))[0]
        r = int(np.ceil(max_distance / self.resolution)) + 1
        h, w = self.shape
        r0, r1 = max(0, rc0[0] - r), min(h, rc0[0] + r + 1)
        c0, c1 = max(0, rc0[1] - r), min(w, rc0[1] + r + 1)
        if r0 >= r1 or c0 >= c1:
            return None
        rows, cols = np.nonzero(ok[r0:r1, c0:c1])
        if len(rows) == 0:
            return None
        rows, cols = rows + r0, cols + c0
        pts = self.cell_to_world(np.column_stack([rows, cols]))
        d = np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1])
        k = int(np.argmin(d))
        if d[k] > max_distance:
            return None
        return (float(pts[k, 0]), float(pts[k, 1]))

    def coarse_mask(self, fine_mask: np.ndarray) -> np.ndarray:
        """A fine boolean mask (grid shape) → coarse: true where any fine cell is."""
        return self._coarsen_min((~fine_mask).astype(np.uint8)) == 0
