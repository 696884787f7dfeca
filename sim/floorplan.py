"""A small floor-plan builder: rooms, corridors, doors and furniture rendered to a world.

Coordinates are metres in the map frame (x right/east, y up/north). A plan starts as solid
wall; every room or corridor is an axis-aligned rectangle (its *outer* outline, walls
included) whose interior, shrunk by half the wall thickness on each side, is carved free.
Doors carve an opening through the wall between two spaces; furniture puts occupied
rectangles or discs back inside a room. ``render()`` gives the occupancy grid,
``to_world()`` a ``World`` and ``save()`` the world folder (map YAML + PGM, rooms GeoJSON,
``world.yaml``) in the formats of docs/formats.md.

Example::

    plan = FloorPlan(20, 10, name="tiny")
    plan.room("kitchen", (0, 0, 10, 10))
    plan.room("lounge", (10, 0, 20, 10))
    plan.door((10, 5), vertical=True)           # through the shared wall at x = 10
    plan.furniture_rect((2, 2, 3, 4))
    plan.object("fridge", (8.5, 9.0))
    world = plan.to_world(start=(5, 5, 0))
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..robot.mapio import OccupancyGrid, save_map
from ..robot.messages import Pose2D

__all__ = ["FloorPlan", "Space"]


@dataclass
class Space:
    """A room or corridor: ``name``, ``type`` and the outer rectangle (x0, y0, x1, y1), m."""

    name: str
    type: str
    rect: tuple[float, float, float, float]

    def polygon(self, inset: float) -> list[tuple[float, float]]:
        """The free interior's outline (counter-clockwise, closed), inset from the walls."""
        x0, y0, x1, y1 = self.rect
        x0, y0, x1, y1 = x0 + inset, y0 + inset, x1 - inset, y1 - inset
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]


@dataclass
class FloorPlan:
    """A floor ``width`` × ``height`` (m) built from rectangles; see the module docstring."""

    width: float
    height: float
    name: str = "plan"
    resolution: float = 0.05
    wall: float = 0.15
    margin: float = 1.0
    spaces: list[Space] = field(default_factory=list)
    doors: list[tuple[float, float, float, float]] = field(default_factory=list)
    furniture: list[tuple[str, tuple[float, ...]]] = field(default_factory=list)
    objects: list[dict] = field(default_factory=list)

    # ------------------------------------------------------------------ building
    def room(self, name: str, rect: tuple[float, float, float, float], type: str = "room") -> Space:
        """Add a room with outer rectangle ``rect`` = (x0, y0, x1, y1) in metres."""
        x0, y0, x1, y1 = (float(v) for v in rect)
        if not (x1 > x0 + 2 * self.wall and y1 > y0 + 2 * self.wall):
            raise ValueError(f"space {name!r}: rectangle {rect} is too small or inverted")
        if any(s.name == name for s in self.spaces):
            raise ValueError(f"space {name!r} is defined twice")
        space = Space(name, type, (x0, y0, x1, y1))
        self.spaces.append(space)
        return space

    def corridor(self, name: str, rect: tuple[float, float, float, float]) -> Space:
        """Add a corridor (a space of type "corridor")."""
        return self.room(name, rect, type="corridor")

    def door(self, center: tuple[float, float], vertical: bool, width: float = 1.0) -> None:
        """An opening ``width`` m wide centred at ``center`` through a wall.

        ``vertical`` walls run along y (the door opens in x); horizontal ones along x.
        """
        cx, cy = float(center[0]), float(center[1])
        half, depth = width / 2, self.wall * 1.5
        if vertical:
            self.doors.append((cx - depth, cy - half, cx + depth, cy + half))
        else:
            self.doors.append((cx - half, cy - depth, cx + half, cy + depth))

    def opening(self, rect: tuple[float, float, float, float]) -> None:
        """Carve an arbitrary free rectangle (an open archway between spaces)."""
        self.doors.append(tuple(float(v) for v in rect))  # type: ignore[arg-type]

    def furniture_rect(self, rect: tuple[float, float, float, float]) -> None:
        """An occupied rectangle (table, counter, bed, shelf)."""
        self.furniture.append(("rect", tuple(float(v) for v in rect)))

    def furniture_disc(self, center: tuple[float, float], radius: float) -> None:
        """An occupied disc (round table, pillar, plant)."""
        self.furniture.append(("disc", (float(center[0]), float(center[1]), float(radius))))

    def object(self, name: str, xy: tuple[float, float], room: str | None = None) -> None:
        """A named object at ``xy`` (m); ``room`` defaults to the space holding it."""
        if room is None:
            room = self.space_at(xy)
        self.objects.append({"name": name, "position": [float(xy[0]), float(xy[1])], "room": room})

    def space_at(self, xy: tuple[float, float]) -> str:
        """The name of the space whose outer rectangle holds ``xy`` ("" if none)."""
        for s in self.spaces:
            x0, y0, x1, y1 = s.rect
            if x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1:
                return s.name
        return ""

    # ------------------------------------------------------------------ rendering
    def _cells(self, rect: tuple[float, float, float, float]) -> tuple[slice, slice]:
        m, r = self.margin, self.resolution
        x0, y0, x1, y1 = rect
        c0, c1 = int(round((x0 + m) / r)), int(round((x1 + m) / r))
        r0, r1 = int(round((y0 + m) / r)), int(round((y1 + m) / r))
        return slice(max(r0, 0), max(r1, 0)), slice(max(c0, 0), max(c1, 0))

    def render(self) -> OccupancyGrid:
        """The occupancy grid (row 0 at the bottom; origin at (-margin, -margin))."""
        r = self.resolution
        h = int(round((self.height + 2 * self.margin) / r))
        w = int(round((self.width + 2 * self.margin) / r))
        data = np.full((h, w), 1.0)
        ht = self.wall / 2
        for s in self.spaces:
            x0, y0, x1, y1 = s.rect
            data[self._cells((x0 + ht, y0 + ht, x1 - ht, y1 - ht))] = 0.0
        for d in self.doors:
            data[self._cells(d)] = 0.0
        rows, cols = np.mgrid[0:h, 0:w]
        for kind, p in self.furniture:
            if kind == "rect":
                data[self._cells(p)] = 1.0  # type: ignore[arg-type]
            else:
                cx, cy, rad = p
                xs = (cols + 0.5) * r - self.margin
                ys = (rows + 0.5) * r - self.margin
                data[(xs - cx) ** 2 + (ys - cy) ** 2 <= rad**2] = 1.0
        return OccupancyGrid(data, r, Pose2D(-self.margin, -self.margin, 0.0))

    def rooms_geojson(self) -> dict:
        """The spaces as a GeoJSON FeatureCollection (interior polygons, ``name``/``type``)."""
        feats = []
        for s in self.spaces:
            feats.append(
                {
                    "type": "Feature",
                    "properties": {"name": s.name, "type": s.type},
                    "geometry": {
                        "type": "Polygon",
                        "coordinates": [[list(p) for p in s.polygon(self.wall / 2)]],
                    },
                }
            )
        return {"type": "FeatureCollection", "features": feats}

    def area(self) -> float:
        """Total free interior area (m²) of the spaces, furniture not subtracted."""
        ht = self.wall / 2
        return sum(
            (s.rect[2] - s.rect[0] - 2 * ht) * (s.rect[3] - s.rect[1] - 2 * ht) for s in self.spaces
        )

    def save(self, folder: str | Path, start: tuple[float, float, float]) -> Path:
        """Write the world folder: ``map.yaml`` + ``map.pgm``, ``rooms.geojson``, ``world.yaml``.

        Returns the path of ``world.yaml``. Output is byte-for-byte deterministic.
        """
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        save_map(self.render(), folder / "map.yaml")
        (folder / "rooms.geojson").write_text(
            json.dumps(self.rooms_geojson(), indent=1) + "\n", encoding="utf-8"
        )
        meta = {
            "name": self.name,
            "map": "map.yaml",
            "rooms": "rooms.geojson",
            "start": [float(start[0]), float(start[1]), float(start[2])],
            "objects": self.objects,
        }
        path = folder / "world.yaml"
        path.write_text(
            "# Generated by tourguide.sim.builtin_worlds; edit the generator, not this file.\n"
            + yaml.safe_dump(meta, sort_keys=False, default_flow_style=None),
            encoding="utf-8",
        )
        return path

    def to_world(self, start: tuple[float, float, float]):
        """The plan as an in-memory ``World`` (no files written)."""
        from .world import Room, World, WorldObject

        rooms = [Room(s.name, s.type, np.array(s.polygon(self.wall / 2))[:-1]) for s in self.spaces]
        objects = [
            WorldObject(o["name"], (o["position"][0], o["position"][1]), o["room"])
            for o in self.objects
        ]
        return World(
            name=self.name,
            grid=self.render(),
            rooms={r.name: r for r in rooms},
            objects={o.name: o for o in objects},
            start=Pose2D(*start),
        )
