"""The estimated trajectory of a run and its error metric are in the world frame: SLAM's map
frame (= the odometry frame) starts at the chair's start pose, which is not the world's
origin in the built-in worlds (``estimate_final_error_m`` read ~13 m while SLAM's aligned
ATE was 8 mm, because the metric compared map-frame poses with world-frame truth)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.robot.messages import Pose2D
from tourguide.sim.metrics import tour_metrics
from tourguide.sim.scenario import run_tour


def test_estimated_world_composes_the_start_pose(two_rooms):
    from tourguide.sim.scenario import TourRun

    run = TourRun.__new__(TourRun)
    run.estimated = [(0.0, 0.0, 0.0, 0.0), (1.0, 2.0, 1.0, math.pi / 2)]
    run.start_pose = Pose2D(4.0, 12.5, math.pi / 2)
    w = run.estimated_world()
    np.testing.assert_allclose(w[0], [0.0, 4.0, 12.5, math.pi / 2], atol=1e-12)
    # 2 m ahead and 1 m left of a chair facing +y is (4 - 1, 12.5 + 2), heading pi
    np.testing.assert_allclose(w[1, :3], [1.0, 3.0, 14.5], atol=1e-12)
    assert abs(abs(w[1, 3]) - math.pi) < 1e-9


@pytest.mark.parametrize("controller", ["session", "oracle"])
def test_final_estimate_error_is_small_at_the_start_of_a_tour(controller):
    """A few seconds into the care-home tour (start pose (4, 12.5)) the estimate, SLAM's in
    the whole program, is within a few cm of the truth."""
    from tourguide.config import default_config

    config = default_config()
    # the stages this check does not need (grounding trains its scene classifier first)
    config["plugins"]["disable"] = [
        "tourguide.grounding",
        "tourguide.questions",
        "tourguide.segmentation",
        "tourguide.navigation",
        "tourguide.destinations",
    ]
    run = run_tour("care_home", config, controller=controller, max_time=4.0, progress=False)
    assert run.start_pose.x == pytest.approx(4.0) and run.start_pose.y == pytest.approx(12.5)
    if controller == "session":
        assert run.estimate_source == "slam"
    m = tour_metrics(run)
    assert m["estimate_final_error_m"] < 0.1
    assert run.metrics["estimate_final_error_m"] == pytest.approx(m["estimate_final_error_m"])


def test_an_interrupted_run_still_writes_its_folder(tmp_path, monkeypatch):
    """Ctrl-C (or SIGTERM in ``tourguide sim run``) ends the run; the folder is written."""
    from tourguide.sim.guide import Guide

    step = Guide.step

    def interrupt_later(self, t, dt, ctx):
        if t > 2.0:
            raise KeyboardInterrupt
        step(self, t, dt, ctx)

    monkeypatch.setattr(Guide, "step", interrupt_later)
    run = run_tour("office", controller="oracle", progress=False, out_dir=tmp_path / "run")
    assert run.interrupted and not run.completed and 2.0 < run.sim_time < 2.1
    for name in ("metrics.json", "groundtruth.jsonl", "estimated.csv", "trajectory.png"):
        assert (tmp_path / "run" / name).exists(), name
