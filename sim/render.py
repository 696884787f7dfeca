"""PNG pictures of worlds and runs (Pillow only).

``render_world(world)`` draws the map (free white, walls black, unknown grey) with each
room tinted and named; ``render_run(run, path)`` adds the chair's true trajectory (green),
its estimated trajectory (red), the guide's path (blue), collisions (magenta crosses) and
the places where the guide spoke (orange dots). One pixel per map cell.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

__all__ = ["render_world", "render_run"]


def _to_px(world, xy: np.ndarray) -> list[tuple[float, float]]:
    g = world.grid
    local = (
        g.origin.inverse_transform_points(np.asarray(xy, dtype=float).reshape(-1, 2)) / g.resolution
    )
    return [(float(u), float(g.height - v)) for u, v in local]


def render_world(world) -> Image.Image:
    g = world.grid
    rgb = np.full((*g.shape, 3), 160, dtype=np.uint8)
    rgb[g.free()] = 255
    rgb[g.occupied()] = 0
    if world.labels is not None:
        ids = world.labels
        palette = np.array(
            [[255, 255, 255]]
            + [[230 - 37 * (i % 3), 230 - 23 * (i % 5), 240 - 29 * (i % 4)] for i in range(1, 256)],
            dtype=np.uint8,
        )
        m = ids > 0
        rgb[m] = palette[ids[m] % 256]
    img = Image.fromarray(np.flipud(rgb).copy(), "RGB")
    draw = ImageDraw.Draw(img)
    for room in world.rooms.values():
        ((u, v),) = _to_px(world, np.array([room.centroid]))
        draw.text((u - 3 * len(room.name), v - 5), room.name, fill=(60, 60, 60))
    return img


def render_run(run, path: str | Path) -> Path:
    world = run.world
    img = render_world(world)
    draw = ImageDraw.Draw(img)
    gt = run.body.groundtruth
    if gt:
        guide = [(r["guide"]["x"], r["guide"]["y"]) for r in gt[::10] if "guide" in r]
        if len(guide) > 1:
            draw.line(_to_px(world, np.array(guide)), fill=(40, 90, 255), width=2)
        true = np.array([(r["x"], r["y"]) for r in gt[::5]])
        if len(true) > 1:
            draw.line(_to_px(world, true), fill=(0, 170, 0), width=3)
    if len(run.estimated) > 1:
        est = run.estimated_world()[::5, 1:3]
        draw.line(_to_px(world, est), fill=(230, 0, 0), width=2)
    for line in run.guide.said:
        ((u, v),) = _to_px(world, np.array([[line.x, line.y]]))
        draw.ellipse((u - 4, v - 4, u + 4, v + 4), fill=(255, 140, 0))
    for c in run.body.collisions:
        ((u, v),) = _to_px(world, np.array([[c.x, c.y]]))
        draw.line((u - 6, v - 6, u + 6, v + 6), fill=(255, 0, 255), width=3)
        draw.line((u - 6, v + 6, u + 6, v - 6), fill=(255, 0, 255), width=3)
    draw.text(
        (8, 8),
        "true: green  estimated: red  guide: blue  speech: orange  bumps: magenta",
        fill=(0, 0, 0),
    )
    path = Path(path)
    img.save(path)
    return path
