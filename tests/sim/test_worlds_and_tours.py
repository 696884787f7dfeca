"""Worlds and tours: the built-in files, regeneration, bad input, dataset maps."""

from __future__ import annotations

import filecmp
import json
import shutil

import numpy as np
import pytest
import yaml
from PIL import Image

from tourguide.sim.builtin_worlds import generate
from tourguide.sim.procedural import procedural_tour
from tourguide.sim.tour import TourFormatError, load_tour, parse_tour, tour_length_estimate
from tourguide.sim.world import WORLDS_DIR, World, WorldFormatError, load_world


def test_regenerating_the_builtin_worlds_gives_the_same_files(tmp_path):
    generate(tmp_path)
    for name in ("care_home", "office"):
        for f in ("world.yaml", "map.yaml", "map.pgm", "rooms.geojson"):
            assert filecmp.cmp(tmp_path / name / f, WORLDS_DIR / name / f, shallow=False), f


def test_builtin_worlds_have_the_rooms_the_issue_asks_for():
    care = load_world("care_home")
    rooms = [r for r in care.rooms.values() if r.type != "corridor"]
    assert len(rooms) >= 15 and sum(r.area for r in care.rooms.values()) >= 1500
    for name in (
        "nurse's station",
        "dining room",
        "television room",
        "activities room",
        "elevator lobby",
    ):
        assert care.room(name).area > 20
    assert "wheelchair charger" in care.objects
    office = load_world("office")
    assert len([r for r in office.rooms.values() if r.type != "corridor"]) >= 12
    for name in ("lab", "kitchen", "lounge", "conference room", "elevator lobby", "cubicle"):
        assert office.room(name).area > 20
    x, y = care.rooms["kitchen"].goal
    assert care.room_at(x, y).name == "kitchen"


@pytest.mark.parametrize("name", ["care_home", "office"])
def test_builtin_tours_are_like_table_7_1(name):
    tour = load_tour(name)
    places = [s.target for s in tour.stops if s.target in tour.world.rooms and s.lines]
    objects = [s.target for s in tour.stops if s.target in tour.world.objects and s.lines]
    assert len(set(places)) >= 6 and len(set(objects)) >= 5
    assert len(places) > len(set(places))  # one room tagged twice
    assert 200 <= tour_length_estimate(tour) <= 400


def _copy_world(tmp_path):
    dst = tmp_path / "w"
    shutil.copytree(WORLDS_DIR / "office", dst)
    return dst


def test_bad_world_files_name_the_file_and_field(tmp_path):
    d = _copy_world(tmp_path)
    meta = yaml.safe_load((d / "world.yaml").read_text())
    meta["start"] = [0.0, 0.0, 0.0]  # inside the outer wall
    (d / "world.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(WorldFormatError, match=r"world.yaml: field 'start'"):
        load_world(d)
    meta["start"] = [4.0, 13.25]
    meta["colour"] = "red"
    (d / "world.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(WorldFormatError, match="unknown field 'colour'"):
        load_world(d)
    del meta["colour"]
    meta["objects"] = [{"name": "moon", "position": [500.0, 3.0]}]
    (d / "world.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(WorldFormatError, match=r"objects\[0\].position"):
        load_world(d)
    meta["objects"] = []
    (d / "world.yaml").write_text(yaml.safe_dump(meta))
    geo = json.loads((d / "rooms.geojson").read_text())
    del geo["features"][2]["properties"]["name"]
    (d / "rooms.geojson").write_text(json.dumps(geo))
    with pytest.raises(WorldFormatError, match=r"features\[2\]: missing field 'properties.name'"):
        load_world(d)


def test_label_image_rooms_must_match_the_map(tmp_path):
    d = _copy_world(tmp_path)
    base = load_world(d)
    labels = np.flipud(base.labels).astype(np.uint8)
    Image.fromarray(labels).save(d / "labels.png")
    meta = yaml.safe_load((d / "world.yaml").read_text())
    meta["rooms"] = {
        "image": "labels.png",
        "names": {int(r.label_id): r.name for r in base.rooms.values()},
    }
    (d / "world.yaml").write_text(yaml.safe_dump(meta))
    w = load_world(d)
    assert abs(w.room("lab").area - base.room("lab").area) < 1e-6
    Image.fromarray(labels[:-3]).save(d / "labels.png")
    with pytest.raises(WorldFormatError, match="field 'rooms.image'.*pixels but the map is"):
        load_world(d)


def test_bad_tours_fail_before_the_run(tmp_path):
    doc = yaml.safe_load((WORLDS_DIR.parent / "tours" / "office_tour.yaml").read_text())
    doc["route"][3]["to"] = "ballroom"
    with pytest.raises(
        TourFormatError, match=r"field 'route\[3\].to'.*no room or object 'ballroom'"
    ):
        parse_tour(doc, "t.yaml")
    doc["route"][3]["to"] = [30.0, -0.5]  # outside the building
    with pytest.raises(TourFormatError, match=r"route\[3\].to"):
        parse_tour(doc, "t.yaml")
    doc["route"][3] = {"to": "cubicle", "sing": "la"}
    with pytest.raises(TourFormatError, match=r"route\[3\].sing.*unknown field"):
        parse_tour(doc, "t.yaml")
    doc["route"][3] = {"to": "cubicle"}
    doc["guide"]["speed"] = 5.0
    with pytest.raises(TourFormatError, match="guide.speed"):
        parse_tour(doc, "t.yaml")
    (tmp_path / "bad.yaml").write_text("route: [a, b\n")
    with pytest.raises(TourFormatError, match="bad.yaml: line"):
        load_tour(tmp_path / "bad.yaml")


def test_unreachable_stop_is_rejected(two_rooms):
    from tourguide.sim.tour import parse_tour_in_world

    # seal the door: the lounge cannot be reached any more
    g = two_rooms.grid
    sealed = World("sealed", type(g)(g.data.copy(), g.resolution, g.origin), start=two_rooms.start)
    col = int((10.0 - g.origin.x) / g.resolution)
    sealed.grid.data[:, col - 3 : col + 3] = 1.0
    doc = {"route": [{"to": [15.0, 5.0], "say": "this is the lounge"}]}
    with pytest.raises(TourFormatError, match=r"route\[0\].to.*not reachable"):
        parse_tour_in_world(doc, "sealed.yaml", sealed)


def test_procedural_tours_are_seeded():
    a, b = procedural_tour(5), procedural_tour(5)
    assert [s.point for s in a.stops] == [s.point for s in b.stops]
    assert np.array_equal(a.world.grid.data, b.world.grid.data)
    c = procedural_tour(6)
    assert not np.array_equal(a.world.grid.data, c.world.grid.data) or a.stops != c.stops
    places = [s.target for s in a.stops if s.target in a.world.rooms]
    assert len(set(places)) >= 6


@pytest.mark.data
def test_segmentation_maps_are_worlds(shared_data):
    seg = shared_data / "segmentation"
    if not seg.exists():
        pytest.skip(f"{seg} is absent: the shared datasets are not installed")
    w = World.from_segmentation_map(
        seg / "Freiburg52_scan.yaml", seg / "Freiburg52_scan_gt_segmentation.png"
    )
    assert len(w.rooms) == 10
    a, b = sorted(w.rooms.values(), key=lambda r: -r.area)[:2]
    assert w.reachable(a.goal, b.goal, 0.3)


def test_a_tour_can_begin_at_a_later_stop():
    """``from_stop`` (``sim run --from-stop N``): the chair at stop N-1 with room to turn and
    2 m from everyone else, the guide in front of it, the route from stop N on; the seed's
    other draws (the pedestrians) are those of the whole tour."""
    import math

    from tourguide.sim.scenario import build_sim

    tour = load_tour("care_home")
    body, guide = build_sim(tour, None, np.random.default_rng(3), from_stop=17)
    full, _ = build_sim(tour, None, np.random.default_rng(3))
    assert [s.target for s in guide.stops] == [s.target for s in tour.stops[17:]]
    p = body.pose
    assert tour.world.clearance(np.array([[p.x, p.y]]))[0] >= 0.95 - 1e-6
    assert math.hypot(p.x - tour.stops[16].point[0], p.y - tour.stops[16].point[1]) < 3.0
    for a, b in zip(body.agents[1:], full.agents[1:], strict=True):
        assert (a.name, a.x, a.y) == (b.name, b.x, b.y)
        assert math.hypot(a.x - p.x, a.y - p.y) >= 2.0
    local = p.inverse_transform_points(np.array([[guide.x, guide.y]]))[0]
    assert local[0] > 1.0 and abs(math.atan2(local[1], local[0])) < 1.1  # in front
    with pytest.raises(ValueError, match="from_stop"):
        build_sim(tour, None, np.random.default_rng(3), from_stop=len(tour.stops))
