"""ROS map_server files: round trip, conventions and errors that name the file and field."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from tourguide.robot.mapio import MapFormatError, OccupancyGrid, load_map, save_map
from tourguide.robot.messages import Pose2D


def test_round_trip_keeps_cells_and_metadata(tmp_path):
    data = np.full((4, 6), -1.0)
    data[0, :] = 0.0
    data[3, 5] = 1.0
    grid = OccupancyGrid(data, 0.05, Pose2D(-1.0, 2.0, 0.0))
    path = save_map(grid, tmp_path / "m.yaml")
    back = load_map(path)
    assert back.resolution == 0.05 and back.origin == Pose2D(-1.0, 2.0, 0.0)
    assert np.array_equal(back.free(), grid.free())
    assert np.array_equal(back.occupied(), grid.occupied())
    assert np.array_equal(back.unknown(), grid.unknown())


def test_image_row_zero_is_the_top(tmp_path):
    pixels = np.full((3, 2), 254, dtype=np.uint8)
    pixels[0, 0] = 0  # top-left pixel occupied
    Image.fromarray(pixels).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1.0\norigin: [0, 0, 0]\n")
    grid = load_map(tmp_path / "m.yaml")
    assert grid.occupied()[2, 0] and grid.occupied().sum() == 1
    # the cell's centre in the map frame: x 0.5, y 2.5 (top row)
    assert grid.cell_to_world([[2, 0]])[0] == pytest.approx([0.5, 2.5])
    assert grid.world_to_cell(np.array([[0.5, 2.5]]))[0].tolist() == [2, 0]


@pytest.mark.parametrize(
    "yaml_text, message",
    [
        ("resolution: 0.05\norigin: [0, 0, 0]\n", "missing field 'image'"),
        ("image: m.pgm\norigin: [0, 0, 0]\n", "missing field 'resolution'"),
        ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "'resolution' must be positive"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", "'origin' must be a list"),
        ("image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "field 'image': cannot read"),
        (
            "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nfree_thresh: 0.9\n",
            "free_thresh < occupied_thresh",
        ),
        ("[1, 2", "not valid YAML"),
    ],
)
def test_bad_metadata_names_file_and_field(tmp_path, yaml_text, message):
    Image.fromarray(np.full((2, 2), 254, dtype=np.uint8)).save(tmp_path / "m.pgm")
    path = tmp_path / "bad.yaml"
    path.write_text(yaml_text)
    with pytest.raises(MapFormatError) as info:
        load_map(path)
    assert str(path) in str(info.value) and message in str(info.value)
