"""Procedural floors for training the scene classifier and for the grounding benchmark.

``procedural_plan(seed)`` lays out one floor: a straight hallway (2.4-3.2 m wide, 40-70 m
long) along x, rooms of random width (5-12 m) and depth (7-11 m) on both sides, each opening
onto the hallway through a door (rooms) or a wide opening (lobbies, open areas), with a few
pieces of furniture. Names come from the grammar's place vocabulary (no repeats) so every
room can be tagged or described. Deterministic for a seed.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...sim.floorplan import FloorPlan

__all__ = ["procedural_plan", "procedural_world", "PLACE_NAMES"]

#: Names procedural rooms draw from (all in grammars/vocab/places.txt).
PLACE_NAMES = (
    "activities room", "art room", "barber shop", "beauty salon", "cafeteria", "chapel",
    "computer room", "day room", "dining room", "exercise room", "family room", "kitchen",
    "laundry room", "library", "living room", "lounge", "lunch room", "main office",
    "medication room", "music room", "nurse's station", "quiet room", "reception",
    "restroom", "shower room", "sitting room", "sun room", "television room", "therapy room",
    "visiting room", "waiting room", "break room", "conference room", "copy room",
    "elevator lobby", "kitchenette", "lab", "mail room", "reading room", "server room",
    "storage room", "supply room", "workshop", "john's room", "mary's room", "susan's room",
    "robert's room", "david's office", "john's office", "mary's office", "sarah's office",
)  # fmt: skip

OPEN_NAMES = ("elevator lobby", "cafeteria", "day room", "reception", "waiting room")


def procedural_plan(seed: int) -> tuple[FloorPlan, tuple[float, float, float]]:
    """A random floor and the chair's start pose (x, y, theta) in its hallway."""
    rng = np.random.default_rng(seed)
    length = float(rng.uniform(40.0, 70.0))
    hall_w = float(rng.uniform(2.4, 3.2))
    depth_s, depth_n = float(rng.uniform(7.0, 11.0)), float(rng.uniform(7.0, 11.0))
    y0 = depth_s
    plan = FloorPlan(length, depth_s + hall_w + depth_n, name=f"procedural_{seed}")
    plan.corridor("hallway", (0.0, y0, length, y0 + hall_w))
    names = list(rng.permutation(PLACE_NAMES))
    for side in ("south", "north"):
        x = 0.0
        while x < length - 4.0:
            w = float(rng.uniform(5.0, 12.0))
            if length - (x + w) < 5.0:
                w = length - x
            name = str(names.pop())
            is_open = name in OPEN_NAMES
            rtype = "lobby" if is_open else "room"
            if side == "south":
                rect = (x, 0.0, x + w, y0)
                wall_y = y0
                far_y = 0.6
            else:
                rect = (x, y0 + hall_w, x + w, y0 + hall_w + depth_n)
                wall_y = y0 + hall_w
                far_y = y0 + hall_w + depth_n - 0.6
            plan.room(name, rect, type=rtype)
            if is_open:
                a = x + 0.2 * w
                b = x + 0.8 * w
                plan.opening((a, wall_y - 0.2, b, wall_y + 0.2))
            else:
                dx = float(rng.uniform(x + 1.2, x + w - 1.2))
                plan.door((dx, wall_y), vertical=False, width=float(rng.uniform(1.1, 1.6)))
            # furniture along the far wall and a table
            fx = float(rng.uniform(x + 0.8, x + max(1.0, w - 2.8)))
            plan.furniture_rect(
                (fx, min(far_y, far_y - 0.5), fx + 1.8, max(far_y, far_y - 0.5) + 0.01)
            )
            if w > 7 and rng.random() < 0.6:
                cy = (rect[1] + rect[3]) / 2
                plan.furniture_disc((x + w / 2, cy), 0.5)
            x += w
    start = (1.5, y0 + hall_w / 2, 0.0)
    return plan, start


@lru_cache(maxsize=16)
def procedural_world(seed: int):
    """The procedural floor of ``seed`` as a simulator ``World`` (cached per process)."""
    plan, start = procedural_plan(seed)
    return plan.to_world(start)
