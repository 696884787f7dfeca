"""The semantic map a tour produces: regions over an occupancy grid.

A ``SemanticMap`` is one floor: the occupancy grid, a region label image of the same shape
(``labels[row, col]`` = region id, 0 for cells that are not free; row 0 at the bottom like the
grid) and the list of ``Region`` records. A map *bundle* on disk is a folder holding, per floor,
the map_server YAML + PGM, the label image and ``regions.json`` (see docs/formats.md).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from .mapio import MapFormatError, OccupancyGrid, load_map, save_map
from .messages import Pose2D, Tag

__all__ = [
    "Region",
    "Boundary",
    "SemanticMap",
    "BundleFormatError",
    "save_bundle",
    "load_bundle",
    "render_regions",
    "BUNDLE_FORMAT",
    "BUNDLE_VERSION",
]

BUNDLE_FORMAT = "tourguide-map-bundle"
BUNDLE_VERSION = 1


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
class Boundary:
    """Where regions ``a`` and ``b`` (ids, a < b) touch: the midpoint (x, y) of the boundary
    cells (m, map frame), its ``width`` (m) and ``kind`` ("doorway" when narrow, else "open")."""

    a: int
    b: int
    x: float
    y: float
    width: float
    kind: str = "doorway"


@dataclass
class SemanticMap:
    """One floor's grid, region label image and regions (see the module docstring).

    ``boundaries`` are the edges of the region adjacency graph (the topology); ``notes`` are
    human-readable remarks the segmentation made (a tag snapped out of a wall, a duplicate
    label kept as two places ...).
    """

    grid: OccupancyGrid
    labels: np.ndarray
    regions: list[Region] = field(default_factory=list)
    floor: str = "1"
    boundaries: list[Boundary] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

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


# --------------------------------------------------------------------------- map bundle


class BundleFormatError(ValueError):
    """A map bundle on disk is malformed (the message names the file and the field)."""


def _floor_dir(floor: str) -> str:
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", floor.strip()) or "floor"
    return f"floor_{safe}"


def _tag_to_json(tag: Tag) -> dict[str, Any]:
    return {
        "label": tag.label,
        "kind": tag.kind,
        "perspective": tag.perspective,
        "position": tag.position,
        "time": float(tag.time),
        "pose": None if tag.pose is None else [tag.pose.x, tag.pose.y, tag.pose.theta],
        "node": tag.node,
    }


def _tag_from_json(obj: Any, where: str) -> Tag:
    if not isinstance(obj, dict) or "label" not in obj:
        raise BundleFormatError(f"{where}: a tag must be an object with a 'label'")
    pose = obj.get("pose")
    if pose is not None:
        if not (isinstance(pose, list) and len(pose) == 3):
            raise BundleFormatError(f"{where}: field 'pose' must be [x, y, theta] or null")
        pose = Pose2D(*(float(v) for v in pose))
    return Tag(
        label=str(obj["label"]),
        kind=str(obj.get("kind", "place")),
        perspective=str(obj.get("perspective", "guide")),
        position=str(obj.get("position", "at")),
        time=float(obj.get("time", 0.0)),
        pose=pose,
        node=obj.get("node"),
    )


def _palette(n: int) -> np.ndarray:
    """n+1 distinct RGB colours (index 0 unused); golden-angle hues, deterministic."""
    i = np.arange(n + 1)
    h = (i * 0.618033988749895) % 1.0
    s, v = 0.55 + 0.3 * ((i * 7) % 3) / 2, 0.95 - 0.2 * ((i * 5) % 2)
    k = (np.array([5, 3, 1])[None, :] + h[:, None] * 6) % 6
    rgb = v[:, None] - v[:, None] * s[:, None] * np.clip(np.minimum(k, 4 - k), 0, 1)
    return (rgb * 255).astype(np.uint8)


def render_regions(smap: SemanticMap, scale: int = 1) -> Image.Image:
    """An RGB picture of the floor: walls black, unknown grey, regions coloured, each region's
    label (or "#id") written at its goal point, doorways marked with a small white square."""
    grid = smap.grid
    labels = smap.labels
    n = int(labels.max()) if labels.size else 0
    pal = _palette(max(n, 1))
    img = np.full(labels.shape + (3,), 200, dtype=np.uint8)
    img[grid.free()] = 255
    img[grid.occupied()] = 0
    lab = labels > 0
    img[lab] = pal[labels[lab]]
    pic = Image.fromarray(np.flipud(img), mode="RGB")
    if scale > 1:
        pic = pic.resize((pic.width * scale, pic.height * scale), Image.NEAREST)
    draw = ImageDraw.Draw(pic)
    font = ImageFont.load_default()
    h = labels.shape[0]

    def to_px(x: float, y: float) -> tuple[float, float]:
        rc = grid.world_to_cell(np.array([[x, y]]))[0]
        return ((rc[1] + 0.5) * scale, (h - rc[0] - 0.5) * scale)

    for b in smap.boundaries:
        if b.kind == "doorway":
            px, py = to_px(b.x, b.y)
            draw.rectangle([px - 2, py - 2, px + 2, py + 2], outline=(255, 255, 255))
    for r in smap.regions:
        x, y = r.goal if r.goal is not None else r.centroid
        px, py = to_px(x, y)
        text = r.label or f"#{r.id}"
        draw.text(
            (px, py),
            text,
            fill=(0, 0, 0),
            font=font,
            anchor="mm",
            stroke_width=2,
            stroke_fill=(255, 255, 255),
        )
    return pic


def _region_to_json(r: Region) -> dict[str, Any]:
    return {
        "id": r.id,
        "label": r.label,
        "type": r.type,
        "centroid": [float(r.centroid[0]), float(r.centroid[1])],
        "area": float(r.area),
        "goal": None if r.goal is None else [float(r.goal[0]), float(r.goal[1])],
        "tags": [_tag_to_json(t) for t in r.tags],
        "objects": [_tag_to_json(t) for t in r.objects],
        "neighbours": [int(v) for v in r.neighbours],
    }


def save_bundle(maps: list[SemanticMap], out_dir: str | Path) -> Path:
    """Write the floors ``maps`` as a map bundle in ``out_dir`` (created); returns the path of
    ``bundle.json``. Layout (docs/formats.md, "Map bundle"): ``bundle.json`` lists the floors;
    each floor's folder ``floor_<name>/`` holds ``map.yaml`` + ``map.pgm`` (map_server),
    ``labels.png`` (16-bit region ids, row 0 at the top like the map image, 0 = not free),
    ``regions.json`` and ``regions.png`` (the coloured, named view)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = [m.floor for m in maps]
    if len(set(names)) != len(names):
        raise ValueError(f"save_bundle: floor names must be unique, got {names}")
    floors = []
    for smap in maps:
        if smap.labels.shape != smap.grid.shape:
            raise ValueError(
                f"save_bundle: floor {smap.floor!r}: labels {smap.labels.shape} do not match "
                f"the grid {smap.grid.shape}"
            )
        if smap.labels.size and int(smap.labels.max()) > 65535:
            raise ValueError(f"save_bundle: floor {smap.floor!r}: more than 65535 regions")
        sub = _floor_dir(smap.floor)
        d = out / sub
        d.mkdir(parents=True, exist_ok=True)
        save_map(smap.grid, d / "map.yaml")
        Image.fromarray(np.flipud(smap.labels).astype(np.uint16)).save(d / "labels.png")
        doc = {
            "floor": smap.floor,
            "map": "map.yaml",
            "labels": "labels.png",
            "regions": [_region_to_json(r) for r in smap.regions],
            "boundaries": [
                {"a": b.a, "b": b.b, "x": b.x, "y": b.y, "width": b.width, "kind": b.kind}
                for b in smap.boundaries
            ],
            "notes": list(smap.notes),
        }
        (d / "regions.json").write_text(json.dumps(doc, indent=2), encoding="utf-8")
        render_regions(smap).save(d / "regions.png")
        floors.append({"name": smap.floor, "dir": sub})
    index = {"format": BUNDLE_FORMAT, "version": BUNDLE_VERSION, "floors": floors}
    path = out / "bundle.json"
    path.write_text(json.dumps(index, indent=2), encoding="utf-8")
    return path


def _field(obj: dict, key: str, where: str, kind: type | tuple[type, ...]):
    if key not in obj:
        raise BundleFormatError(f"{where}: missing field '{key}'")
    value = obj[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise BundleFormatError(
            f"{where}: field '{key}' has the wrong type ({type(value).__name__})"
        )
    return value


def _point(value: Any, where: str, key: str) -> tuple[float, float]:
    if not (isinstance(value, list) and len(value) == 2):
        raise BundleFormatError(f"{where}: field '{key}' must be [x, y]")
    try:
        return (float(value[0]), float(value[1]))
    except (TypeError, ValueError) as exc:
        raise BundleFormatError(f"{where}: field '{key}' must hold two numbers") from exc


def _load_floor(d: Path, name: str) -> SemanticMap:
    rpath = d / "regions.json"
    try:
        doc = json.loads(rpath.read_text(encoding="utf-8"))
    except OSError as exc:
        raise BundleFormatError(f"{rpath}: cannot read: {exc.strerror}") from exc
    except json.JSONDecodeError as exc:
        raise BundleFormatError(f"{rpath}: line {exc.lineno}: not valid JSON: {exc.msg}") from exc
    if not isinstance(doc, dict):
        raise BundleFormatError(f"{rpath}: expected a JSON object")
    try:
        grid = load_map(d / str(doc.get("map", "map.yaml")))
    except MapFormatError as exc:
        raise BundleFormatError(str(exc)) from exc
    lpath = d / str(doc.get("labels", "labels.png"))
    try:
        with Image.open(lpath) as img:
            labels = np.flipud(np.asarray(img)).astype(np.int32)
    except OSError as exc:
        raise BundleFormatError(f"{lpath}: cannot read the label image: {exc}") from exc
    if labels.ndim != 2 or labels.shape != grid.shape:
        raise BundleFormatError(
            f"{lpath}: label image is {labels.shape[::-1]} (w×h) but the map is {grid.shape[::-1]}"
        )
    regions = []
    for i, obj in enumerate(_field(doc, "regions", str(rpath), list)):
        where = f"{rpath}: regions[{i}]"
        if not isinstance(obj, dict):
            raise BundleFormatError(f"{where}: expected an object")
        rid = _field(obj, "id", where, int)
        if rid <= 0:
            raise BundleFormatError(f"{where}: field 'id' must be > 0, got {rid}")
        goal = obj.get("goal")
        regions.append(
            Region(
                id=rid,
                label=str(obj.get("label", "")),
                type=str(obj.get("type", "room")),
                centroid=_point(_field(obj, "centroid", where, list), where, "centroid"),
                area=float(_field(obj, "area", where, (int, float))),
                tags=[_tag_from_json(t, f"{where}.tags") for t in obj.get("tags", [])],
                objects=[_tag_from_json(t, f"{where}.objects") for t in obj.get("objects", [])],
                neighbours=[int(v) for v in obj.get("neighbours", [])],
                goal=None if goal is None else _point(goal, where, "goal"),
            )
        )
    ids = {r.id for r in regions}
    if len(ids) != len(regions):
        raise BundleFormatError(f"{rpath}: field 'regions': duplicate region ids")
    present = set(np.unique(labels).tolist()) - {0}
    missing = sorted(present - ids)
    if missing:
        raise BundleFormatError(
            f"{lpath}: region ids {missing[:5]} appear in the image but not in {rpath.name}"
        )
    boundaries = []
    for i, b in enumerate(doc.get("boundaries", [])):
        where = f"{rpath}: boundaries[{i}]"
        try:
            boundaries.append(
                Boundary(
                    int(b["a"]),
                    int(b["b"]),
                    float(b["x"]),
                    float(b["y"]),
                    float(b["width"]),
                    str(b.get("kind", "doorway")),
                )
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise BundleFormatError(f"{where}: needs a, b, x, y, width ({exc})") from exc
    notes = [str(n) for n in doc.get("notes", [])]
    return SemanticMap(grid, labels, regions, str(doc.get("floor", name)), boundaries, notes)


def load_bundle(path: str | Path) -> list[SemanticMap]:
    """Read a map bundle folder written by ``save_bundle`` (one SemanticMap per floor, in the
    order of ``bundle.json``); ``path`` is the folder or its ``bundle.json`` (what
    ``save_bundle`` returns). Raises BundleFormatError naming the file and field."""
    root = Path(path)
    if root.name == "bundle.json" and root.is_file():
        root = root.parent
    ipath = root / "bundle.json"
    try:
        index = json.loads(ipath.read_text(encoding="utf-8"))
    except OSError as exc:
        raise BundleFormatError(f"{ipath}: cannot read: {exc.strerror}") from exc
    except json.JSONDecodeError as exc:
        raise BundleFormatError(f"{ipath}: line {exc.lineno}: not valid JSON: {exc.msg}") from exc
    if not isinstance(index, dict) or index.get("format") != BUNDLE_FORMAT:
        raise BundleFormatError(f"{ipath}: field 'format' must be {BUNDLE_FORMAT!r}")
    version = index.get("version")
    if version != BUNDLE_VERSION:
        raise BundleFormatError(f"{ipath}: field 'version': unsupported version {version!r}")
    maps = []
    for i, floor in enumerate(_field(index, "floors", str(ipath), list)):
        where = f"{ipath}: floors[{i}]"
        if not isinstance(floor, dict):
            raise BundleFormatError(f"{where}: expected an object")
        name = str(_field(floor, "name", where, (str, int)))
        sub = str(_field(floor, "dir", where, str))
        maps.append(_load_floor(root / sub, name))
    return maps
