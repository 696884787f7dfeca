"""Generator of the built-in worlds ``care_home`` and ``office`` (sim/worlds/<name>/).

Run ``python -m tourguide.sim.builtin_worlds [OUT_DIR]`` to (re)write them (default: the
package's ``sim/worlds``). The output is deterministic; tests/sim/test_builtin_worlds.py
checks that regenerating gives byte-identical files. Room names are labels the grammars know
(grammars/vocab/places.txt) so tours can tag them.

- ``care_home``: a floor modelled on the thesis's description of The Boston Home: a 72 m
  hallway with wheelchair chargers along it, an elevator lobby, the nurse's station with a
  medication room behind it, dining room and kitchen, activities room, television room,
  laundry, residents' rooms with beds, living room, chapel, library, shower room, main
  office (17 rooms + the hallway, about 1700 m²).
- ``office``: a floor like the Stata Center's: elevator lobby, lab, cubicles, kitchen,
  lounge, conference room, four offices, copy, mail and reading rooms, restroom (14 rooms +
  the hallway).
"""

from __future__ import annotations

import sys
from pathlib import Path

from .floorplan import FloorPlan

__all__ = ["care_home_plan", "office_plan", "PLANS", "generate"]


def care_home_plan() -> FloorPlan:
    p = FloorPlan(72.0, 24.0, name="care_home")
    p.corridor("hallway", (0, 11, 72, 14))
    # south side
    p.room("elevator lobby", (0, 0, 8, 11), type="lobby")
    p.room("nurse's station", (8, 5, 16, 11))
    p.room("medication room", (8, 0, 16, 5))
    p.room("dining room", (16, 0, 32, 11))
    p.room("kitchen", (32, 0, 40, 11))
    p.room("activities room", (40, 0, 52, 11))
    p.room("television room", (52, 0, 62, 11))
    p.room("laundry room", (62, 0, 72, 11))
    # north side
    for i, name in enumerate(("john's room", "mary's room", "susan's room", "robert's room")):
        p.room(name, (6 * i, 14, 6 * i + 6, 24), type="bedroom")
        p.door((6 * i + 4.5, 14), vertical=False, width=1.2)
        p.furniture_rect((6 * i + 0.4, 20.8, 6 * i + 2.4, 23.9))  # bed
        p.furniture_rect((6 * i + 4.8, 22.9, 6 * i + 5.9, 23.9))  # wardrobe
    p.room("living room", (24, 14, 36, 24))
    p.room("chapel", (36, 14, 44, 24))
    p.room("library", (44, 14, 52, 24))
    p.room("shower room", (52, 14, 58, 24))
    p.room("main office", (58, 14, 72, 24))
    # doors and openings onto the hallway
    p.opening((2.5, 10.8, 5.5, 11.2))  # lobby opens onto the hallway
    p.opening((9.0, 10.8, 15.0, 11.2))  # the nurse's station is an open counter
    p.door((9.5, 5), vertical=False, width=1.2)  # medication room, behind the station
    for x in (19.0, 29.0):
        p.door((x, 11), vertical=False, width=1.6)
    p.door((36, 11), vertical=False, width=1.2)
    p.door((32, 6), vertical=True, width=1.8)  # kitchen to dining room
    p.door((46, 11), vertical=False, width=1.6)
    p.door((57, 11), vertical=False, width=1.6)
    p.door((67, 11), vertical=False, width=1.2)
    p.door((27, 14), vertical=False, width=1.8)
    p.door((33, 14), vertical=False, width=1.2)
    p.door((40, 14), vertical=False, width=1.6)
    p.door((48, 14), vertical=False, width=1.2)
    p.door((55, 14), vertical=False, width=1.2)
    p.door((62, 14), vertical=False, width=1.2)
    # furniture
    p.furniture_rect((10.5, 5.6, 15.5, 6.4))  # nurse's counter
    for x in (19.5, 24.0, 28.5):
        p.furniture_disc((x, 2.8), 0.6)  # dining tables
        p.furniture_disc((x, 8.2), 0.6)
    p.furniture_rect((32.2, 0.2, 39.8, 0.9))  # kitchen counter
    p.furniture_rect((39.2, 2.0, 39.9, 5.0))  # kitchen shelves
    p.furniture_rect((43.0, 3.0, 45.0, 5.0))  # activity tables
    p.furniture_rect((47.0, 3.0, 49.0, 5.0))
    p.furniture_rect((54.0, 0.3, 60.0, 1.2))  # tv room sofa
    p.furniture_rect((63.0, 0.2, 71.8, 1.0))  # washers
    p.furniture_rect((26.0, 21.0, 29.0, 22.0))  # living room couch
    p.furniture_disc((32.0, 19.0), 0.5)
    for y in (17.5, 19.5, 21.5):
        p.furniture_rect((37.0, y, 43.0, y + 0.5))  # chapel pews
    p.furniture_rect((44.2, 16.0, 44.8, 23.5))  # library shelves
    p.furniture_rect((51.2, 16.0, 51.8, 23.5))
    p.furniture_rect((65.0, 20.0, 69.0, 21.0))  # office desk
    for x in (21.0, 23.0, 25.0):
        p.furniture_rect((x, 13.45, x + 0.8, 13.95))  # wheelchair chargers along the hallway
    # named objects
    p.object("elevator button", (0.5, 5.5))
    p.object("desk", (13.0, 6.8))
    p.object("coffee machine", (31.0, 0.6))
    p.object("fridge", (38.5, 1.4))
    p.object("piano", (50.5, 9.0))
    p.object("television", (57.0, 10.4))
    p.object("wheelchair charger", (22.0, 13.2), room="hallway")
    p.object("fish tank", (34.5, 23.0))
    p.object("bookshelf", (51.0, 20.0))
    p.object("bed", (2.0, 20.5), room="john's room")
    p.furniture_disc((50.5, 9.8), 0.4)  # the piano
    p.furniture_rect((33.8, 23.3, 35.2, 23.9))  # the fish tank
    return p


CARE_HOME_START = (4.0, 12.5, 0.0)


def office_plan() -> FloorPlan:
    p = FloorPlan(56.0, 26.0, name="office")
    p.corridor("hallway", (0, 12, 56, 14.5))
    p.room("elevator lobby", (0, 0, 8, 12), type="lobby")
    p.room("lab", (8, 0, 22, 12))
    p.room("cubicle", (22, 0, 38, 12), type="open_area")
    p.room("kitchen", (38, 0, 46, 12))
    p.room("lounge", (46, 0, 56, 12))
    p.room("conference room", (0, 14.5, 10, 26))
    for i, name in enumerate(
        ("david's office", "john's office", "mary's office", "sarah's office")
    ):
        x = 10 + 4 * i
        p.room(name, (x, 14.5, x + 4, 26), type="office")
        p.door((x + 2, 14.5), vertical=False, width=1.3)
        p.furniture_rect((x + 0.3, 23.5, x + 3.7, 24.4))  # desk
    p.room("copy room", (26, 14.5, 32, 26))
    p.room("mail room", (32, 14.5, 36, 26))
    p.room("restroom", (36, 14.5, 42, 26))
    p.room("reading room", (42, 14.5, 56, 26))
    p.opening((2.0, 11.8, 6.0, 12.2))  # lobby
    p.door((15, 12), vertical=False, width=1.6)
    p.opening((24.0, 11.8, 36.0, 12.2))  # cubicles open onto the hallway
    p.door((42, 12), vertical=False, width=1.4)
    p.door((46, 6), vertical=True, width=1.8)  # kitchen to lounge
    p.door((51, 12), vertical=False, width=1.6)
    p.door((5, 14.5), vertical=False, width=1.6)
    p.door((29, 14.5), vertical=False, width=1.2)
    p.door((34, 14.5), vertical=False, width=1.1)
    p.door((39, 14.5), vertical=False, width=1.2)
    p.door((49, 14.5), vertical=False, width=1.6)
    # furniture
    for y in (2.0, 5.5):
        p.furniture_rect((10.0, y, 20.0, y + 1.0))  # lab benches
    for x in (24.0, 28.0, 32.0):  # cubicle partitions
        p.furniture_rect((x, 1.0, x + 0.1, 4.0))
        p.furniture_rect((x, 1.0, x + 2.5, 1.1))
    p.furniture_rect((38.2, 0.2, 45.8, 0.9))  # kitchen counter
    p.furniture_rect((48.0, 2.0, 51.0, 3.0))  # lounge couch
    p.furniture_disc((53.5, 7.0), 0.5)
    p.furniture_rect((2.0, 19.0, 8.0, 21.5))  # conference table
    p.furniture_rect((26.2, 22.0, 28.0, 25.8))  # copier
    p.furniture_rect((44.0, 24.8, 54.0, 25.8))  # shelves
    p.object("elevator button", (0.5, 6.0))
    p.object("whiteboard", (15.0, 11.6))
    p.object("coffee machine", (41.0, 1.3))
    p.object("fridge", (44.5, 1.3))
    p.object("couch", (49.5, 3.3))
    p.object("projector", (5.0, 22.0))
    p.object("copier", (27.1, 21.5))
    p.object("printer", (34.0, 25.5))
    p.object("vending machine", (54.5, 11.3), room="lounge")
    p.furniture_rect((54.0, 10.9, 55.9, 11.9))  # the vending machine
    p.object("bookshelf", (49.0, 24.4))
    return p


OFFICE_START = (4.0, 13.25, 0.0)

PLANS = {"care_home": (care_home_plan, CARE_HOME_START), "office": (office_plan, OFFICE_START)}


def generate(out_dir: str | Path | None = None) -> list[Path]:
    """Write every built-in world under ``out_dir`` (default the package's worlds folder)."""
    base = Path(out_dir) if out_dir is not None else Path(__file__).parent / "worlds"
    paths = []
    for name, (make, start) in PLANS.items():
        paths.append(make().save(base / name, start))
    return paths


if __name__ == "__main__":  # pragma: no cover
    for path in generate(sys.argv[1] if len(sys.argv) > 1 else None):
        print(path)
