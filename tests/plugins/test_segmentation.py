"""Segmentation plug-in: constructed maps, tags, bad input, the hook and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from tourguide.config import default_config
from tourguide.dialog.cli import main
from tourguide.plugins.manager import make_plugin_manager
from tourguide.plugins.segmentation import SegmentationError, segment
from tourguide.plugins.segmentation.bench import synthetic_office
from tourguide.plugins.segmentation.core import SegmentationParams, segments_clear
from tourguide.plugins.segmentation.evaluate import TruthRooms, load_truth, score
from tourguide.plugins.segmentation.tagsfile import TagsFileError, load_tags
from tourguide.robot.mapio import FREE, OCCUPIED, OccupancyGrid, save_map
from tourguide.robot.messages import Pose2D, Tag


def two_rooms() -> tuple[OccupancyGrid, TruthRooms]:
    """Two 6 m × 5 m rooms side by side, a 1 m door in the middle wall (0.05 m cells)."""
    data = np.full((110, 250), OCCUPIED)
    data[5:105, 5:125] = FREE  # left room: x 0.25..6.25
    data[5:105, 128:245] = FREE  # right room: x 6.4..12.25
    data[45:65, 125:128] = FREE  # the door
    truth = np.zeros(data.shape, dtype=np.int32)
    truth[5:105, 5:126] = 1
    truth[5:105, 126:245] = 2
    grid = OccupancyGrid(data, 0.05)
    return grid, TruthRooms(np.where(grid.free(), truth, 0), {1: "kitchen", 2: "lounge"})


def place(label: str, x: float, y: float, **kw) -> Tag:
    return Tag(label, pose=Pose2D(x, y), **kw)


def test_segments_clear_sees_through_free_and_not_through_walls():
    free = np.ones((20, 20), dtype=bool)
    free[:, 10] = False
    a = np.array([[5.0, 2.0], [5.0, 2.0]])
    b = np.array([[5.0, 8.0], [5.0, 15.0]])
    assert segments_clear(free, a, b).tolist() == [True, False]


def test_two_rooms_split_at_the_door_and_named():
    grid, truth = two_rooms()
    smap = segment(grid, [place("kitchen", 3, 3), place("lounge", 9, 2)], "semantic")
    res = score(smap, truth)
    assert res["iou_mean"] > 0.9
    (k,) = smap.find("kitchen")
    (lo,) = smap.find("lounge")
    assert k.id != lo.id and lo.id in k.neighbours
    assert smap.region_at(1.0, 1.0) is k and smap.region_at(11.0, 4.0) is lo
    # the boundary between them is at the 1 m door (x = 6.3), give or take half a metre
    (b,) = [b for b in smap.boundaries if {b.a, b.b} == {k.id, lo.id}]
    assert b.kind == "doorway" and abs(b.x - 6.3) < 0.6 and b.width <= 2.0
    assert smap.region_at(*k.goal) is k
    assert (smap.labels[~grid.free()] == 0).all() and (smap.labels[grid.free()] > 0).all()


def test_a_named_regions_goal_is_where_its_place_was_tagged():
    # the kitchen tagged near its north-west corner: "take me to the kitchen" should end
    # there, at a point with room for the chair, not at the clear point nearest the centroid
    grid, _ = two_rooms()
    tags = [place("kitchen", 1.5, 4.0), place("lounge", 9, 2)]
    smap = segment(grid, tags, "semantic")
    (k,) = smap.find("kitchen")
    assert np.hypot(k.goal[0] - 1.5, k.goal[1] - 4.0) < 0.2
    assert smap.region_at(*k.goal) is k
    # goal_clearance_m = 0 keeps the centroid rule: the goal is then the room's middle
    params = SegmentationParams.from_config(
        {**default_config()["segmentation"], "goal_clearance_m": 0.0}
    )
    (k0,) = segment(grid, tags, "semantic", params=params).find("kitchen")
    assert np.hypot(k0.goal[0] - k0.centroid[0], k0.goal[1] - k0.centroid[1]) < 0.3


def test_one_room_with_two_labels_is_split_between_them():
    data = np.full((100, 300), OCCUPIED)
    data[5:95, 5:295] = FREE  # one open 14.5 m hall
    grid = OccupancyGrid(data, 0.05)
    smap = segment(grid, [place("tv room", 2, 2.5), place("nurses station", 12.5, 2.5)])
    (a,), (b,) = smap.find("tv room"), smap.find("nurses station")
    assert a.id != b.id
    assert smap.region_at(1, 4).id == a.id and smap.region_at(14, 1).id == b.id


def test_a_place_tagged_twice_is_one_region():
    grid, _ = two_rooms()
    smap = segment(grid, [place("kitchen", 1, 1), place("kitchen", 5.5, 4.5)])
    regions = smap.find("kitchen")
    assert len(regions) == 1 and len(regions[0].tags) == 2


def test_near_tags_and_objects_do_not_shape_the_segmentation():
    grid, _ = two_rooms()
    base = segment(grid, [place("kitchen", 3, 3)])
    extra = [
        place("lounge", 6.0, 2.5, position="near"),
        Tag("fridge", kind="object", pose=Pose2D(2.0, 4.0)),
    ]
    smap = segment(grid, [place("kitchen", 3, 3)] + extra)
    assert np.array_equal(base.labels, smap.labels)
    (k,) = smap.find("kitchen")
    assert [o.label for o in k.objects] == ["fridge"]
    assert smap.find("fridge") == [k]


def test_tag_in_a_wall_snaps_and_says_so():
    grid, _ = two_rooms()
    smap = segment(grid, [place("kitchen", 0.1, 2.5)])  # inside the outer wall
    assert smap.find("kitchen")
    assert any("snapped" in n for n in smap.notes)


def test_bad_input_is_a_clear_error():
    grid, _ = two_rooms()
    with pytest.raises(SegmentationError, match="outside the map"):
        segment(grid, [place("kitchen", 50, 3)])
    with pytest.raises(SegmentationError, match="no free cells"):
        segment(OccupancyGrid(np.ones((20, 20))), [])
    with pytest.raises(SegmentationError, match="unknown method"):
        segment(grid, [], "fancy")
    with pytest.raises(SegmentationError, match="no pose"):
        segment(grid, [Tag("kitchen")])
    solid = np.full((60, 60), OCCUPIED)
    solid[:, 45:] = FREE  # free from x = 2.25 m: more than snap_radius_m from x = 0.2
    with pytest.raises(SegmentationError, match="in a wall"):
        segment(OccupancyGrid(solid, 0.05), [place("x", 0.2, 1.0)])


def test_duplicate_labels_far_apart_stay_two_regions():
    grid, _, _ = synthetic_office(300)
    xmin, xmax, ymin, ymax = grid.extent
    tags = [place("store", 2.5, 2.5), place("store", xmax - 2.5, ymax - 2.5)]
    smap = segment(grid, tags)
    assert len(smap.find("store")) == 2
    assert any("apart" in n for n in smap.notes)


def test_semantic_beats_basic_on_a_synthetic_office():
    grid, truth, tags = synthetic_office(400)
    sem = score(segment(grid, tags, "semantic"), truth)
    basic = score(segment(grid, tags, "basic"), truth)
    assert sem["iou_mean"] >= 0.9
    assert sem["iou_mean"] >= basic["iou_mean"]
    assert 0 < basic["recall"] <= 1 and 0 < basic["precision"] <= 1


def test_deterministic_for_a_seed():
    grid, _, tags = synthetic_office(100)
    a = segment(grid, tags, "basic", rng=np.random.default_rng(3))
    b = segment(grid, tags, "basic", rng=np.random.default_rng(3))
    assert np.array_equal(a.labels, b.labels)


def test_region_types_from_shape():
    grid, _, tags = synthetic_office(300)
    smap = segment(grid, tags)
    types = {r.label: r.type for r in smap.regions if r.label}
    assert types["corridor 1"] == "corridor"
    assert types["room 1.1.0"] == "room"


def test_default_plugin_answers_the_hook():
    config = default_config()
    config["plugins"]["autoload"] = False
    pm = make_plugin_manager(config)
    grid, _ = two_rooms()
    smap = pm.hook.tourguide_segmentation_segment(
        grid=grid, tags=[place("kitchen", 3, 3)], method="semantic", floor="2"
    )
    assert smap.floor == "2" and smap.find("kitchen")


def test_tags_file_errors_name_the_entry(tmp_path: Path):
    good = tmp_path / "tags.yaml"
    good.write_text("- {label: kitchen, x: 3, y: 3}\n- {label: fridge, x: 2, y: 4, kind: object}\n")
    tags = load_tags(good)
    assert [t.kind for t in tags] == ["place", "object"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"label": "kitchen", "x": 1, "y": 2}, {"label": "x", "y": 1}]))
    with pytest.raises(TagsFileError, match=r"tag 2 .*'x'"):
        load_tags(bad)
    bad.write_text(json.dumps([{"label": "k", "x": 1, "y": 2, "kind": "thing"}]))
    with pytest.raises(TagsFileError, match="kind"):
        load_tags(bad)


def test_cli_segment_and_eval(tmp_path: Path, capsys):
    grid, truth = two_rooms()
    save_map(grid, tmp_path / "m.yaml")
    (tmp_path / "tags.yaml").write_text(
        yaml.safe_dump([{"label": "kitchen", "x": 3, "y": 3}, {"label": "lounge", "x": 9, "y": 2}])
    )
    out = tmp_path / "bundle"
    rc = main(
        ["segment", str(tmp_path / "m.yaml"), "--tags", str(tmp_path / "tags.yaml"), "-o", str(out)]
    )
    assert rc == 0 and (out / "bundle.json").exists()
    geo = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"name": "kitchen"},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[0.25, 0.25], [6.3, 0.25], [6.3, 5.25], [0.25, 5.25]]],
                },
            },
            {
                "type": "Feature",
                "properties": {"name": "lounge"},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [[[6.3, 0.25], [12.25, 0.25], [12.25, 5.25], [6.3, 5.25]]],
                },
            },
        ],
    }
    (tmp_path / "rooms.geojson").write_text(json.dumps(geo))
    capsys.readouterr()
    rc = main(["eval-segmentation", str(out), "--truth", str(tmp_path / "rooms.geojson"), "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["iou_mean"] > 0.9 and res["tagged_rooms"] == 2
    # a truth image of the wrong size is a clear error (exit 2)
    from PIL import Image

    Image.fromarray(np.zeros((10, 10), dtype=np.uint8)).save(tmp_path / "small.png")
    assert main(["eval-segmentation", str(out), "--truth", str(tmp_path / "small.png")]) == 2
    assert "pixels but the map" in capsys.readouterr().err
    with pytest.raises(Exception, match="pixels but the map"):
        load_truth(tmp_path / "small.png", grid)
    # tags outside the map: exit 2 with the tag named
    (tmp_path / "far.yaml").write_text(yaml.safe_dump([{"label": "moon", "x": 99, "y": 3}]))
    rc = main(
        [
            "segment",
            str(tmp_path / "m.yaml"),
            "--tags",
            str(tmp_path / "far.yaml"),
            "-o",
            str(tmp_path / "b2"),
        ]
    )
    assert rc == 2 and "moon" in capsys.readouterr().err
