"""The console on the simulated body: you type as the guide, the simulated guide walks.

``:walk kitchen`` sends the simulated guide (legs, gait, waiting for the chair as a real guide
does) to a room or object of the world; the chair follows once you have said "I am in front of
you" and "follow me". The guide's own scripted speech is not used: what you type is what the
guide says.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..robot.messages import Pose2D
from ..sim.body import SimBody, SimSettings
from ..sim.guide import GuideSettings, make_guide
from ..sim.world import load_world
from .console import Console
from .session import Session

__all__ = ["build_sim_console"]


def build_sim_console(
    config: dict[str, Any], world_name: str, *, realtime: bool = False
) -> Console:
    """A Console whose session drives a SimBody in ``world_name`` (built-in name or path)."""
    world = load_world(world_name)
    seed = int(config["loop"]["seed"])
    rng = np.random.default_rng(seed)
    settings = GuideSettings(listen=False, start_in_front=False)
    start = world.start
    guide_pose = start.compose(Pose2D(settings.front_distance, 0.0, math.pi))
    guide = make_guide("guide", guide_pose, [], settings, rng)
    guide.phase = "done"  # stand still until :walk
    body = SimBody(world, rng, SimSettings.from_config(config), agents=[guide], pose=start)
    session = Session(config, body, rng=np.random.default_rng(seed + 1), realtime=realtime)

    def walk(name: str) -> str:
        try:
            point = world.place(name)
        except KeyError as exc:
            return f"console: {exc.args[0]}"
        guide.walk_to(point, target=name)
        return f"(the guide walks to {name} at x={point[0]:.1f} y={point[1]:.1f})"

    return Console(session, walk=walk)
