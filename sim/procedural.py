"""A seeded procedural floor-plan generator and random tours through its rooms.

``procedural_plan(seed, n_rooms)``: a hallway 2.6–3.2 m wide with rooms on both sides
(widths 4–9 m, depths 5–9 m), one door (1.2–1.6 m) per room onto the hallway at a random
place along its wall, and a table or a shelf in about half the rooms. Room names are drawn
from the grammar's place list, object names from its object list, so tours can tag them.
``procedural_tour(seed, ...)`` builds that world and a tour visiting at least six rooms
(one of them twice), describing objects, with ``pedestrians`` random walkers.
Same seed, same world and tour.
"""

from __future__ import annotations

import numpy as np

from .floorplan import FloorPlan
from .tour import TourScript, parse_tour_in_world

__all__ = ["procedural_plan", "procedural_tour", "PLACE_NAMES", "OBJECT_NAMES"]

PLACE_NAMES = (
    "kitchen", "lounge", "dining room", "library", "lab", "chapel", "laundry room",
    "activities room", "television room", "living room", "conference room", "copy room",
    "reading room", "mail room", "restroom", "main office", "gym", "music room",
    "waiting room", "sun room", "computer room", "quiet room", "storage room", "workshop",
)  # fmt: skip
OBJECT_NAMES = (
    "piano", "fridge", "coffee machine", "couch", "bookshelf", "printer", "whiteboard",
    "fish tank", "microwave", "vending machine", "plant", "clock", "television", "sink",
)  # fmt: skip


def procedural_plan(seed: int, n_rooms: int = 10) -> tuple[FloorPlan, tuple[float, float, float]]:
    """A random floor (see the module docstring) and the chair's start pose."""
    rng = np.random.default_rng(seed)
    n_rooms = max(4, min(n_rooms, len(PLACE_NAMES)))
    names = list(rng.choice(PLACE_NAMES, size=n_rooms, replace=False))
    hall_w = float(rng.uniform(2.6, 3.2))
    south = names[: n_rooms // 2]
    north = names[n_rooms // 2 :]
    widths_s = rng.uniform(4.0, 9.0, len(south))
    widths_n = rng.uniform(4.0, 9.0, len(north))
    length = float(max(widths_s.sum(), widths_n.sum())) + 2.0
    depth_s = float(rng.uniform(5.0, 9.0))
    depth_n = float(rng.uniform(5.0, 9.0))
    y0, y1 = depth_s, depth_s + hall_w
    plan = FloorPlan(round(length, 2), round(y1 + depth_n, 2), name=f"procedural_{seed}")
    plan.corridor("hallway", (0.0, y0, length, y1))
    objects = list(rng.choice(OBJECT_NAMES, size=min(len(OBJECT_NAMES), n_rooms), replace=False))
    for side, widths, ylo, yhi, wall_y in (
        (south, widths_s, 0.0, y0, y0),
        (north, widths_n, y1, y1 + depth_n, y1),
    ):
        x = 0.0
        for name, w in zip(side, widths, strict=True):
            w = round(float(w), 2)
            plan.room(str(name), (x, ylo, x + w, yhi))
            door_w = float(rng.uniform(1.2, 1.6))
            dx = float(rng.uniform(x + 0.3 + door_w / 2, x + w - 0.3 - door_w / 2))
            plan.door((dx, wall_y), vertical=False, width=door_w)
            far = ylo + 0.6 if ylo == 0.0 else yhi - 0.6
            if rng.random() < 0.5:
                cx = x + w / 2
                plan.furniture_rect(
                    (
                        cx - 0.6,
                        min(far, far + (0.4 if ylo else -0.4)) - 0.2,
                        cx + 0.6,
                        max(far, far + (0.4 if ylo else -0.4)) + 0.2,
                    )
                )
            if objects:
                ox = float(rng.uniform(x + 0.8, x + w - 0.8))
                plan.object(str(objects.pop()), (ox, far), room=str(name))
            x += w
    start = (1.0, (y0 + y1) / 2, 0.0)
    return plan, start


def procedural_tour(seed: int, n_rooms: int = 10, pedestrians: int = 3) -> TourScript:
    """A world from ``procedural_plan`` and a tour through it (see the module docstring)."""
    plan, start = procedural_plan(seed, n_rooms)
    world = plan.to_world(start)
    rng = np.random.default_rng(seed + 10_000)
    rooms = [r for r in world.rooms if r != "hallway"]
    visit = list(rng.permutation(rooms)[: max(6, min(len(rooms), 8))])
    visit.append(visit[int(rng.integers(len(visit) - 1))])  # one room tagged twice
    by_room: dict[str, list[str]] = {}
    for obj in world.objects.values():
        by_room.setdefault(obj.room, []).append(obj.name)
    route: list[dict] = []
    phrases = ("we are now in the {}", "this is the {}", "we are in the {}")
    for i, room in enumerate(visit):
        route.append({"to": str(room), "say": phrases[i % 3].format(room), "pause": 1.0})
        for obj in by_room.pop(str(room), []):
            route.append({"to": obj, "say": f"this is the {obj}"})
    route.append({"to": [start[0] + 1.0, start[1]]})
    doc = {
        "name": f"procedural_{seed}",
        "seed": int(seed),
        "max_time": 1500,
        "guide": {"start": [start[0] + 3.0, start[1], 3.14], "pause_per_min": 0.3},
        "route": route,
        "pedestrians": [{"kind": "walker", "random": int(pedestrians)}] if pedestrians else [],
    }
    return parse_tour_in_world(doc, f"<procedural {seed}>", world)
