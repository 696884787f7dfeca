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

from ..robot.messages import Pose2D, VelocityCommand, wrap_angle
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
    when SLAM answers, else wheel odometry, in the *estimate's own frame*: SLAM's map frame,
    which is the odometry frame, whose origin is the chair's start pose),
    ``start_pose`` (the chair's true start pose in the world, so world = start_pose ∘
    estimate; ``estimated_world()`` applies it), ``wall_time`` and ``sim_time`` (s),
    ``completed`` (the guide finished the tour) and ``metrics``.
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
    start_pose: Pose2D = field(default_factory=Pose2D)
    interrupted: bool = False

    def estimated_world(self) -> np.ndarray:
        """The estimated trajectory in the world frame: rows (t, x, y, theta), N×4 (s, m,
        rad), ``start_pose`` composed with each estimate (SLAM's map frame and the odometry
        frame both start at the chair's start pose)."""
        if not self.estimated:
            return np.zeros((0, 4))
        e = np.asarray(self.estimated, dtype=float)
        s = self.start_pose
        c, si = math.cos(s.theta), math.sin(s.theta)
        x = s.x + c * e[:, 1] - si * e[:, 2]
        y = s.y + si * e[:, 1] + c * e[:, 2]
        th = np.angle(np.exp(1j * (e[:, 3] + s.theta)))
        return np.column_stack([e[:, 0], x, y, th])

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
    """A ground-truth follower: the simulator's stand-in for the whole program.

    It follows the guide's true trail (breadcrumbs every 0.3 m, so it goes through doors the
    way the guide did) with a dynamic-window controller: ten times a second it simulates
    1.2 s of each of 54 (v, w) commands (v from -0.25 to 1 m/s, reached within the
    acceleration limits) from the chair's true pose and velocity, drops those whose
    footprint would come within ``margin`` m of a wall or a person, and takes the one that
    ends nearest the breadcrumb ``lookahead`` m ahead (ties: faster, straighter; backing
    up costs extra). It stops ``standoff`` m from the guide, turning in place to face it.
    With no safe command it stands still; after a bump it plans a path to the guide.
    """

    _V = (-0.25, 0.0, 0.25, 0.5, 0.75, 1.0)
    _W = (-1.0, -0.6, -0.3, -0.1, 0.0, 0.1, 0.3, 0.6, 1.0)

    def __init__(
        self,
        standoff: float = 1.8,
        max_v: float = 1.0,
        max_w: float = 1.0,
        margin: float = 0.08,
        lookahead: float = 1.2,
        acc_v: float = 0.8,
        acc_w: float = 1.5,
    ):
        from ..robot.body import Footprint

        self.standoff, self.max_v, self.max_w = standoff, max_v, max_w
        self.margin, self.lookahead = margin, lookahead
        self.acc_v, self.acc_w = acc_v, acc_w
        self.trail: list[tuple[float, float]] = []
        self._bumped = False
        self._anchor: tuple[float, float, int] | None = None
        self._hold = 0
        self._last = VelocityCommand.stop("oracle")
        fp = Footprint()
        f, b, h = fp.center_x + fp.length / 2, fp.center_x - fp.length / 2, fp.width / 2
        # outline samples 0.14 m apart: with ``margin`` >= 0.07 no corner slips between them
        xs, ys = np.linspace(b, f, 9), np.linspace(-h, h, 6)[1:-1]
        self._outline = np.array(
            [(x, y) for x in xs for y in (-h, h)] + [(f, y) for y in ys] + [(b, y) for y in ys]
        )
        vv, ww = np.meshgrid(np.array(self._V) * max_v, np.array(self._W) * max_w)
        self._cand = np.column_stack([vv.ravel(), ww.ravel()])
        self._times = np.linspace(0.2, 1.2, 6)

    def _rollout(self, chair: Pose2D, vel: tuple[float, float]) -> tuple[np.ndarray, ...]:
        """Poses (K×J x, y, theta) of every candidate at ``self._times``, reaching the
        commanded (v, w) from the current ``vel`` within the acceleration limits."""
        k = len(self._cand)
        v = np.full(k, float(vel[0]))
        w = np.full(k, float(vel[1]))
        x = np.full(k, chair.x)
        y = np.full(k, chair.y)
        th = np.full(k, chair.theta)
        xs, ys, ths = [], [], []
        dt, n = 0.1, int(round(self._times[-1] / 0.1))
        for i in range(1, n + 1):
            v = v + np.clip(self._cand[:, 0] - v, -self.acc_v * dt, self.acc_v * dt)
            w = w + np.clip(self._cand[:, 1] - w, -self.acc_w * dt, self.acc_w * dt)
            mid = th + 0.5 * w * dt
            x = x + v * dt * np.cos(mid)
            y = y + v * dt * np.sin(mid)
            th = th + w * dt
            if i % 2 == 0:
                xs.append(x)
                ys.append(y)
                ths.append(th)
        return np.column_stack(xs), np.column_stack(ys), np.column_stack(ths)

    def _safe(
        self,
        poses: tuple[np.ndarray, ...],
        chair: Pose2D,
        world,
        agents,
        margin: float | None = None,
    ) -> np.ndarray:
        """Whether each candidate's swept footprint keeps ``margin`` (default
        ``self.margin``, m) from walls and ``self.margin`` from people (K booleans)."""
        margin = self.margin if margin is None else margin
        x, y, th = poses
        c, s_ = np.cos(th)[..., None], np.sin(th)[..., None]
        ox, oy = self._outline[:, 0], self._outline[:, 1]
        px = x[..., None] + c * ox - s_ * oy
        py = y[..., None] + s_ * ox + c * oy
        pts = np.column_stack([px.ravel(), py.ravel()])
        ok = (world.clearance(pts) > margin).reshape(px.shape).all(axis=(1, 2))
        for a in agents:
            if math.hypot(a.x - chair.x, a.y - chair.y) > 3.0:
                continue
            d = np.hypot(px - a.x, py - a.y) - (a.body_radius * 0.6 + self.margin)
            ok &= (d > 0).all(axis=(1, 2))
        return ok

    def command(
        self,
        chair: Pose2D,
        guide: Agent,
        bumped: bool = False,
        world=None,
        agents=(),
        velocity: tuple[float, float] = (0.0, 0.0),
    ) -> VelocityCommand:
        """The next command for the chair at true pose ``chair`` moving at ``velocity``
        (v m/s, w rad/s) after ``guide``; ``agents`` are the other people to keep off."""
        if bumped and not self._bumped:  # take a planned path instead of the guide's trail
            self._hold = 0
            if world is not None:
                for clearance in (0.5, 0.42):
                    try:
                        path = world.plan((chair.x, chair.y), (guide.x, guide.y), clearance)
                        self.trail = [tuple(p) for p in path[1:]]
                        break
                    except ValueError:
                        continue
        self._bumped = bumped
        gap0 = math.hypot(guide.x - chair.x, guide.y - chair.y)
        if (
            self._anchor is None
            or math.hypot(chair.x - self._anchor[0], chair.y - self._anchor[1]) > 0.3
            or gap0 < self.standoff + 0.5
        ):
            self._anchor = (chair.x, chair.y, 0)
        else:
            self._anchor = (self._anchor[0], self._anchor[1], self._anchor[2] + 1)
            if self._anchor[2] >= 200 and world is not None:  # 5 s stuck: plan a way round
                self._anchor = (chair.x, chair.y, 0)
                for clearance in (0.6, 0.5, 0.42):
                    try:
                        path = world.plan((chair.x, chair.y), (guide.x, guide.y), clearance)
                        self.trail = [tuple(p) for p in path[1:]]
                        break
                    except ValueError:
                        continue
        if (
            not self.trail
            or math.hypot(guide.x - self.trail[-1][0], guide.y - self.trail[-1][1]) > 0.3
        ):
            self.trail.append((guide.x, guide.y))
        # drop the breadcrumbs before the one nearest the chair (it has passed them)
        near = min(
            range(len(self.trail)),
            key=lambda i: math.hypot(self.trail[i][0] - chair.x, self.trail[i][1] - chair.y),
        )
        del self.trail[:near]
        gap = math.hypot(guide.x - chair.x, guide.y - chair.y)
        # the target: the first breadcrumb at least ``lookahead`` m away (or the last)
        tx, ty = self.trail[-1]
        for bx, by in self.trail:
            if math.hypot(bx - chair.x, by - chair.y) >= self.lookahead:
                tx, ty = bx, by
                break
        bearing = wrap_angle(math.atan2(ty - chair.y, tx - chair.x) - chair.theta)
        face = wrap_angle(math.atan2(guide.y - chair.y, guide.x - chair.x) - chair.theta)
        if gap < self.standoff:
            w = max(-self.max_w, min(self.max_w, 1.5 * face)) if abs(face) > 0.2 else 0.0
            if world is not None and w != 0.0:  # turn in place only where the front clears
                turns = np.abs(self._cand[:, 0]) < 1e-9
                ok = self._safe(self._rollout(chair, velocity), chair, world, agents) & turns
                if not ok.any():
                    return VelocityCommand(0.0, 0.0, "oracle standoff")
                k = int(np.argmin(np.where(ok, np.abs(self._cand[:, 1] - w), np.inf)))
                w = float(self._cand[k, 1])
            return VelocityCommand(0.0, w, "oracle standoff")
        if world is None:  # plain pure pursuit
            w = max(-self.max_w, min(self.max_w, 1.8 * bearing))
            if abs(bearing) > 0.8:
                return VelocityCommand(0.0, w, "oracle rotate")
            v = min(self.max_v, 0.8 * (gap - self.standoff) + 0.3) * max(0.0, math.cos(bearing))
            return VelocityCommand(v, w, "oracle follow")
        if self._hold > 0:
            self._hold -= 1
            return self._last
        self._hold = 3  # decide at 10 Hz
        poses = self._rollout(chair, velocity)
        ok = self._safe(poses, chair, world, agents)
        v = self._cand[:, 0]
        ex, ey, th = poses[0][:, -1], poses[1][:, -1], poses[2][:, -1]
        end_bearing = np.abs(np.angle(np.exp(1j * (np.arctan2(ty - ey, tx - ex) - th))))
        cost = np.hypot(tx - ex, ty - ey) + 0.3 * end_bearing - 0.05 * v
        slow = min(self.max_v, 0.8 * (gap - self.standoff) + 0.3)
        cost = np.where(v > slow + 1e-9, cost + 2.0 * (v - slow), cost)
        cost = np.where(v < 0, cost + 0.5, cost)  # backing up only when it clearly helps
        # standing still while the guide walks away is never the answer (a local minimum
        # where the short way round is blocked): turning the long way or backing up beats it
        idle = (np.abs(v) < 1e-9) & (np.abs(self._cand[:, 1]) < 0.15)
        cost = np.where(idle, cost + 1.0, cost)
        if not (ok & ~idle).any():
            # wedged (in a door at an angle): every move comes within the margin; a
            # narrower one from walls (still no contact; people keep theirs) lets it turn
            # or back out of there
            ok = self._safe(poses, chair, world, agents, margin=0.03)
        if ok.any():
            k = int(np.argmin(np.where(ok, cost, np.inf)))
            self._last = VelocityCommand(float(v[k]), float(self._cand[k, 1]), "oracle follow")
        else:  # nothing is safe: stand still (the guide comes back for the chair)
            self._last = VelocityCommand(0.0, 0.0, "oracle blocked")
        return self._last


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


def _later_start(
    tour: TourScript, from_stop: int, avoid: list[tuple[float, float]] = ()
) -> tuple[Pose2D, Pose2D]:
    """The chair's and the guide's start poses for a tour begun at stop ``from_stop``: the
    chair at the stop before it (the nearest spot with room to turn and 2 m from every
    point of ``avoid``, the other people's starts), facing the way to the stop; the guide
    ``front_distance`` + 0.3 m in front of it (or the nearest clear spot), facing it."""
    world = tour.world
    prev = tour.stops[from_stop - 1].point
    ok = world.distance >= 0.95
    if len(avoid):
        rows, cols = np.nonzero(ok)
        xy = world.grid.cell_to_world(np.column_stack([rows, cols]))
        near = np.zeros(len(xy), dtype=bool)
        for ax, ay in avoid:
            near |= np.hypot(xy[:, 0] - ax, xy[:, 1] - ay) < 2.0
        xy = xy[~near]
        k = int(np.argmin(np.hypot(xy[:, 0] - prev[0], xy[:, 1] - prev[1])))
        cx, cy = float(xy[k, 0]), float(xy[k, 1])
    else:
        cx, cy = world.nearest_clear(prev, 0.95)
    nxt = tour.stops[from_stop].point
    try:
        path = world.plan((cx, cy), nxt, 0.45)
        ahead = path[1] if len(path) > 1 else path[0]
    except ValueError:
        ahead = nxt
    chair = Pose2D(cx, cy, math.atan2(ahead[1] - cy, ahead[0] - cx))
    front = chair.compose(Pose2D(tour.guide.front_distance + 0.3, 0.0, 0.0))
    if world.clearance(np.array([[front.x, front.y]]))[0] < 0.4:
        gx, gy = world.nearest_clear((front.x, front.y), 0.4)
        front = Pose2D(gx, gy, 0.0)
    guide = Pose2D(front.x, front.y, math.atan2(chair.y - front.y, chair.x - front.x))
    return chair, guide


def build_sim(
    tour: TourScript,
    config: dict[str, Any] | None,
    rng: np.random.Generator,
    from_stop: int = 0,
) -> tuple[SimBody, Guide]:
    """The chair and every agent of ``tour`` (the guide first), drawing from ``rng``.

    ``from_stop`` > 0 begins the tour at that stop (0-based index into the route): the
    chair starts at the stop before it and the guide in front of it, and the route's
    earlier stops are dropped (to reproduce what happens late in a long tour quickly)."""
    start = tour.robot_start or tour.world.start
    gs = tour.guide_start or start.compose(Pose2D(3.0, 1.0, math.pi))
    if not tour.guide.start_in_front and tour.guide_start is None:
        gs = start.compose(Pose2D(tour.guide.front_distance + 0.3, 0.0, math.pi))
    stops = tour.stops
    if from_stop:
        if not 0 < from_stop < len(tour.stops):
            raise ValueError(
                f"tour {tour.name!r}: from_stop must be in 1..{len(tour.stops) - 1}, "
                f"got {from_stop}"
            )
        stops = tour.stops[from_stop:]
    answers = [TruthfulAnswers()]
    if tour.wrong_answer_rate > 0:
        answers = [NoisyAnswers(TruthfulAnswers(), tour.wrong_answer_rate, rng)]
    vocab = sorted({w for s in tour.stops for ln in s.lines for w in ln.text.lower().split()})
    guide = make_guide(
        "guide",
        gs,
        copy.deepcopy(stops),
        copy.deepcopy(tour.guide),
        rng,
        answers=answers,
        errors=RecognitionErrors(tour.substitution, tour.deletion, tuple(vocab)),
    )
    others = _pedestrians(tour, rng)  # (after the guide: the seed's draws stay in order)
    if from_stop:
        start, gs = _later_start(tour, from_stop, [(a.x, a.y) for a in others])
        guide.x, guide.y, guide.heading = gs.x, gs.y, gs.theta
    agents: list[Agent] = [guide] + others
    body = SimBody(tour.world, rng, SimSettings.from_config(config), agents=agents, pose=start)
    return body, guide


def _progress(frac: float, t: float, width: int = 30) -> None:
    n = int(frac * width)
    sys.stderr.write(f"\r[{'#' * n}{'.' * (width - n)}] {frac * 100:5.1f}%  t={t:7.1f} s")
    sys.stderr.flush()


def sim_session(config: dict[str, Any], body, guide, seed: int, *, realtime: bool = False):
    """The whole program (a :class:`~tourguide.dialog.session.Session`) on a simulated body,
    hearing the simulated ``guide`` as text and telling it what the chair says; virtual
    clock; the loop's generator seeded with ``seed + 1`` (``config["loop"]["seed"]`` is set
    to ``seed``)."""
    from ..dialog.session import Session
    from ..robot.clock import VirtualClock

    config.setdefault("loop", {})["seed"] = seed
    return Session(
        config,
        body,
        source=SimGuideSource(guide),
        clock=VirtualClock(),
        rng=np.random.default_rng(seed + 1),
        extra_plugins=[("sim.guide", GuidePlugin(guide))],
        realtime=realtime,
    )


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
    from_stop: int = 0,
) -> TourRun:
    """Play ``tour`` (a TourScript, a YAML path or a built-in name) and return the TourRun.

    ``seed`` overrides the tour's; ``controller`` "session" (the whole program) or "oracle"
    (the simulator alone); ``out_dir`` writes the run folder at the end; ``max_time`` (s)
    overrides the tour's limit; the run ends ``settle_time`` s after the guide's last line;
    ``from_stop`` begins the tour at that stop of the route (see ``build_sim``).
    """
    from ..config import default_config

    if not isinstance(tour, TourScript):
        tour = load_tour(tour)
    config = copy.deepcopy(config) if config is not None else default_config()
    seed = tour.seed if seed is None else int(seed)
    rng = np.random.default_rng(seed)
    body, guide = build_sim(tour, config, rng, from_stop=from_stop)
    limit = tour.max_time if max_time is None else float(max_time)
    session = None
    run = TourRun(tour, body, guide, None, seed)
    if out_dir is not None:
        run.out_dir = Path(out_dir)
        config.setdefault("dialog", {})["bundle_dir"] = str(run.out_dir / "map")
    if controller == "session":
        session = sim_session(config, body, guide, seed, realtime=realtime)
        run.session = session
    elif controller == "oracle":
        guide.settings.listen = False
        st = body.settings
        oracle = OracleFollower(
            max_v=st.max_v, max_w=st.max_w, acc_v=st.max_acc_v, acc_w=st.max_acc_w
        )
    else:
        raise ValueError(f"controller must be 'session' or 'oracle', got {controller!r}")
    start = body.pose
    run.start_pose = start
    wall0 = time.perf_counter()
    last_progress = -1.0
    following = False
    try:  # an interrupted run (Ctrl-C, SIGTERM in the CLI) still writes its folder
        while True:
            if session is not None:
                if not session.step():
                    break
                slam = session.last_slam
                if slam is not None and getattr(slam, "pose", None) is not None:
                    p = slam.pose  # map frame (= odometry frame: origin at the start pose)
                    run.estimate_source = "slam"
                else:
                    p = body.odom_pose
            else:
                body.read()
                if guide.phase in ("lead", "finish", "done") and not following:
                    following = True
                cmd = (
                    oracle.command(
                        body.pose, guide, body.bumped, body.world, body.agents[1:], (body.v, body.w)
                    )
                    if following
                    else VelocityCommand.stop()
                )
                body.send(cmd)
                p = body.odom_pose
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
    except KeyboardInterrupt:
        run.interrupted = True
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
        fh.write(f"# source: {run.estimate_source} (world frame)\nt,x,y,theta\n")
        for t, x, y, th in run.estimated_world():
            fh.write(f"{t:.4f},{x:.4f},{y:.4f},{th:.5f}\n")
    render_run(run, out / "trajectory.png")
    return out
