"""Occupancy grids and the ROS map_server file format (YAML + PGM/PNG).

In memory a map is an ``OccupancyGrid``: ``data[row, col]`` is the occupancy probability in
[0, 1], or -1 for unknown, with **row 0 at the bottom** (the map frame's y grows with the row),
``resolution`` metres per cell and ``origin`` the map-frame pose of cell (0, 0)'s lower-left
corner. On disk, map_server's convention is kept: image row 0 is the *top*, pixel values are
read through ``negate``/``occupied_thresh``/``free_thresh`` (trinary mode), and the YAML fields
are ``image``, ``resolution``, ``origin`` [x, y, yaw], ``negate``, ``occupied_thresh``,
``free_thresh`` (and optionally ``mode``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from .messages import Pose2D

__all__ = ["MapFormatError", "OccupancyGrid", "load_map", "save_map", "FREE", "OCCUPIED", "UNKNOWN"]

FREE = 0.0
OCCUPIED = 1.0
UNKNOWN = -1.0


class MapFormatError(ValueError):
    """A map file is malformed or its image and metadata disagree (message names the file)."""


@dataclass
class OccupancyGrid:
    """A 2-D occupancy grid (see the module docstring for the conventions)."""

    data: np.ndarray
    resolution: float = 0.05
    origin: Pose2D = field(default_factory=Pose2D)
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    def occupied(self) -> np.ndarray:
        """Boolean mask of occupied cells."""
        return self.data >= self.occupied_thresh

    def free(self) -> np.ndarray:
        """Boolean mask of free cells (known and below the free threshold)."""
        return (self.data >= 0) & (self.data <= self.free_thresh)

    def unknown(self) -> np.ndarray:
        return self.data < 0

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """Map-frame points (N×2, m) to integer (row, col) cells (N×2); may be out of range."""
        pts = self.origin.inverse_transform_points(np.asarray(xy, dtype=float))
        cols = np.floor(pts[:, 0] / self.resolution).astype(int)
        rows = np.floor(pts[:, 1] / self.resolution).astype(int)
        return np.column_stack([rows, cols])

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        """Integer (row, col) cells (N×2) to the map-frame centres of those cells (N×2, m)."""
        rc = np.asarray(cells, dtype=float).reshape(-1, 2)
        local = np.column_stack(
            [(rc[:, 1] + 0.5) * self.resolution, (rc[:, 0] + 0.5) * self.resolution]
        )
        return self.origin.transform_points(local)

    def in_bounds(self, cells: np.ndarray) -> np.ndarray:
        rc = np.asarray(cells).reshape(-1, 2)
        return (
            (rc[:, 0] >= 0) & (rc[:, 0] < self.height) & (rc[:, 1] >= 0) & (rc[:, 1] < self.width)
        )

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) in metres of an axis-aligned map (origin yaw 0)."""
        return (
            self.origin.x,
            self.origin.x + self.width * self.resolution,
            self.origin.y,
            self.origin.y + self.height * self.resolution,
        )


def _require(meta: dict, key: str, path: Path):
    if key not in meta:
        raise MapFormatError(f"{path}: missing field '{key}'")
    return meta[key]


def load_map(path: str | Path) -> OccupancyGrid:
    """Read a map_server YAML file and the image it names (relative to the YAML's folder).

    Raises MapFormatError naming the file and field on bad or inconsistent metadata.
    """
    path = Path(path)
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise MapFormatError(f"{path}: cannot read: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        raise MapFormatError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(meta, dict):
        raise MapFormatError(f"{path}: expected a mapping of map_server fields")
    image_name = _require(meta, "image", path)
    raw_resolution = _require(meta, "resolution", path)
    try:
        resolution = float(raw_resolution)
    except (TypeError, ValueError) as exc:
        raise MapFormatError(f"{path}: field 'resolution' must be a number") from exc
    if not resolution > 0:
        raise MapFormatError(f"{path}: field 'resolution' must be positive, got {resolution}")
    origin = _require(meta, "origin", path)
    if not (isinstance(origin, list) and len(origin) == 3):
        raise MapFormatError(f"{path}: field 'origin' must be a list [x, y, yaw]")
    try:
        ox, oy, oyaw = (float(v) for v in origin)
    except (TypeError, ValueError) as exc:
        raise MapFormatError(f"{path}: field 'origin' must hold three numbers") from exc
    negate = int(meta.get("negate", 0))
    occ_t = float(meta.get("occupied_thresh", 0.65))
    free_t = float(meta.get("free_thresh", 0.196))
    if not 0 <= free_t < occ_t <= 1:
        raise MapFormatError(
            f"{path}: need 0 <= free_thresh < occupied_thresh <= 1, got {free_t}, {occ_t}"
        )
    mode = str(meta.get("mode", "trinary"))
    if mode not in ("trinary", "scale", "raw"):
        raise MapFormatError(f"{path}: field 'mode' must be trinary, scale or raw, got {mode!r}")
    image_path = (path.parent / str(image_name)).resolve()
    try:
        with Image.open(image_path) as img:
            img.load()
            if img.mode in ("RGBA", "LA"):
                alpha = np.asarray(img.getchannel("A"), dtype=float) / 255.0
            else:
                alpha = None
            pixels = np.asarray(img.convert("L"), dtype=float)
    except OSError as exc:
        raise MapFormatError(f"{path}: field 'image': cannot read {image_path}: {exc}") from exc
    if pixels.size == 0:
        raise MapFormatError(f"{path}: field 'image': {image_path} is empty")
    if mode == "raw":
        prob = pixels / 100.0
        prob[pixels > 100] = UNKNOWN
    else:
        p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
        if mode == "trinary":
            prob = np.full(p.shape, UNKNOWN)
            prob[p > occ_t] = OCCUPIED
            prob[p < free_t] = FREE
        else:
            prob = np.where(p > occ_t, OCCUPIED, np.where(p < free_t, FREE, p))
    if alpha is not None:
        prob[alpha < 0.5] = UNKNOWN
    data = np.flipud(prob).copy()  # image row 0 is the top; our row 0 is the bottom
    return OccupancyGrid(data, resolution, Pose2D(ox, oy, oyaw), occ_t, free_t)


def save_map(grid: OccupancyGrid, yaml_path: str | Path, image_format: str = "pgm") -> Path:
    """Write ``grid`` as map_server YAML + image (trinary: 254 free, 0 occupied, 205 unknown).

    The image is written beside the YAML with the same stem; returns the YAML path.
    """
    yaml_path = Path(yaml_path)
    yaml_path.parent.mkdir(parents=True, exist_ok=True)
    image_path = yaml_path.with_suffix("." + image_format)
    d = np.flipud(grid.data)
    pixels = np.full(d.shape, 205, dtype=np.uint8)
    pixels[(d >= 0) & (d <= grid.free_thresh)] = 254
    pixels[d >= grid.occupied_thresh] = 0
    Image.fromarray(pixels, mode="L").save(image_path)
    meta = {
        "image": image_path.name,
        "resolution": float(grid.resolution),
        "origin": [float(grid.origin.x), float(grid.origin.y), float(grid.origin.theta)],
        "negate": 0,
        "occupied_thresh": float(grid.occupied_thresh),
        "free_thresh": float(grid.free_thresh),
        "mode": "trinary",
    }
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")
    return yaml_path


def angle_of_yaw(yaw: float) -> float:
    """Wrap a map origin's yaw to (-pi, pi]."""
    return math.atan2(math.sin(yaw), math.cos(yaw))
