"""The semantic map a tour produces: regions over an occupancy grid.

A ``SemanticMap`` is one floor: the occupancy grid, a region label image of the same shape
(``labels[row, col]`` = region id, 0 for cells that are not free; row 0 at the bottom like the
grid) and the list of ``Region`` records. A map *bundle* on disk is a folder holding, per floor,
the map_server YAML + PGM, the label image and ``regions.json`` (see docs/formats.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mapio import OccupancyGrid
from .messages import Tag

__all__ = ["Region", "SemanticMap"]


@dataclass
class Region:
    """One region: ``id`` (> 0), ``label`` (the place name, "" when untagged), ``type``
    (corridor, room, open_area ...), ``centroid`` (x, y, m, map frame), ``area`` (m²), the
    place ``tags`` that named it, the ``objects`` tagged inside it, the ids of its
    ``neighbours`` and a ``goal`` point (x, y) inside it that navigation drives to."""

    id: int
    label: str = ""
    type: str = "room"
    centroid: tuple[float, float] = (0.0, 0.0)
    area: float = 0.0
    tags: list[Tag] = field(default_factory=list)
    objects: list[Tag] = field(default_factory=list)
    neighbours: list[int] = field(default_factory=list)
    goal: tuple[float, float] | None = None


@dataclass
class SemanticMap:
    """One floor's grid, region label image and regions (see the module docstring)."""

    grid: OccupancyGrid
    labels: np.ndarray
    regions: list[Region] = field(default_factory=list)
    floor: str = "1"

    def region(self, region_id: int) -> Region | None:
        for r in self.regions:
            if r.id == region_id:
                return r
        return None

    def region_at(self, x: float, y: float) -> Region | None:
        """The region holding map-frame point (x, y), or None (not free, or off the map)."""
        rc = self.grid.world_to_cell(np.array([[x, y]]))
        if not self.grid.in_bounds(rc)[0]:
            return None
        rid = int(self.labels[rc[0, 0], rc[0, 1]])
        return self.region(rid) if rid else None

    def find(self, label: str) -> list[Region]:
        """Regions whose label, or an object's label inside them, is ``label`` (case-folded)."""
        key = label.strip().lower()
        hits = [r for r in self.regions if r.label.lower() == key]
        hits += [
            r
            for r in self.regions
            if r not in hits and any(o.label.lower() == key for o in r.objects)
        ]
        return hits
