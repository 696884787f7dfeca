"""The scenario runner: a tour script played in the simulator through the whole program.

``run_tour(tour, config, seed=..)`` builds the world, the chair (SimBody), the guide and the
pedestrians, wires them into a ``tourguide.dialog.session.Session`` (the guide's speech as
the utterance source, the guide hearing the chair through the ``sim.guide`` plug-in) and
steps until the guide has finished the tour and the dialog has settled, or ``max_time``.
It returns a ``TourRun`` with everything later stages measure: the session, the world, the
ground-truth log, the estimated trajectory, timings and the metrics of every registered
``TOUR_METRICS`` function. ``write_run(run, out_dir)`` writes the run folder (transcript,
metrics.json, groundtruth.jsonl, trajectory.png; the dialog writes the map bundle to
``out_dir/map``).

``controller="oracle"`` replaces the dialog and the stages by a ground-truth follower (the
chair drives after the guide's true position): the simulator alone, used by the speed
benchmark and to test people and worlds without the rest of the program.
"""

from __future__ import annotations

import copy
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..robot.messages import Pose2D, VelocityCommand
from .body import SimBody, SimSettings
from .guide import (
    Guide,
    GuidePlugin,
    NoisyAnswers,
    RecognitionErrors,
    SimGuideSource,
    TruthfulAnswers,
    make_guide,
)
from .people import Agent, Gait, OtherWheelchair, StandingPerson, Walker
from .tour import TourScript, load_tour

__all__ = ["TourRun", "run_tour", "build_sim", "OracleFollower", "write_run"]


@dataclass
class TourRun:
    """One finished simulated tour.

    ``session`` (None for ``controller="oracle"``), ``body`` (``body.groundtruth`` is the
    per-step ground truth, ``body.collisions`` the bumps), ``guide`` (``guide.said`` the
    lines with intended and recognized words), ``estimated`` (t, x, y, theta: SLAM's pose
    when SLAM answers, else odometry from the start pose), ``wall_time`` and ``sim_time``
    (s), ``completed`` (the guide finished the tour) and ``metrics``.
    """

    tour: TourScript
    body: SimBody
    guide: Guide
    session: Any
    seed: int
    estimated: list[tuple[float, float, float, float]] = field(default_factory=list)
    estimate_source: str = "odometry"
    wall_time: float = 0.0
    sim_time: float = 0.0
    completed: bool = False
    metrics: dict[str, float] = field(default_factory=dict)
    out_dir: Path | None = None

    @property
    def world(self):
        return self.tour.world

    @property
    def groundtruth(self) -> list[dict]:
        return self.body.groundtruth

    @property
    def transcript(self) -> list:
        return list(self.session.transcript) if self.session is not None else []


class OracleFollower:
    """A ground-truth follower: pure pursuit along the guide's true trail (breadcrumbs every
    0.3 m, so it goes through doors the way the guide did), stopping ``standoff`` m from the
    guide and turning in place when the target is far off the heading."""

    def __init__(self, standoff: float = 2.0, max_v: float = 1.0, max_w: float = 1.0):
        self.standoff, self.max_v, self.max_w = standoff, max_v, max_w
        self.trail: list[tuple[float, float]] = []
        self._backoff = 0

    def command(
        self, chair: Pose2D, guide: Agent, bumped: bool = False, world=None
    ) -> VelocityCommand:
        if bumped:  # back off a bump, then take a planned path instead of the guide's trail
            self._backoff = 20
            if world is not None:
                for clearance in (0.5, 0.42):
                    try:
                        path = world.plan((chair.x, chair.y), (guide.x, guide.y), clearance)
                        self.trail = [tuple(p) for p in path[1:]]
                        break
                    except ValueError:
                        continue
        if self._backoff > 0:
            self._backoff -= 1
            return VelocityCommand(-0.2, 0.0, "oracle back off")
        if (
            not self.trail
            or math.hypot(guide.x - self.trail[-1][0], guide.y - self.trail[-1][1]) > 0.3
        ):
            self.trail.append((guide.x, guide.y))
        # drop breadcrumbs the chair has reached
        while (
            len(self.trail) > 1
            and math.hypot(self.trail[0][0] - chair.x, self.trail[0][1] - chair.y) < 0.9
        ):
            self.trail.pop(0)
        gap = math.hypot(guide.x - chair.x, guide.y - chair.y)
        tx, ty = self.trail[0]
        local = chair.inverse_transform_points(np.array([[tx, ty]]))[0]
        bearing = math.atan2(local[1], local[0])
        w = max(-self.max_w, min(self.max_w, 1.8 * bearing))
        if gap < self.standoff:
            return VelocityCommand(0.0, w if gap > 1.0 else 0.0, "oracle standoff")
        if abs(bearing) > 0.8:
            return VelocityCommand(0.0, w, "oracle rotate")
        v = min(self.max_v, 0.8 * (gap - self.standoff) + 0.3) * max(0.0, math.cos(bearing))
        return VelocityCommand(v, w, "oracle follow")


def _pedestrians(tour: TourScript, rng: np.random.Generator) -> list[Agent]:
    world = tour.world
    agents: list[Agent] = []
    rooms = [r for r in world.rooms.values() if r.type != "corridor"]
    for i, spec in enumerate(tour.pedestrians):
        count = spec.random or 1
        for k in range(count):
            name = f"{spec.kind}{i}" + (f".{k}" if spec.random else "")
            if spec.random and spec.kind != "standing":
                picks = rng.choice(len(rooms), size=min(3, len(rooms)), replace=False)
                route = [rooms[j].goal for j in picks]
            elif spec.random:
                route = [rooms[int(rng.integers(len(rooms)))].goal]
            else:
                route = list(spec.route)
            start = spec.at or route[0]
            gait = Gait.random(rng)
            if spec.kind == "standing":
                agents.append(
                    StandingPerson(name, start[0], start[1], float(rng.uniform(-3, 3)), gait=gait)
                )
            else:
                cls = OtherWheelchair if spec.kind == "wheelchair" else Walker
                goals = route[1:] + route[:1] if len(route) > 1 else route
                agents.append(
                    cls(
                        name,
                        start[0],
                        start[1],
                        0.0,
                        gait=gait,
                        goals=goals,
                        walk_speed=spec.speed,
                        loop=spec.loop,
                        start_time=spec.start_time,
                        pause=spec.pause,
                    )
                )
    return agents


def build_sim(
    tour: TourScript, config: dict[str, Any] | None, rng: np.random.Generator
) -> tuple[SimBody, Guide]:
    """The chair and every agent of ``tour`` (the guide first), drawing from ``rng``."""
    start = tour.robot_start or tour.world.start
    gs = tour.guide_start or start.compose(Pose2D(3.0, 1.0, math.pi))
    if not tour.guide.start_in_front and tour.guide_start is None:
        gs = start.compose(Pose2D(tour.guide.front_distance + 0.3, 0.0, math.pi))
    answers = [TruthfulAnswers()]
    if tour.wrong_answer_rate > 0:
        answers = [NoisyAnswers(TruthfulAnswers(), tour.wrong_answer_rate, rng)]
    vocab = sorted({w for s in tour.stops for ln in s.lines for w in ln.text.lower().split()})
    guide = make_guide(
        "guide",
        gs,
        copy.deepcopy(tour.stops),
        copy.deepcopy(tour.guide),
        rng,
        answers=answers,
        errors=RecognitionErrors(tour.substitution, tour.deletion, tuple(vocab)),
    )
    agents: list[Agent] = [guide] + _pedestrians(tour, rng)
    body = SimBody(tour.world, rng, SimSettings.from_config(config), agents=agents, pose=start)
    return body, guide


def _progress(frac: float, t: float, width: int = 30) -> None:
    n = int(frac * width)
    sys.stderr.write(f"\r[{'#' * n}{'.' * (width - n)}] {frac * 100:5.1f}%  t={t:7.1f} s")
    sys.stderr.flush()


def run_tour(
    tour: TourScript | str | Path,
    config: dict[str, Any] | None = None,
    *,
    seed: int | None = None,
    realtime: bool = False,
    progress: bool = True,
    out_dir: str | Path | None = None,
    controller: str = "session",
    max_time: float | None = None,
    settle_time: float = 10.0,
) -> TourRun:
    """Play ``tour`` (a TourScript, a YAML path or a built-in name) and return the TourRun.

    ``seed`` overrides the tour's; ``controller`` "session" (the whole program) or "oracle"
    (the simulator alone); ``out_dir`` writes the run folder at the end; ``max_time`` (s)
    overrides the tour's limit; the run ends ``settle_time`` s after the guide's last line.
    """
    from ..config import default_config

    if not isinstance(tour, TourScript):
        tour = load_tour(tour)
    config = copy.deepcopy(config) if config is not None else default_config()
    seed = tour.seed if seed is None else int(seed)
    rng = np.random.default_rng(seed)
    body, guide = build_sim(tour, config, rng)
    limit = tour.max_time if max_time is None else float(max_time)
    session = None
    run = TourRun(tour, body, guide, None, seed)
    if out_dir is not None:
        run.out_dir = Path(out_dir)
        config.setdefault("dialog", {})["bundle_dir"] = str(run.out_dir / "map")
    if controller == "session":
        from ..dialog.session import Session
        from ..robot.clock import VirtualClock

        config.setdefault("loop", {})["seed"] = seed
        session = Session(
            config,
            body,
            source=SimGuideSource(guide),
            clock=VirtualClock(),
            rng=np.random.default_rng(seed + 1),
            extra_plugins=[("sim.guide", GuidePlugin(guide))],
            realtime=realtime,
        )
        run.session = session
    elif controller == "oracle":
        guide.settings.listen = False
        oracle = OracleFollower()
    else:
        raise ValueError(f"controller must be 'session' or 'oracle', got {controller!r}")
    start = body.pose
    wall0 = time.perf_counter()
    last_progress = -1.0
    following = False
    while True:
        if session is not None:
            if not session.step():
                break
            slam = session.last_slam
            if slam is not None and getattr(slam, "pose", None) is not None:
                p = slam.pose
                run.estimate_source = "slam"
            else:
                p = start.compose(body.odom_pose)
        else:
            body.read()
            if guide.phase in ("lead", "finish", "done") and not following:
                following = True
            cmd = (
                oracle.command(body.pose, guide, body.bumped, body.world)
                if following
                else VelocityCommand.stop()
            )
            body.send(cmd)
            p = start.compose(body.odom_pose)
            if realtime:
                delay = wall0 + body.time - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
        t = body.time
        run.estimated.append((round(t, 4), round(p.x, 4), round(p.y, 4), round(p.theta, 5)))
        if progress and t - last_progress >= 5.0:
            last_progress = t
            stops = max(1, len(guide.stops))
            _progress(min(1.0, guide._stop_index / stops), t)
        done = guide.done_since()
        if done is not None and t >= done + settle_time:
            run.completed = True
            break
        if t >= limit:
            break
    run.wall_time = time.perf_counter() - wall0
    run.sim_time = body.time
    if progress:
        _progress(1.0 if run.completed else guide._stop_index / max(1, len(guide.stops)), body.time)
        sys.stderr.write("\n")
    if session is not None:
        session.close()
    from .bench import compute_tour_metrics

    run.metrics = compute_tour_metrics(run)
    if run.out_dir is not None:
        write_run(run, run.out_dir)
    return run


def write_run(run: TourRun, out_dir: str | Path) -> Path:
    """Write the run folder (docs/simulator.md, "Run folder"). Returns the folder."""
    from .render import render_run

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if run.session is not None:
        run.session.write_transcript(out / "transcript.txt")
        run.session.write_transcript(out / "transcript.json")
    (out / "metrics.json").write_text(
        json.dumps(run.metrics, indent=2, sort_keys=True) + "\n", encoding="utf-8"
    )
    with open(out / "groundtruth.jsonl", "w", encoding="utf-8") as fh:
        header = {
            "type": "header",
            "world": run.world.name,
            "tour": run.tour.name,
            "seed": run.seed,
            "rate_hz": run.body.settings.rate_hz,
            "estimate_source": run.estimate_source,
        }
        fh.write(json.dumps(header) + "\n")
        for rec in run.body.groundtruth:
            fh.write(json.dumps({"type": "step", **rec}) + "\n")
        for c in run.body.collisions:
            fh.write(
                json.dumps({"type": "collision", "t": c.time, "what": c.what, "x": c.x, "y": c.y})
                + "\n"
            )
        for line in run.guide.said:
            fh.write(
                json.dumps(
                    {
                        "type": "speech",
                        "t": line.start,
                        "end": line.end,
                        "intended": line.intended,
                        "heard": line.heard,
                        "kind": line.kind,
                        "x": round(line.x, 3),
                        "y": round(line.y, 3),
                    }
                )
                + "\n"
            )
    with open(out / "estimated.csv", "w", encoding="utf-8") as fh:
        fh.write(f"# source: {run.estimate_source}\nt,x,y,theta\n")
        for row in run.estimated:
            fh.write(",".join(str(v) for v in row) + "\n")
    render_run(run, out / "trajectory.png")
    return out
