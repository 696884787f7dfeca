"""Simulator worlds: an occupancy map, named rooms, named objects and a start pose.

A world folder holds ``world.yaml`` (see docs/formats.md, "Worlds")::

    name: care_home
    map: map.yaml                 # ROS map_server YAML + image, relative to world.yaml
    rooms: rooms.geojson          # GeoJSON polygons with properties name/type, or
    # rooms: {image: labels.png, names: {1: kitchen, 2: {name: lounge, type: room}}}
    start: [x, y, theta]          # the chair's start pose (m, m, rad; map frame)
    objects:
      - {name: piano, position: [x, y], room: lounge}   # room optional

Any ROS map can be a world (``World.from_map``), and the room-segmentation benchmark maps
of ../shared/data with their ground-truth images (``World.from_segmentation_map``).
Every format problem raises ``WorldFormatError`` naming the file and the field.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image, ImageDraw
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..robot.mapio import MapFormatError, OccupancyGrid, load_map
from ..robot.messages import Pose2D

__all__ = [
    "WorldFormatError",
    "Room",
    "WorldObject",
    "World",
    "load_world",
    "builtin_world_path",
    "BUILTIN_WORLDS",
]

WORLDS_DIR = Path(__file__).parent / "worlds"
BUILTIN_WORLDS = ("care_home", "office")


class WorldFormatError(ValueError):
    """A world file is malformed or disagrees with its map (message names file and field)."""


@dataclass
class Room:
    """A named room: ``type`` (room, corridor, ...) and its outline ``polygon`` (N×2, m, map
    frame, not closed). Rooms from a label image carry ``label_id`` and no polygon."""

    name: str
    type: str = "room"
    polygon: np.ndarray | None = None
    label_id: int = 0
    centroid: tuple[float, float] = (0.0, 0.0)
    area: float = 0.0
    goal: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class WorldObject:
    """A named object at ``position`` (x, y, m, map frame) in room ``room`` ("" unknown)."""

    name: str
    position: tuple[float, float]
    room: str = ""


@dataclass
class World:
    """A simulator world (see the module docstring). Rooms and objects are looked up by name:
    ``world.rooms["kitchen"]``, ``world.room("Kitchen")`` (case-folded), ``world.place(name)``.

    Derived data are computed once: ``labels`` (room id per cell, 0 none, row 0 at the bottom),
    ``distance`` (m from each cell centre to the nearest non-free cell) and a path planner.
    """

    name: str
    grid: OccupancyGrid
    rooms: dict[str, Room] = field(default_factory=dict)
    objects: dict[str, WorldObject] = field(default_factory=dict)
    start: Pose2D = field(default_factory=Pose2D)
    path: Path | None = None
    labels: np.ndarray | None = None
    _distance: np.ndarray | None = field(default=None, repr=False)
    _graphs: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.labels is None:
            self.labels = self._rasterize_rooms()
        self._room_by_id = {}
        for i, room in enumerate(self.rooms.values(), start=1):
            if room.label_id == 0:
                room.label_id = i
            self._room_by_id[room.label_id] = room
        self._finish_rooms()

    # ------------------------------------------------------------------ rooms
    def _rasterize_rooms(self) -> np.ndarray:
        g = self.grid
        img = Image.new("I", (g.width, g.height), 0)
        draw = ImageDraw.Draw(img)
        for i, room in enumerate(self.rooms.values(), start=1):
            if room.polygon is None:
                continue
            room.label_id = room.label_id or i
            local = g.origin.inverse_transform_points(room.polygon) / g.resolution
            # image x = column, image y = row (row 0 bottom here; flipped at the end)
            draw.polygon([(float(x), float(y)) for x, y in local], fill=room.label_id)
        labels = np.asarray(img, dtype=np.int32).copy()
        labels[~g.free()] = 0
        return labels

    def _finish_rooms(self) -> None:
        g = self.grid
        assert self.labels is not None
        ids = np.arange(1, max(self._room_by_id, default=0) + 1)
        if len(ids) == 0:
            return
        counts = ndimage.sum_labels(np.ones_like(self.labels), self.labels, ids)
        centres = ndimage.center_of_mass(np.ones_like(self.labels), self.labels, ids)
        mr = np.array([c[0] for c in centres])
        mc = np.array([c[1] for c in centres])
        dist = self.distance
        boxes = ndimage.find_objects(self.labels)
        for rid, n, r, c in zip(ids, counts, mr, mc, strict=True):
            room = self._room_by_id.get(int(rid))
            if room is None or n == 0 or rid > len(boxes) or boxes[rid - 1] is None:
                continue
            room.area = float(n * g.resolution**2)
            cx, cy = g.cell_to_world(np.array([[r, c]]))[0]
            room.centroid = (float(cx), float(cy))
            # the goal: a cell of the room far from walls (up to 1.2 m) and near the centroid
            sr, sc = boxes[rid - 1]
            mask = self.labels[sr, sc] == rid
            rr, cc = np.indices(mask.shape)
            rr, cc = rr + sr.start, cc + sc.start
            score = np.minimum(dist[sr, sc], 1.2) - 0.02 * np.hypot(rr - r, cc - c) * g.resolution
            score[~mask] = -np.inf
            k = int(np.argmax(score))
            gr, gc = rr.flat[k], cc.flat[k]
            gx, gy = g.cell_to_world(np.array([[gr, gc]]))[0]
            room.goal = (float(gx), float(gy))

    def room(self, name: str) -> Room:
        """The room called ``name`` (case-folded); KeyError lists the known names."""
        key = name.strip().lower()
        for room in self.rooms.values():
            if room.name.lower() == key:
                return room
        raise KeyError(f"world {self.name!r} has no room {name!r} (rooms: {', '.join(self.rooms)})")

    def room_ids(self, xy: np.ndarray) -> np.ndarray:
        """The room label id (0: no room, or off the map) at each map-frame point (N×2)."""
        rc = self.grid.world_to_cell(np.asarray(xy, dtype=float).reshape(-1, 2))
        ok = self.grid.in_bounds(rc)
        out = np.zeros(len(rc), dtype=np.int64)
        if self.labels is not None:
            out[ok] = self.labels[rc[ok, 0], rc[ok, 1]]
        return out

    def room_at(self, x: float, y: float) -> Room | None:
        """The room holding map-frame point (x, y), or None."""
        rc = self.grid.world_to_cell(np.array([[x, y]]))
        if not self.grid.in_bounds(rc)[0]:
            return None
        assert self.labels is not None
        return self._room_by_id.get(int(self.labels[rc[0, 0], rc[0, 1]]))

    def place(self, name: str) -> tuple[float, float]:
        """A walkable point for a room or object name: a room's goal, or the free point
        nearest an object (objects usually stand against walls or on furniture)."""
        key = name.strip().lower()
        for room in self.rooms.values():
            if room.name.lower() == key:
                return room.goal
        for obj in self.objects.values():
            if obj.name.lower() == key:
                return self.nearest_clear(obj.position, 0.45)
        raise KeyError(
            f"world {self.name!r} has no room or object {name!r} "
            f"(rooms: {', '.join(self.rooms)}; objects: {', '.join(self.objects)})"
        )

    # ------------------------------------------------------------------ geometry
    @property
    def distance(self) -> np.ndarray:
        """Distance (m) from each cell centre to the nearest non-free cell (0 inside)."""
        if self._distance is None:
            free = self.grid.free()
            self._distance = ndimage.distance_transform_edt(free) * self.grid.resolution
        return self._distance

    def clearance(self, xy: np.ndarray) -> np.ndarray:
        """Distance (m) to the nearest obstacle at map-frame points (N×2); 0 off the map."""
        rc = self.grid.world_to_cell(np.asarray(xy, dtype=float).reshape(-1, 2))
        ok = self.grid.in_bounds(rc)
        out = np.zeros(len(rc))
        out[ok] = self.distance[rc[ok, 0], rc[ok, 1]]
        return out

    def clearance_at(self, x: float, y: float) -> float:
        """Scalar ``clearance`` for one point (fast path for agents stepping every frame)."""
        g = self.grid
        col = math.floor((x - g.origin.x) / g.resolution)
        row = math.floor((y - g.origin.y) / g.resolution)
        if 0 <= row < g.height and 0 <= col < g.width:
            return float(self.distance[row, col])
        return 0.0

    def nearest_clear(self, xy: tuple[float, float], clearance: float) -> tuple[float, float]:
        """The cell centre nearest ``xy`` with at least ``clearance`` m to obstacles."""
        ok = self.distance >= clearance
        if not ok.any():
            raise ValueError(f"world {self.name!r}: no point has {clearance} m clearance")
        rc = self.grid.world_to_cell(np.array([xy]))[0]
        rows, cols = np.nonzero(ok)
        k = int(np.argmin((rows - rc[0]) ** 2 + (cols - rc[1]) ** 2))
        p = self.grid.cell_to_world(np.array([[rows[k], cols[k]]]))[0]
        return (float(p[0]), float(p[1]))

    # ------------------------------------------------------------------ planning
    def _graph(self, clearance: float):
        key = round(clearance, 3)
        if key in self._graphs:
            return self._graphs[key]
        g = self.grid
        step = max(1, int(round(0.2 / g.resolution)))
        ok = (self.distance >= clearance)[step // 2 :: step, step // 2 :: step]
        h, w = ok.shape
        idx = -np.ones(ok.shape, dtype=np.int64)
        idx[ok] = np.arange(int(ok.sum()))
        rows, cols, wts = [], [], []
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            a = idx[0 : h - dr, max(0, -dc) : w - max(0, dc)]
            b = idx[dr:h, max(0, dc) : w + min(0, dc)]
            m = (a >= 0) & (b >= 0)
            rows.append(a[m])
            cols.append(b[m])
            wts.append(np.full(int(m.sum()), float(np.hypot(dr, dc))))
        n = int(ok.sum())
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        wv = np.concatenate(wts)
        mat = coo_matrix(
            (np.concatenate([wv, wv]), (np.concatenate([r, c]), np.concatenate([c, r]))),
            shape=(n, n),
        ).tocsr()
        comp, ncomp = ndimage.label(ok, structure=np.ones((3, 3)))
        self._graphs[key] = (step, ok, idx, mat, comp)
        return self._graphs[key]

    def _coarse(self, xy: tuple[float, float], clearance: float) -> tuple[int, int]:
        step, ok, idx, _m, _c = self._graph(clearance)
        rc = self.grid.world_to_cell(np.array([xy]))[0]
        cr, cc = int(rc[0]) // step, int(rc[1]) // step
        if 0 <= cr < ok.shape[0] and 0 <= cc < ok.shape[1] and ok[cr, cc]:
            return cr, cc
        rows, cols = np.nonzero(ok)
        if len(rows) == 0:
            raise ValueError(f"world {self.name!r}: nowhere has {clearance} m clearance")
        d2 = (rows - cr) ** 2 + (cols - cc) ** 2
        k = int(np.argmin(d2))
        if d2[k] * (step * self.grid.resolution) ** 2 > 1.0:
            raise ValueError(f"point ({xy[0]:.2f}, {xy[1]:.2f}) is not in free space")
        return int(rows[k]), int(cols[k])

    def reachable(
        self, a: tuple[float, float], b: tuple[float, float], clearance: float = 0.4
    ) -> bool:
        """Whether a body needing ``clearance`` m to walls can travel from ``a`` to ``b``."""
        try:
            ca = self._coarse(a, clearance)
            cb = self._coarse(b, clearance)
        except ValueError:
            return False
        comp = self._graph(clearance)[4]
        return bool(comp[ca] == comp[cb] and comp[ca] > 0)

    def plan(
        self, a: tuple[float, float], b: tuple[float, float], clearance: float = 0.4
    ) -> np.ndarray:
        """A collision-free path (K×2, m) from ``a`` to ``b`` keeping ``clearance`` m from
        walls where it can, shortened by line-of-sight. ValueError when unreachable."""
        step, ok, idx, mat, _comp = self._graph(clearance)
        ca, cb = self._coarse(a, clearance), self._coarse(b, clearance)
        if not self.reachable(a, b, clearance):
            raise ValueError(
                f"({b[0]:.2f}, {b[1]:.2f}) is not reachable from ({a[0]:.2f}, {a[1]:.2f})"
            )
        src, dst = int(idx[ca]), int(idx[cb])
        _d, pred = dijkstra(mat, indices=dst, return_predecessors=True)
        nodes = [src]
        while nodes[-1] != dst:
            nxt = int(pred[nodes[-1]])
            if nxt < 0:
                raise ValueError("planner failed")
            nodes.append(nxt)
        coarse_rc = np.argwhere(ok)[nodes]
        fine_rc = coarse_rc * step + step // 2
        pts = self.grid.cell_to_world(fine_rc)
        pts = (
            np.vstack([np.asarray(a, float), pts[1:-1], np.asarray(b, float)])
            if len(pts) > 1
            else np.array([a, b], float)
        )
        return self._shortcut(pts, clearance)

    def segment_clear(self, p: np.ndarray, q: np.ndarray, clearance: float) -> bool:
        """Whether every point of segment p–q keeps ``clearance`` m from obstacles."""
        n = max(2, int(np.hypot(*(q - p)) / (self.grid.resolution * 2)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        return bool(np.all(self.clearance(p + t * (q - p)) >= clearance))

    def _shortcut(self, pts: np.ndarray, clearance: float) -> np.ndarray:
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = len(pts) - 1
            while j > i + 1 and not self.segment_clear(pts[i], pts[j], clearance):
                j = (i + j) // 2 if j - i > 8 else j - 1
            out.append(pts[j])
            i = j
        return np.array(out)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_map(cls, map_yaml: str | Path, name: str | None = None) -> World:
        """Any ROS map_server map as a world without rooms; start at the clearest point."""
        grid = load_map(map_yaml)
        w = cls(name or Path(map_yaml).stem, grid, path=Path(map_yaml))
        k = int(np.argmax(w.distance))
        p = grid.cell_to_world(np.array([[k // grid.width, k % grid.width]]))[0]
        w.start = Pose2D(float(p[0]), float(p[1]), 0.0)
        return w

    @classmethod
    def from_segmentation_map(
        cls, map_yaml: str | Path, gt_image: str | Path, min_pixels: int = 101
    ) -> World:
        """A room-segmentation benchmark map: rooms are the 4-connected components of the
        ground-truth image's pixels > 250 with at least ``min_pixels`` pixels ("room 1" ...)."""
        grid = load_map(map_yaml)
        try:
            with Image.open(gt_image) as img:
                gt = np.flipud(np.asarray(img.convert("L")))
        except OSError as exc:
            raise WorldFormatError(f"{gt_image}: cannot read ground-truth image: {exc}") from exc
        if gt.shape != grid.shape:
            raise WorldFormatError(
                f"{gt_image}: image is {gt.shape[1]}x{gt.shape[0]} but map {map_yaml} is "
                f"{grid.width}x{grid.height}"
            )
        comp, n = ndimage.label(gt > 250)
        sizes = ndimage.sum_labels(np.ones_like(comp), comp, np.arange(1, n + 1))
        labels = np.zeros_like(comp, dtype=np.int32)
        rooms: dict[str, Room] = {}
        k = 0
        for i, s in enumerate(sizes, start=1):
            if s >= min_pixels:
                k += 1
                labels[comp == i] = k
                rooms[f"room {k}"] = Room(f"room {k}", "room", None, k)
        labels[~grid.free()] = 0
        w = cls(Path(map_yaml).stem, grid, rooms, labels=labels, path=Path(map_yaml))
        best = max(rooms.values(), key=lambda r: r.area) if rooms else None
        if best is not None:
            w.start = Pose2D(*best.goal, 0.0)
        return w


def builtin_world_path(name: str) -> Path:
    """The ``world.yaml`` of a built-in world (``care_home``, ``office``)."""
    if name not in BUILTIN_WORLDS:
        raise WorldFormatError(
            f"no built-in world {name!r} (built-in: {', '.join(BUILTIN_WORLDS)})"
        )
    return WORLDS_DIR / name / "world.yaml"


def _field(meta: dict, key: str, path: Path, kind: type | tuple[type, ...] | None = None) -> Any:
    if key not in meta:
        raise WorldFormatError(f"{path}: missing field '{key}'")
    value = meta[key]
    if kind is not None and not isinstance(value, kind):
        raise WorldFormatError(f"{path}: field '{key}' has the wrong type ({type(value).__name__})")
    return value


def _pose(value: Any, path: Path, where: str) -> Pose2D:
    if not (isinstance(value, list | tuple) and len(value) in (2, 3)):
        raise WorldFormatError(f"{path}: field '{where}' must be [x, y] or [x, y, theta]")
    try:
        nums = [float(v) for v in value]
    except (TypeError, ValueError) as exc:
        raise WorldFormatError(f"{path}: field '{where}' must hold numbers") from exc
    return Pose2D(nums[0], nums[1], nums[2] if len(nums) == 3 else 0.0)


def _load_geojson(path: Path, world_yaml: Path) -> dict[str, Room]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise WorldFormatError(
            f"{world_yaml}: field 'rooms': cannot read {path}: {exc.strerror}"
        ) from exc
    except json.JSONDecodeError as exc:
        raise WorldFormatError(f"{path}: line {exc.lineno}: not valid JSON: {exc.msg}") from exc
    feats = doc.get("features") if isinstance(doc, dict) else None
    if not isinstance(feats, list):
        raise WorldFormatError(f"{path}: expected a GeoJSON FeatureCollection with 'features'")
    rooms: dict[str, Room] = {}
    for i, f in enumerate(feats):
        where = f"{path}: features[{i}]"
        props = (f or {}).get("properties") or {}
        name = props.get("name")
        if not isinstance(name, str) or not name.strip():
            raise WorldFormatError(f"{where}: missing field 'properties.name'")
        if name in rooms:
            raise WorldFormatError(f"{where}: room name {name!r} is used twice")
        geom = f.get("geometry") or {}
        if geom.get("type") != "Polygon":
            raise WorldFormatError(f"{where}: field 'geometry.type' must be 'Polygon'")
        try:
            ring = np.asarray(geom["coordinates"][0], dtype=float)
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise WorldFormatError(
                f"{where}: field 'geometry.coordinates' is not a ring of [x, y]"
            ) from exc
        if ring.ndim != 2 or ring.shape[1] < 2 or len(ring) < 3:
            raise WorldFormatError(f"{where}: field 'geometry.coordinates' needs at least 3 points")
        ring = ring[:, :2]
        if np.allclose(ring[0], ring[-1]):
            ring = ring[:-1]
        rooms[name] = Room(name, str(props.get("type", "room")), ring)
    return rooms


def _load_label_rooms(spec: dict, base: Path, world_yaml: Path, grid: OccupancyGrid):
    image = _field(spec, "image", world_yaml, str)
    names = spec.get("names", {})
    if not isinstance(names, dict):
        raise WorldFormatError(f"{world_yaml}: field 'rooms.names' must map ids to names")
    try:
        with Image.open(base / image) as img:
            labels = np.flipud(np.asarray(img)).astype(np.int32)
    except OSError as exc:
        raise WorldFormatError(
            f"{world_yaml}: field 'rooms.image': cannot read {base / image}"
        ) from exc
    if labels.ndim != 2:
        raise WorldFormatError(f"{world_yaml}: field 'rooms.image': {image} must be single-channel")
    if labels.shape != grid.shape:
        raise WorldFormatError(
            f"{world_yaml}: field 'rooms.image': {image} is {labels.shape[1]}x{labels.shape[0]} "
            f"pixels but the map is {grid.width}x{grid.height}"
        )
    rooms: dict[str, Room] = {}
    present = set(np.unique(labels).tolist()) - {0}
    for key, val in names.items():
        try:
            rid = int(key)
        except ValueError as exc:
            raise WorldFormatError(
                f"{world_yaml}: field 'rooms.names': id {key!r} is not an integer"
            ) from exc
        if rid not in present:
            raise WorldFormatError(
                f"{world_yaml}: field 'rooms.names.{key}': no pixel of {image} has id {rid}"
            )
        name, rtype = (
            (val, "room") if isinstance(val, str) else (val.get("name"), val.get("type", "room"))
        )
        if not isinstance(name, str):
            raise WorldFormatError(f"{world_yaml}: field 'rooms.names.{key}' needs a name")
        rooms[name] = Room(name, str(rtype), None, rid)
    labels[~grid.free()] = 0
    return rooms, labels


_BUILTIN_CACHE: dict[str, World] = {}


def load_world(path: str | Path) -> World:
    """Load a world: a ``world.yaml``, a world folder, a built-in name, or a bare map YAML.

    Built-in worlds loaded by name are cached per process (treat a World as read-only).
    """
    if isinstance(path, str) and path in BUILTIN_WORLDS:
        if path not in _BUILTIN_CACHE:
            _BUILTIN_CACHE[path] = _load_world(builtin_world_path(path))
        return _BUILTIN_CACHE[path]
    return _load_world(path)


def _load_world(path: str | Path) -> World:
    path = Path(path)
    if path.is_dir():
        path = path / "world.yaml"
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise WorldFormatError(f"{path}: cannot read world: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}: " if mark is not None else ""
        raise WorldFormatError(f"{path}: {line}not valid YAML") from exc
    if not isinstance(meta, dict):
        raise WorldFormatError(f"{path}: expected a mapping")
    if "image" in meta and "map" not in meta:
        try:
            return World.from_map(path)
        except MapFormatError as exc:
            raise WorldFormatError(str(exc)) from exc
    known = {"name", "map", "rooms", "start", "objects"}
    for key in meta:
        if key not in known:
            raise WorldFormatError(
                f"{path}: unknown field '{key}' (known: {', '.join(sorted(known))})"
            )
    base = path.parent
    map_name = _field(meta, "map", path, str)
    try:
        grid = load_map(base / map_name)
    except MapFormatError as exc:
        raise WorldFormatError(f"{path}: field 'map': {exc}") from exc
    rooms_spec = meta.get("rooms")
    labels = None
    rooms: dict[str, Room] = {}
    if isinstance(rooms_spec, str):
        rooms = _load_geojson(base / rooms_spec, path)
    elif isinstance(rooms_spec, dict):
        rooms, labels = _load_label_rooms(rooms_spec, base, path, grid)
    elif rooms_spec is not None:
        raise WorldFormatError(
            f"{path}: field 'rooms' must be a GeoJSON file name or {{image, names}}"
        )
    xmin, xmax, ymin, ymax = grid.extent
    for room in rooms.values():
        if room.polygon is not None:
            p = room.polygon
            if (
                p[:, 0].min() < xmin - 1e-6
                or p[:, 0].max() > xmax + 1e-6
                or p[:, 1].min() < ymin - 1e-6
                or p[:, 1].max() > ymax + 1e-6
            ):
                raise WorldFormatError(f"{path}: room {room.name!r} lies outside the map's extent")
    objects: dict[str, WorldObject] = {}
    for i, o in enumerate(meta.get("objects") or []):
        if not isinstance(o, dict) or not isinstance(o.get("name"), str):
            raise WorldFormatError(f"{path}: field 'objects[{i}].name' missing")
        pos = _pose(o.get("position"), path, f"objects[{i}].position")
        if not (xmin <= pos.x <= xmax and ymin <= pos.y <= ymax):
            raise WorldFormatError(f"{path}: field 'objects[{i}].position' is outside the map")
        objects[o["name"]] = WorldObject(o["name"], (pos.x, pos.y), str(o.get("room", "") or ""))
    world = World(
        str(meta.get("name", path.parent.name)), grid, rooms, objects, path=path, labels=labels
    )
    if "start" in meta:
        world.start = _pose(meta["start"], path, "start")
        if world.clearance(np.array([[world.start.x, world.start.y]]))[0] < 0.3:
            raise WorldFormatError(
                f"{path}: field 'start': the chair would start in or against a wall"
            )
    for room in rooms.values():
        if room.area == 0:
            raise WorldFormatError(f"{path}: room {room.name!r} covers no free cell of the map")
    return world
