"""The simulated wheelchair: differential drive, two lidars, wheel odometry, collisions.

``SimBody.read()`` advances the simulation by one sensor period (1/rate_hz s): it applies the
last command within the velocity and acceleration limits, moves the chair (unless the move
would put the footprint into a wall or a person: then the chair stays put, the bump is
counted and the velocities drop to zero), steps every agent, and returns a SensorFrame with
noisy wheel odometry and the "front" and "rear" LaserScans.

Lidars (thesis §3.2.1): two Hokuyo UTM-30LX, 270° field of view in 1081 beams (0.25°),
0.02–30 m, 40 Hz. The front one sits low under the footrest at the front of the footprint
facing forward; the rear one higher under the seat facing backward; together they see
360°. At both heights (0.2 m and 0.45 m) a standing person's legs are what the beam meets
(the thesis tracks the guide "at any orientation ... even behind the wheelchair" from both
lasers), so both lidars see legs. Noise: Gaussian range noise, random dropouts (no return)
and no-return beams reported as ``range_max``.

Odometry: per run a systematic distance scale error (N(0, scale_sigma)) and a heading drift
per metre travelled (N(0, drift_deg_per_m)) are drawn, and white noise is added per step
(std ``noise_dist`` m per √m, ``noise_heading_deg`` ° per √m, ``noise_rot`` rad per √rad).
All randomness comes from the generator given to the body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..robot.body import Footprint, LidarMount, RobotBody
from ..robot.messages import LaserScan, Odometry, Pose2D, SensorFrame, VelocityCommand, wrap_angle
from .people import Agent, SimContext
from .raycast import cast_scans, compact_distance, rect_touch
from .world import World, load_world

__all__ = ["SimSettings", "SimBody", "Collision", "default_lidars"]


@dataclass
class SimSettings:
    """The ``[sim]`` section of defaults.toml as a dataclass (same key names)."""

    rate_hz: float = 40.0
    max_v: float = 1.0
    max_w: float = 1.0
    max_acc_v: float = 0.8
    max_dec_v: float = 2.0
    max_acc_w: float = 1.5
    odom_scale_sigma: float = 0.02
    odom_drift_deg_per_m: float = 0.2
    odom_noise_dist: float = 0.01
    odom_noise_heading_deg: float = 1.0
    odom_noise_rot: float = 0.01
    range_noise: float = 0.01
    dropout_rate: float = 0.002
    front_height: float = 0.2
    rear_height: float = 0.45
    beams: int = 1081
    fov_deg: float = 270.0
    range_max: float = 30.0

    @classmethod
    def from_config(cls, config: dict[str, Any] | None) -> SimSettings:
        sec = dict((config or {}).get("sim", {}))
        known = {f for f in cls.__dataclass_fields__}
        return cls(**{k: v for k, v in sec.items() if k in known})


def default_lidars(fp: Footprint, s: SimSettings) -> tuple[LidarMount, LidarMount]:
    """The front (low, forward) and rear (under the seat, backward) lidar mounts."""
    front_x = fp.center_x + fp.length / 2 - 0.05
    rear_x = fp.center_x - fp.length / 2 + 0.25
    fov = math.radians(s.fov_deg)
    return (
        LidarMount(
            "front",
            Pose2D(front_x, 0.0, 0.0),
            fov,
            s.beams,
            0.02,
            s.range_max,
            s.rate_hz,
            s.front_height,
        ),
        LidarMount(
            "rear",
            Pose2D(rear_x, 0.0, math.pi),
            fov,
            s.beams,
            0.02,
            s.range_max,
            s.rate_hz,
            s.rear_height,
        ),
    )


@dataclass(frozen=True)
class Collision:
    """A bump: ``time`` (s), what was hit ("wall" or an agent's name), the chair's true pose."""

    time: float
    what: str
    x: float
    y: float


@dataclass
class SimBody(RobotBody):
    """The simulated chair in ``world`` with ``agents`` (people, the guide, other chairs)."""

    world: World
    rng: np.random.Generator
    settings: SimSettings = field(default_factory=SimSettings)
    agents: list[Agent] = field(default_factory=list)
    pose: Pose2D | None = None
    name: str = "sim"
    record: bool = True

    def __post_init__(self) -> None:
        s = self.settings
        self.dt = 1.0 / s.rate_hz
        self.time = 0.0
        self.pose = self.pose or self.world.start
        self._fp = Footprint()
        self._lidars = default_lidars(self._fp, s)
        self.cmd = VelocityCommand.stop("start")
        self.v = 0.0
        self.w = 0.0
        self.odom_pose = Pose2D()
        self.scale_error = float(self.rng.normal(0.0, s.odom_scale_sigma))
        self.drift_per_m = math.radians(float(self.rng.normal(0.0, s.odom_drift_deg_per_m)))
        self.collisions: list[Collision] = []
        self._in_contact: set[str] = set()
        self._contact_pose = self.pose
        self._blocked_last = False
        self.distance_travelled = 0.0
        g = self.world.grid
        if abs(g.origin.theta) > 1e-9:
            raise ValueError(
                f"world {self.world.name!r}: maps with a rotated origin are not supported"
            )
        self._blocked = ~g.free()
        self._dist_cells = compact_distance(self.world.distance / g.resolution)
        self._circles = np.zeros((0, 3))
        self._owners = np.zeros(0, dtype=np.int64)
        self._gather_circles()
        #: people who walked into the chair (not the chair's collisions; docs/simulator.md)
        self.people_contacts: list[Collision] = []
        self._touching: set[str] = set()
        self._gt: list[tuple] = []
        self._gt_dicts: list[dict] | None = None
        self._angles = {
            m.name: m.angle_min + m.angle_increment * np.arange(m.beams) for m in self._lidars
        }
        m0 = self._lidars[0]
        self._same_fan = all(
            (m.angle_min, m.angle_increment, m.beams, m.range_min, m.range_max)
            == (m0.angle_min, m0.angle_increment, m0.beams, m0.range_min, m0.range_max)
            for m in self._lidars
        )
        # noise is drawn in blocks of frames (one generator call per second of data)
        self._noise_block = np.zeros((0, len(self._lidars), m0.beams), dtype=np.float32)
        self._noise_next = 0
        self._beam_count = 0  # beams emitted so far (the dropout stream position)
        self._drops = np.zeros(0, dtype=np.int64)
        self._fp_radius = self._fp.radius
        fp = self._fp
        self._fp_rect = (
            fp.center_x - fp.length / 2,
            fp.center_x + fp.length / 2,
            fp.width / 2,
        )
        # footprint outline samples (robot frame) for wall contact, every ~5 cm
        c = self._fp.corners()
        pts = []
        for i in range(4):
            a, b = c[i], c[(i + 1) % 4]
            n = max(2, int(np.hypot(*(b - a)) / 0.05))
            pts.append(a + np.linspace(0, 1, n, endpoint=False)[:, None] * (b - a))
        self._outline = np.vstack(pts)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_world(
        cls,
        name_or_path: str | Path | World,
        config: dict[str, Any] | None,
        rng: np.random.Generator,
        **kw: Any,
    ) -> SimBody:
        """A body in a built-in world (``care_home``, ``office``), a world file or a World."""
        world = name_or_path if isinstance(name_or_path, World) else load_world(name_or_path)
        return cls(world, rng, SimSettings.from_config(config), **kw)

    # ------------------------------------------------------------------ RobotBody
    @property
    def footprint(self) -> Footprint:
        return self._fp

    @property
    def lidars(self) -> tuple[LidarMount, ...]:
        return self._lidars

    @property
    def guide(self):
        """The guide agent, or None."""
        for a in self.agents:
            if a.kind == "guide":
                return a
        return None

    @property
    def bumped(self) -> bool:
        """Whether the last step's move was blocked by a wall or a person."""
        return self._blocked_last

    def send(self, cmd: VelocityCommand) -> None:
        self.cmd = cmd

    def stop(self) -> None:
        self.cmd = VelocityCommand.stop("stop")
        self.v = self.w = 0.0

    def read(self) -> SensorFrame:
        dt, s = self.dt, self.settings
        # kinematics with limits
        tv = max(-s.max_v, min(s.max_v, self.cmd.v))
        tw = max(-s.max_w, min(s.max_w, self.cmd.w))
        # slowing down (towards zero, not through it) brakes at max_dec_v: wheelchair
        # controllers set deceleration separately from, and higher than, acceleration
        braking = abs(tv) < abs(self.v) and tv * self.v >= 0.0
        acc = s.max_dec_v if braking else s.max_acc_v
        self.v += max(-acc * dt, min(acc * dt, tv - self.v))
        self.w += max(-s.max_acc_w * dt, min(s.max_acc_w * dt, tw - self.w))
        new = _integrate(self.pose, self.v, self.w, dt)
        moving = abs(self.v) > 1e-9 or abs(self.w) > 1e-9
        # a stopped chair collides with nothing; people already touching it walked into it
        hit = (self._contact(new) - self._touching) if moving else set()
        if hit:
            for what in hit - self._in_contact:
                self.collisions.append(Collision(self.time + dt, what, self.pose.x, self.pose.y))
            if not self._in_contact:
                self._contact_pose = self.pose
            self._in_contact |= hit
            self.v = self.w = 0.0
            ds, dth = 0.0, 0.0
            self._blocked_last = True
        else:
            # one bump lasts until the chair has moved 0.1 m (or turned 0.1 rad) away from it
            cp = self._contact_pose
            if self._in_contact and (
                cp.distance_to(new) > 0.1 or abs(wrap_angle(new.theta - cp.theta)) > 0.1
            ):
                self._in_contact = set()
            self._blocked_last = False
            ds = self.v * dt
            dth = self.w * dt
            self.pose = new
            self.distance_travelled += abs(ds)
        self.time += dt
        # odometry
        self.odom_pose, mv, mw = self._odometry(ds, dth)
        # people
        ctx = SimContext(
            self.world, self.pose, self._fp_radius, self.agents, self.rng, self._fp_rect
        )
        for a in self.agents:
            a.step(self.time, dt, ctx)
        self._gather_circles()
        touching = self._agent_contact(self.pose) if self.agents else set()
        for name in touching - self._touching:  # someone walked into the chair
            self.people_contacts.append(Collision(self.time, name, self.pose.x, self.pose.y))
        self._touching = touching
        scans = self._scans()
        if self.record:
            self._record()
        return SensorFrame(self.time, Odometry(self.time, self.odom_pose, mv, mw), scans)

    # ------------------------------------------------------------------ internals
    def _odometry(self, ds: float, dth: float) -> tuple[Pose2D, float, float]:
        s, rng = self.settings, self.rng
        a = abs(ds)
        mds = ds * (1.0 + self.scale_error)
        mdth = dth + self.drift_per_m * a
        if s.odom_noise_dist > 0 or s.odom_noise_heading_deg > 0 or s.odom_noise_rot > 0:
            n = rng.standard_normal(2)
            mds += n[0] * s.odom_noise_dist * math.sqrt(a)
            mdth += n[1] * (
                math.radians(s.odom_noise_heading_deg) * math.sqrt(a)
                + s.odom_noise_rot * math.sqrt(abs(dth))
            )
        pose = _integrate_delta(self.odom_pose, mds, mdth)
        return pose, mds / self.dt, mdth / self.dt

    def _contact(self, pose: Pose2D) -> set[str]:
        """What the footprint at ``pose`` touches: "wall" and/or agent names."""
        hit: set[str] = set()
        if self.world.clearance_at(pose.x, pose.y) <= self._fp.radius + 0.05:
            pts = pose.transform_points(self._outline)
            g = self.world.grid
            rc = g.world_to_cell(pts)
            ok = g.in_bounds(rc)
            if not ok.all() or self._blocked[rc[:, 0], rc[:, 1]].any():
                hit.add("wall")
        if self.agents:
            hit |= self._agent_contact(pose)
        return hit

    def _gather_circles(self) -> None:
        """Every agent's circles (legs, wheels) at their current positions, with owners."""
        if not self.agents:
            return
        rows: list[tuple[float, float, float]] = []
        owners: list[int] = []
        for i, a in enumerate(self.agents):
            c = a.circle_list()
            rows += c
            owners += [i] * len(c)
        self._circles = np.array(rows, dtype=float).reshape(-1, 3)
        self._owners = np.array(owners, dtype=np.int64)

    def _agent_contact(self, pose: Pose2D) -> set[str]:
        """Names of the agents whose circles touch the footprint at ``pose``."""
        if len(self._circles) == 0:
            return set()
        b, f, h = self._fp_rect
        k = rect_touch(self._circles, pose.x, pose.y, pose.theta, b, f, h)
        return {self.agents[int(i)].name for i in self._owners[k]} if len(k) else set()

    def _frame_noise(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Range noise (S×beams, m) and the flat indices of dropped beams for this frame.

        Gaussian noise is drawn a block of 40 frames at a time. Dropouts: the beams of all
        frames form one Bernoulli(dropout_rate) stream; the gaps between dropped beams are
        geometric, drawn in blocks (the same law as one draw per beam, ~400x fewer draws).
        """
        s = self.settings
        k, n = len(self._lidars), self._lidars[0].beams
        gauss = None
        if s.range_noise > 0:
            if self._noise_next >= len(self._noise_block):
                self._noise_block = self.rng.standard_normal((40, k, n), dtype=np.float32)
                self._noise_block *= np.float32(s.range_noise)
                self._noise_next = 0
            gauss = self._noise_block[self._noise_next]
            self._noise_next += 1
        drops = None
        if s.dropout_rate > 0:
            start, end = self._beam_count, self._beam_count + k * n
            # self._drops: absolute stream positions of the next dropped beams (sorted)
            while len(self._drops) == 0 or self._drops[-1] < end:
                last = self._drops[-1] if len(self._drops) else -1
                more = last + np.cumsum(self.rng.geometric(s.dropout_rate, 256))
                self._drops = np.concatenate([self._drops, more])
            cut = int(np.searchsorted(self._drops, end))
            drops = self._drops[:cut] - start
            self._drops = self._drops[cut:]
        self._beam_count += k * n
        return gauss, drops

    def _scans(self) -> tuple[LaserScan, ...]:
        """Cast every lidar at the current true pose (one compiled call for all of them)."""
        g = self.world.grid
        sensors = np.empty((len(self._lidars), 3))
        for i, m in enumerate(self._lidars):
            sp = self.pose.compose(m.pose)
            sensors[i] = (sp.x, sp.y, sp.theta)
        gauss, drops = self._frame_noise()
        origin = (g.origin.x, g.origin.y)
        m0 = self._lidars[0]
        if self._same_fan:
            ranges = cast_scans(
                self._dist_cells, origin, g.resolution, sensors, m0.angle_min,
                m0.angle_increment, m0.beams, m0.range_min, m0.range_max, self._circles,
                gauss, drops,
            )  # fmt: skip
        else:  # lidars of different geometry: one call each
            ranges = np.empty((len(self._lidars), m0.beams))
            for i, m in enumerate(self._lidars):
                sel = None
                if drops is not None:
                    d = drops[(drops >= i * m0.beams) & (drops < (i + 1) * m0.beams)]
                    sel = d - i * m0.beams
                ranges[i] = cast_scans(
                    self._dist_cells, origin, g.resolution, sensors[i : i + 1], m.angle_min,
                    m.angle_increment, m.beams, m.range_min, m.range_max, self._circles,
                    None if gauss is None else gauss[i : i + 1], sel,
                )[0]  # fmt: skip
        return tuple(
            LaserScan(
                self.time,
                ranges[i],
                m.angle_min,
                m.angle_increment,
                m.range_min,
                m.range_max,
                m.pose,
                m.name,
            )
            for i, m in enumerate(self._lidars)
        )

    def _record(self) -> None:
        p, o = self.pose, self.odom_pose
        g = self.guide
        gs = (
            (g.x, g.y, g.heading, g.speed, g.phase, g.activity, g._stop_index)
            if g is not None
            else None
        )
        others = tuple(
            (a.name, a.kind, a.x, a.y, a.heading, a.speed) for a in self.agents if a.kind != "guide"
        )
        self._gt.append(
            (
                self.time,
                p.x,
                p.y,
                p.theta,
                self.v,
                self.w,
                o.x,
                o.y,
                o.theta,
                self.cmd.v,
                self.cmd.w,
                len(self.collisions),
                gs,
                others,
            )
        )
        self._gt_dicts = None

    @property
    def groundtruth(self) -> list[dict]:
        """Per-step ground truth as records (docs/formats.md, "Ground-truth log"): time ``t``
        (s), the chair's true ``x``, ``y``, ``theta``, velocities ``v``, ``w``, the odometry
        pose ``odom``, the command ``cmd``, the collision count so far, the ``guide`` and
        the other ``people`` (true positions, m, map frame)."""
        if self._gt_dicts is None:
            out = []
            for t, x, y, th, v, w, ox, oy, oth, cv, cw, nc, gs, others in self._gt:
                rec = {
                    "t": round(t, 4),
                    "x": round(x, 4),
                    "y": round(y, 4),
                    "theta": round(th, 5),
                    "v": round(v, 4),
                    "w": round(w, 4),
                    "odom": [round(ox, 4), round(oy, 4), round(oth, 5)],
                    "cmd": [round(cv, 4), round(cw, 4)],
                    "collisions": nc,
                }
                if gs is not None:
                    rec["guide"] = {
                        "x": round(gs[0], 4),
                        "y": round(gs[1], 4),
                        "heading": round(gs[2], 4),
                        "speed": round(gs[3], 3),
                        "phase": gs[4],
                        "activity": gs[5],
                        "stop": gs[6],
                    }
                if others:
                    rec["people"] = [
                        {
                            "name": n,
                            "kind": k,
                            "x": round(px, 4),
                            "y": round(py, 4),
                            "heading": round(ph, 4),
                            "speed": round(ps, 3),
                        }
                        for n, k, px, py, ph, ps in others
                    ]
                out.append(rec)
            self._gt_dicts = out
        return self._gt_dicts


def _integrate(p: Pose2D, v: float, w: float, dt: float) -> Pose2D:
    """Exact arc integration of (v, w) over dt from pose p."""
    return _integrate_delta(p, v * dt, w * dt)


def _integrate_delta(p: Pose2D, ds: float, dth: float) -> Pose2D:
    if abs(dth) < 1e-9:
        dx, dy = ds * math.cos(p.theta + dth / 2), ds * math.sin(p.theta + dth / 2)
    else:
        r = ds / dth
        dx = r * (math.sin(p.theta + dth) - math.sin(p.theta))
        dy = -r * (math.cos(p.theta + dth) - math.cos(p.theta))
    return Pose2D(p.x + dx, p.y + dy, wrap_angle(p.theta + dth))
