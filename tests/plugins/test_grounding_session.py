"""End to end through the Session (issue 9): a description, a question, the answer decides.

A small floor: a hallway with two rooms on its south side, the kitchen (west) and the lounge
(east), each behind a door. The chair is driven along a fixed route (hallway, kitchen,
hallway, lounge, hallway) by a scripted controller standing in for the follower; the scans,
odometry, tracking, SLAM, semantic graph, dialog and question asking are the real ones.
At the start the guide tags the hallway and says "the lounge is down the hallway": both
rooms are down the hallway, neither is tagged, so only the answers can tell them apart.
Questions are answered from ground truth (the relation as the guide sees it). The
simulator runs at 10 Hz and the count cost of questions is off (see the test).
"""

from __future__ import annotations

import math

import numpy as np

from tourguide.config import default_config
from tourguide.dialog.session import Session
from tourguide.plugins.grounding.bench import truth_answer
from tourguide.plugins.grounding.plugin import GroundingPlugin
from tourguide.robot.clock import VirtualClock
from tourguide.robot.messages import VelocityCommand, wrap_angle
from tourguide.sim.body import SimBody, SimSettings
from tourguide.sim.floorplan import FloorPlan


def two_room_floor():
    plan = FloorPlan(24.0, 18.6, name="two_rooms")
    plan.corridor("hallway", (0.0, 8.0, 24.0, 10.6))
    plan.room("kitchen", (2.0, 0.0, 10.0, 8.0))
    plan.room("lounge", (12.0, 0.0, 22.0, 8.0))
    plan.door((6.0, 8.0), vertical=False, width=1.2)
    plan.door((17.0, 8.0), vertical=False, width=1.2)
    return plan.to_world((1.5, 9.3, 0.0))


ROUTE = [
    (6.0, 9.3),
    (6.0, 4.0),
    (6.0, 9.3),
    (17.0, 9.3),
    (17.0, 4.0),
    (14.0, 3.0),
    (17.0, 4.5),
    (17.0, 9.3),
]


class ScriptedBody(SimBody):
    """The simulated chair driven along ``ROUTE`` by a proportional controller (instead of
    the follower), holding still while the dialog waits for an answer."""

    hold = False
    _goal = 0

    def send(self, cmd: VelocityCommand) -> None:
        if self.hold or self._goal >= len(ROUTE):
            self.cmd = VelocityCommand.stop("script")
            return
        gx, gy = ROUTE[self._goal]
        p = self.pose
        dist = math.hypot(gx - p.x, gy - p.y)
        if dist < 0.15:
            self._goal += 1
            self.cmd = VelocityCommand.stop("script")
            return
        err = wrap_angle(math.atan2(gy - p.y, gx - p.x) - p.theta)
        v = 0.0 if abs(err) > 0.5 else min(0.8, dist)
        self.cmd = VelocityCommand(v, max(-1.0, min(1.0, 2.0 * err)))

    @property
    def finished(self) -> bool:
        return self._goal >= len(ROUTE)


def _grounding(session: Session) -> GroundingPlugin:
    return next(p for p in session.pm.get_plugins() if isinstance(p, GroundingPlugin))


def test_a_description_is_grounded_and_an_answer_decides_between_two_rooms():
    config = default_config()
    config["sim"]["rate_hz"] = 10.0
    # the route is short: with the default per-description count cost the second question
    # (asked in the lounge, worth about 0.3 nats) does not beat following (docs/grounding.md)
    config["questions"]["count_weight"] = 0.0
    world = two_room_floor()
    rng = np.random.default_rng(3)
    body = ScriptedBody(world, rng, SimSettings.from_config(config), agents=[])
    session = Session(config, body, clock=VirtualClock(), rng=np.random.default_rng(4))
    grounding = _grounding(session)
    answer_rng = np.random.default_rng(5)

    for text in ("we are in the hallway", "yes", "the lounge is down the hallway", "yes"):
        session.advance(0.3)
        session.hear(text)
    session.advance(0.3)
    assert len(grounding.descriptions) == 1, [line.format() for line in session.transcript]
    (did,) = grounding.descriptions

    asked = []
    while not body.finished and session.now < 150.0:
        session.step()
        pending = session.dialog.pending
        if pending is not None and pending.kind == "question":
            q = pending.question
            body.hold = True
            session.advance(1.0)
            asked.append((q, session.now))
            session.hear(
                truth_answer(world, q.figure, q.relation, q.landmark, body.pose, answer_rng, 0)
            )
            body.hold = False
    assert body.finished, "the scripted route did not finish"

    d = grounding.descriptions[did]
    graph = grounding.graph
    assert graph is not None and len(graph.nodes) > 20
    best = graph.best()
    regions, dists = grounding.particle_groundings(best)

    def truth(k: int) -> str:
        # SLAM's map frame starts at the chair's start pose
        pts = world.start.transform_points(regions.points[k])
        names = [getattr(world.room_at(float(x), float(y)), "name", "") for x, y in pts]
        return max(set(names), key=names.count)

    names = [truth(k) for k in range(len(regions))]
    # the segmentation gives each room a region of its own
    assert "kitchen" in names and "lounge" in names, names
    # a question was asked through the dialog and answered
    assert asked, "no question was asked"
    assert d.answers, "the answer did not reach the grounding"
    # without the answers the two rooms share the grounding; with them the lounge wins
    p_q = dists[did]
    saved = list(d.answers)
    d.answers = []
    _, dists_noq = grounding.particle_groundings(best)
    d.answers = saved
    p_noq = dists_noq[did]
    k_kitchen = [k for k, n in enumerate(names) if n == "kitchen"]
    k_lounge = [k for k, n in enumerate(names) if n == "lounge"]
    assert p_noq[k_kitchen].sum() > 0.2 and p_noq[k_lounge].sum() > 0.2, p_noq
    assert names[int(np.argmax(p_q))] == "lounge", (names, p_q)
    assert p_q[k_lounge].sum() > p_noq[k_lounge].sum() + 0.2, (
        names,
        p_noq,
        p_q,
        [(q.text, t) for q, t in asked],
        d.answers,
        [line.format() for line in session.transcript],
    )
    # the question's words carry the description's context when it was said long ago
    lines = [line.text for line in session.transcript if line.text.endswith("?")]
    assert any("lounge" in t for t in lines)
