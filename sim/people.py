"""People and other moving things in the simulator: walking legs, pedestrians, standing
people and other wheelchairs.

Every agent has a true position ``(x, y)`` (m, map frame), a ``heading`` (rad) and a
``speed`` (m/s), and exposes

- ``circles()``: the K×3 array (cx, cy, r; m, map frame) the lidars see at leg height;
- ``body_radius``: the radius (m) used for collisions with the chair and for avoidance;
- ``step(t, dt, ctx)``: advance by ``dt`` seconds.

Legs follow a simple gait: while walking the two legs swing in antiphase along the walking
direction, ``step_length`` apart at most, one hip width apart sideways, so their
separation moves between about 0.12 and 0.4 m (thesis §5.1.2); standing, they stay side by
side. Leg radii are 0.05–0.07 m. Walkers follow planned paths through the world with a
social-force-like repulsion from the chair and from each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..robot.messages import Pose2D

if TYPE_CHECKING:
    from .world import World

__all__ = ["Gait", "Agent", "Walker", "StandingPerson", "OtherWheelchair", "SimContext"]


@dataclass
class SimContext:
    """What an agent may look at while stepping: the world, the chair's true pose, the chair's
    footprint radius, all agents and the simulation's random generator."""

    world: World
    chair: Pose2D
    chair_radius: float
    agents: list[Agent]
    rng: np.random.Generator
    #: the chair's footprint rectangle in its own frame: (back, front, half_width), m
    chair_rect: tuple[float, float, float] | None = None

    def chair_gap(self, x: float, y: float) -> tuple[float, float, float]:
        """Distance (m) from the map point (x, y) to the chair's footprint rectangle (0 on
        or inside it) and the outward unit normal (map frame) pointing away from it."""
        c = self.chair
        if self.chair_rect is None:  # no rectangle given: the footprint circle
            dx, dy = x - c.x, y - c.y
            n = math.hypot(dx, dy) or 1e-9
            return max(0.0, n - self.chair_radius), dx / n, dy / n
        b, f, h = self.chair_rect
        ct, st = math.cos(c.theta), math.sin(c.theta)
        lx = ct * (x - c.x) + st * (y - c.y)
        ly = -st * (x - c.x) + ct * (y - c.y)
        ex = lx - f if lx > f else (lx - b if lx < b else 0.0)
        ey = ly - h if ly > h else (ly + h if ly < -h else 0.0)
        d = math.hypot(ex, ey)
        if d < 1e-9:  # inside: push out through the nearest side
            sides = (
                (f - lx, 1.0, 0.0),
                (lx - b, -1.0, 0.0),
                (h - ly, 0.0, 1.0),
                (ly + h, 0.0, -1.0),
            )
            _, ex, ey = min(sides)
            d = 0.0
            n = 1.0
        else:
            n = d
        return d, (ct * ex - st * ey) / n, (st * ex + ct * ey) / n


@dataclass
class Gait:
    """Two legs of radius ``leg_radius`` (m), ``hip`` (m) half-width apart sideways, swinging
    up to ``stride`` (m) apart along the walking direction at full speed."""

    leg_radius: float = 0.06
    hip: float = 0.08
    stride: float = 0.34
    step_length: float = 0.65
    phase: float = 0.0

    @classmethod
    def random(cls, rng: np.random.Generator) -> Gait:
        return cls(
            leg_radius=float(rng.uniform(0.05, 0.07)),
            hip=float(rng.uniform(0.06, 0.09)),
            stride=float(rng.uniform(0.28, 0.36)),
            step_length=float(rng.uniform(0.55, 0.75)),
            phase=float(rng.uniform(0, 2 * math.pi)),
        )

    def advance(self, distance: float) -> None:
        """Move the gait phase on by ``distance`` (m) walked: half a cycle per step."""
        self.phase = (self.phase + math.pi * distance / self.step_length) % (2 * math.pi)

    def legs(self, x: float, y: float, heading: float, speed: float) -> np.ndarray:
        """The two leg circles (2×3, map frame) for a body at (x, y) facing ``heading``."""
        return np.array(self.leg_list(x, y, heading, speed))

    def leg_list(
        self, x: float, y: float, heading: float, speed: float
    ) -> list[tuple[float, float, float]]:
        """``legs`` as two (cx, cy, r) tuples (no array: the per-frame fast path)."""
        amp = 0.5 * self.stride * min(1.0, abs(speed) / 0.8)
        fwd = amp * math.sin(self.phase)
        c, s = math.cos(heading), math.sin(heading)
        # leg 1 left, leg 2 right; forward offsets in antiphase
        r = self.leg_radius
        return [
            (x + c * fwd - s * self.hip, y + s * fwd + c * self.hip, r),
            (x - c * fwd + s * self.hip, y - s * fwd - c * self.hip, r),
        ]


@dataclass
class Agent:
    """Base agent (see the module docstring)."""

    name: str
    x: float
    y: float
    heading: float = 0.0
    speed: float = 0.0
    kind: str = "person"
    body_radius: float = 0.25
    gait: Gait = field(default_factory=Gait)

    #: Whether a step blocked by a wall slides along it (``_wall_slide``). On for pedestrians
    #: (they froze against door jambs); off for the guide, whose approach and make-way logic
    #: handles walls itself: with the guide sliding too, the whole-program care-home tour
    #: stalled at t = 120 s (the chair wedged at a door it followed the guide through), and
    #: without it the same code completes (mechanism not traced further).
    slides_along_walls = False

    #: The discs (forward, left, radius; m, body frame) of a rigid body whose every step and
    #: turn is checked against the chair's footprint (``_keep_discs_off_chair``); empty: a
    #: person, whose body circle ``_keep_off_chair`` keeps off.
    _RIGID: ClassVar[tuple[tuple[float, float, float], ...]] = ()
    #: How near (m) a rigid body's disc may come to the chair's footprint.
    DISC_KEEP = 0.05

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def circles(self) -> np.ndarray:
        return np.array(self.circle_list()).reshape(-1, 3)

    def circle_list(self) -> list[tuple[float, float, float]]:
        """``circles()`` as (cx, cy, r) tuples (what the body gathers every frame)."""
        return self.gait.leg_list(self.x, self.y, self.heading, self.speed)

    def step(self, t: float, dt: float, ctx: SimContext) -> None:
        pass

    def state(self) -> dict:
        """Ground-truth record of this agent (JSON-serializable)."""
        return {
            "name": self.name,
            "kind": self.kind,
            "x": round(self.x, 4),
            "y": round(self.y, 4),
            "heading": round(self.heading, 4),
            "speed": round(self.speed, 3),
        }

    # -- motion helpers shared by walkers (scalar math: this runs for every agent every frame)
    def _move_towards(
        self,
        target: np.ndarray,
        desired_speed: float,
        dt: float,
        ctx: SimContext,
        avoid: bool = True,
    ) -> float:
        """Walk toward ``target`` at up to ``desired_speed`` with repulsion from the chair and
        other agents; never into walls. Returns the distance walked (m)."""
        px, py = self.x, self.y
        tgx, tgy = float(target[0]), float(target[1])
        if avoid:
            tgx, tgy = self._around_chair(px, py, tgx, tgy, ctx)
        tox, toy = tgx - px, tgy - py
        dist = math.hypot(tox, toy)
        if dist < 1e-6:
            self.speed = 0.0
            return 0.0
        plain = min(desired_speed, dist / dt) / dist
        wx, wy = tox * plain, toy * plain
        if avoid:
            rx, ry = self._repulsion(ctx)
            wx, wy = wx + rx, wy + ry
        sp = math.hypot(wx, wy)
        if sp > desired_speed and sp > 0:
            k = desired_speed / sp
            wx, wy, sp = wx * k, wy * k, desired_speed
        nx, ny = px + wx * dt, py + wy * dt
        wall = self.body_radius * 0.8
        if ctx.world.clearance_at(nx, ny) < wall:
            nx, ny = px + tox * plain * dt, py + toy * plain * dt  # plain path step
            mx, my = nx - px, ny - py
            if not self._step_ok(px, py, nx, ny, ctx):
                nx, ny = px, py  # never a step into a wall (the target lies beyond one)
                if self.slides_along_walls:
                    # against a wall or a door jamb: slide along it, a little away from it
                    nx, ny = self._wall_slide(px, py, mx, my, ctx)
            sp = math.hypot(nx - px, ny - py) / dt
        if avoid:
            nx, ny = self._keep_off_chair(px, py, nx, ny, ctx)
            sp = math.hypot(nx - px, ny - py) / dt
        moved = math.hypot(nx - px, ny - py)
        heading = self.heading
        if moved > 1e-6:
            target_heading = math.atan2(ny - py, nx - px)
            dh = math.atan2(
                math.sin(target_heading - self.heading), math.cos(target_heading - self.heading)
            )
            heading += max(-4.0 * dt, min(4.0 * dt, dh))  # turn at most 4 rad/s
        if avoid and self._RIGID:
            nx, ny, heading = self._keep_discs_off_chair(px, py, nx, ny, heading, ctx)
            moved = math.hypot(nx - px, ny - py)
            sp = moved / dt
        self.heading = heading
        self.x, self.y = nx, ny
        self.speed = sp
        self.gait.advance(moved)
        return moved

    def _step_ok(self, px: float, py: float, nx: float, ny: float, ctx: SimContext) -> bool:
        """A step may end closer to a wall than 0.8 body radii only if it does not lose
        clearance, and never closer than half a body radius."""
        c_new = ctx.world.clearance_at(nx, ny)
        if c_new < 0.5 * self.body_radius:
            return False
        return c_new >= 0.8 * self.body_radius or c_new >= ctx.world.clearance_at(px, py) - 0.005

    def _wall_slide(
        self, px: float, py: float, mx: float, my: float, ctx: SimContext
    ) -> tuple[float, float]:
        """Where a step (mx, my) (m, map frame) blocked by a wall ends instead: its part along
        the wall (the component against the clearance gradient dropped) plus a push of up to
        half its length away from the wall; the push alone when sliding is blocked too; no
        step at all when both are. Without this a walker pressed against a door jamb by the
        others' repulsion stood there for good, its straight step to the next path point
        cutting the jamb's corner."""
        h = 0.075
        w = ctx.world
        gx = w.clearance_at(px + h, py) - w.clearance_at(px - h, py)
        gy = w.clearance_at(px, py + h) - w.clearance_at(px, py - h)
        gn = math.hypot(gx, gy)
        step = math.hypot(mx, my)
        if gn < 1e-9 or step < 1e-9:
            return px, py
        gx, gy = gx / gn, gy / gn
        into = mx * gx + my * gy
        tx, ty = (mx - into * gx, my - into * gy) if into < 0 else (mx, my)
        push = 0.5 * step
        for cx, cy in ((tx + push * gx, ty + push * gy), (push * gx, push * gy)):
            k = min(1.0, step / max(math.hypot(cx, cy), 1e-9))
            nx, ny = px + cx * k, py + cy * k
            if self._step_ok(px, py, nx, ny, ctx):
                return nx, ny
        return px, py

    def _under_chair(self, x: float, y: float, ctx: SimContext) -> bool:
        """Whether (x, y) is too close to the chair for this body to stand there."""
        if ctx.chair_rect is None:
            return False
        return ctx.chair_gap(x, y)[0] < self.body_radius + 0.07

    def _skip_chair_points(self, path: np.ndarray, ctx: SimContext) -> np.ndarray:
        """Drop leading path points the chair stands on (walking round it reaches the next)."""
        while len(path) > 1 and self._under_chair(float(path[0][0]), float(path[0][1]), ctx):
            path = path[1:]
        return path

    def _around_chair(
        self, px: float, py: float, tx: float, ty: float, ctx: SimContext
    ) -> tuple[float, float]:
        """Where to head for to reach (tx, ty) without walking into the chair: the target
        itself when the straight line misses the chair's footprint (grown by the body
        radius), else the corner of the grown footprint that makes the shortest way round
        among those with room to stand (people walk around a chair, not through it)."""
        if ctx.chair_rect is None:
            return tx, ty
        c = ctx.chair
        reach = math.hypot(tx - px, ty - py) + 2.0
        if math.hypot(c.x - px, c.y - py) > reach and math.hypot(c.x - tx, c.y - ty) > reach:
            return tx, ty
        b, f, h = ctx.chair_rect
        grow = self.body_radius + 0.07
        ct, st = math.cos(c.theta), math.sin(c.theta)

        def local(x: float, y: float) -> tuple[float, float]:
            return ct * (x - c.x) + st * (y - c.y), -st * (x - c.x) + ct * (y - c.y)

        ax, ay = local(px, py)
        bx, by = local(tx, ty)
        if not _segment_hits_box(ax, ay, bx, by, b - grow, f + grow, -h - grow, h + grow):
            return tx, ty
        g2 = grow + 0.08  # corners a little outside the grown box, so the next leg is clear
        best, best_cost = (tx, ty), math.inf
        corners = ((f + g2, h + g2), (f + g2, -h - g2), (b - g2, h + g2), (b - g2, -h - g2))
        world_corners = [(c.x + ct * u - st * v, c.y + st * u + ct * v) for u, v in corners]
        # a corner is only a way round if the straight walk to it clears the walls
        frac = np.linspace(0.0, 1.0, 7)[1:]
        seg = np.array(
            [(px + k * (wx - px), py + k * (wy - py)) for wx, wy in world_corners for k in frac]
        )
        walkable = (ctx.world.clearance(seg) >= self.body_radius * 0.8).reshape(4, -1).all(axis=1)
        for (cx_, cy_), (wx, wy), ok in zip(corners, world_corners, walkable, strict=True):
            if not ok:
                continue
            if math.hypot(wx - px, wy - py) < 0.35:
                continue  # at this corner already (the chair's push keeps one a little off)
            if _segment_hits_box(ax, ay, cx_, cy_, b - grow, f + grow, -h - grow, h + grow):
                cost = 2.0 * (f - b + 2 * h)  # a corner behind the chair: go round another first
            else:
                cost = 0.0
            cost += math.hypot(wx - px, wy - py) + math.hypot(tx - wx, ty - wy)
            if cost < best_cost:
                best, best_cost = (wx, wy), cost
        return best

    def _keep_off_chair(
        self, px: float, py: float, nx: float, ny: float, ctx: SimContext
    ) -> tuple[float, float]:
        """People do not walk into the chair: a step that would bring the body within
        ``body_radius`` + 5 cm of the footprint (and closer than now) slides along it
        (the part of the step toward the chair is dropped), or is not taken."""
        keep = self.body_radius + 0.05
        gap = ctx.chair_gap(nx, ny)[0]
        if gap >= keep:
            return nx, ny
        # the slide uses the outward normal where the agent stands: the distance to the
        # convex footprint never shrinks along a step tangent to it there (with the normal at
        # the step's end the slide turned 0.1 mm into the chair at its corners, was refused,
        # and the guide / another wheelchair froze there: the office tour, seventh pass)
        gap0, gx, gy = ctx.chair_gap(px, py)
        if gap >= gap0:
            return nx, ny  # moving away (or along): always allowed
        mx, my = nx - px, ny - py
        toward = mx * gx + my * gy
        if toward < 0.0:
            sx, sy = px + mx - toward * gx, py + my - toward * gy
            if (
                ctx.chair_gap(sx, sy)[0] >= min(keep, gap0) - 1e-9
                and ctx.world.clearance_at(sx, sy) >= self.body_radius * 0.8
            ):
                return sx, sy
        return px, py

    def _discs_gap(self, x: float, y: float, heading: float, ctx: SimContext) -> float:
        """The smallest distance (m) from the edge of any of ``_RIGID``'s discs, placed at
        (x, y) facing ``heading`` (map frame), to the chair's footprint (< 0: inside it)."""
        return min(
            ctx.chair_gap(cx, cy)[0] - r for cx, cy, r in _placed(self._RIGID, x, y, heading)
        )

    def _keep_discs_off_chair(
        self, px: float, py: float, nx: float, ny: float, heading: float, ctx: SimContext
    ) -> tuple[float, float, float]:
        """For a rigid body (``_RIGID``): the step to (nx, ny) facing ``heading`` unless it
        brings a disc within ``DISC_KEEP`` m of the chair's footprint, and closer than now;
        then the step without the turn; else no step and no turn. ``_keep_off_chair`` keeps
        the body circle off the chair, but a wheelchair's castors reach beyond its body
        radius and swing with every turn: the office tour's other wheelchair pressed one
        into the chair's side and both stood for good (docs/tracking.md, eleventh pass)."""
        reach = max(math.hypot(u, v) + r for u, v, r in self._RIGID)
        if ctx.chair_gap(nx, ny)[0] >= reach + self.DISC_KEEP:
            return nx, ny, heading  # no disc can come that near (most steps: far off)
        gap0 = None
        for x, y, h in ((nx, ny, heading), (nx, ny, self.heading)):
            gap = self._discs_gap(x, y, h, ctx)
            if gap >= self.DISC_KEEP:
                return x, y, h
            if gap0 is None:
                gap0 = self._discs_gap(px, py, self.heading, ctx)
            if gap >= gap0:
                return x, y, h
        return px, py, self.heading

    def _repulsion(self, ctx: SimContext) -> tuple[float, float]:
        """Social-force repulsion (m/s) from the chair and the other agents: 0.8 e^(-gap/0.4)
        away from each within 1.5 m (gap between body circles; the chair's is its footprint's
        circumscribed circle, which keeps people passing it a step away from its sides)."""
        fx = fy = 0.0
        others = [(ctx.chair.x, ctx.chair.y, ctx.chair_radius)]
        others += [(a.x, a.y, a.body_radius) for a in ctx.agents if a is not self]
        for ox, oy, r in others:
            dx, dy = self.x - ox, self.y - oy
            n = math.hypot(dx, dy)
            gap = n - r - self.body_radius
            if n < 1e-6 or gap > 1.5:
                continue
            f = 0.8 * math.exp(-max(gap, 0.0) / 0.4) / n
            fx += dx * f
            fy += dy * f
        return fx, fy


def _segment_hits_box(
    ax: float, ay: float, bx: float, by: float, x0: float, x1: float, y0: float, y1: float
) -> bool:
    """Whether the segment a–b meets the axis-aligned box [x0, x1] × [y0, y1]
    (Liang–Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    dx, dy = bx - ax, by - ay
    for p, q in ((-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)):
        if abs(p) < 1e-12:
            if q < 0:
                return False
            continue
        r = q / p
        if p < 0:
            t0 = max(t0, r)
        else:
            t1 = min(t1, r)
        if t0 > t1:
            return False
    return True


@dataclass
class Walker(Agent):
    """A pedestrian walking a list of places (rooms/objects/points), looping if ``loop``.

    ``path`` is the planned polyline (K×2) of the current leg; ``goals`` the remaining goal
    points. ``start_time`` (s) delays the start; ``pause`` (s) is the wait at each goal.
    """

    kind: str = "pedestrian"
    slides_along_walls = True
    goals: list[tuple[float, float]] = field(default_factory=list)
    walk_speed: float = 1.0
    loop: bool = True
    start_time: float = 0.0
    pause: float = 2.0
    path: np.ndarray | None = None
    _goal_index: int = 0
    _wait_until: float = 0.0
    #: (time, distance to the goal) at the last headway progress; the back-off point
    _headway: tuple[float, float] | None = None
    _backoff: tuple[float, float] | None = None

    #: No 0.3 m closer to the goal for this long (s) within 3 m of the chair: step back.
    STUCK_S = 4.0

    def _check_headway(self, t: float, ctx: SimContext) -> None:
        """People who cannot get past each other or past the chair step back: no 0.3 m
        closer to the current goal in ``STUCK_S`` while within 3 m of the chair, the walker
        walks to a point 1.2 m further from the chair with room to stand (straight away from
        it, else up to 69° to either side), waits there 3 s and re-plans (deterministic: no
        random draws). Without this a walker squeezing between the chair and a wall, the
        other wheelchair beside it, and the chair waiting for the walker to clear its path
        waited for each other for good (the office tour's hallway)."""
        gx, gy = self.goals[self._goal_index % len(self.goals)]
        d_goal = math.hypot(self.x - gx, self.y - gy)
        if self._headway is None or d_goal < self._headway[1] - 0.3:
            self._headway = (t, d_goal)
            return
        if t - self._headway[0] < self.STUCK_S:
            return
        self._headway = (t, d_goal)
        dx, dy = self.x - ctx.chair.x, self.y - ctx.chair.y
        dist = math.hypot(dx, dy)
        if dist > 3.0 or dist < 1e-6:
            return
        ux, uy = dx / dist, dy / dist
        for turn in (0.0, 0.6, -0.6, 1.2, -1.2):
            c, s_ = math.cos(turn), math.sin(turn)
            bx, by = c * ux - s_ * uy, s_ * ux + c * uy
            px, py = self.x + 1.2 * bx, self.y + 1.2 * by
            line = np.column_stack([np.linspace(self.x, px, 7)[1:], np.linspace(self.y, py, 7)[1:]])
            if (ctx.world.clearance(line) >= self.body_radius).all():
                self._backoff = (px, py)
                self.path = None
                return

    def step(self, t: float, dt: float, ctx: SimContext) -> None:
        if t < self.start_time or t < self._wait_until or not self.goals:
            self.speed = 0.0
            self._headway = None
            return
        if self._backoff is not None:
            target = np.array(self._backoff)
            self._move_towards(target, self.walk_speed, dt, ctx)
            if math.hypot(self.x - target[0], self.y - target[1]) < 0.25 or self.speed < 0.05:
                self._backoff = None
                self._headway = None
                self._wait_until = t + 3.0  # let the others pass, then re-plan
            return
        self._check_headway(t, ctx)
        if self.path is None or len(self.path) == 0:
            goal = self.goals[self._goal_index % len(self.goals)]
            try:
                self.path = ctx.world.plan((self.x, self.y), goal, clearance=0.3)[1:]
            except ValueError:
                self.path = np.array([goal])
        self.path = self._skip_chair_points(self.path, ctx)
        target = self.path[0]
        self._move_towards(target, self.walk_speed, dt, ctx)
        if math.hypot(self.x - target[0], self.y - target[1]) < 0.25:
            self.path = self.path[1:]
            if len(self.path) == 0:
                self._goal_index += 1
                self.path = None
                self._wait_until = t + self.pause
                if not self.loop and self._goal_index >= len(self.goals):
                    self.goals = []


@dataclass
class StandingPerson(Agent):
    """Someone standing still (legs side by side, a little sway)."""

    kind: str = "standing"

    def step(self, t: float, dt: float, ctx: SimContext) -> None:
        self.speed = 0.0
        self.gait.phase = (self.gait.phase + dt) % (2 * math.pi)


@dataclass
class OtherWheelchair(Walker):
    """Another wheelchair driving between places: the lidars see its wheels and castors
    (four discs at its corners), slower than people (0.6 m/s by default)."""

    kind: str = "wheelchair"
    body_radius: float = 0.6
    walk_speed: float = 0.6

    #: the wheels and castors the lidars see (the castors reach 0.68 m from the centre,
    #: beyond ``body_radius``; each step and turn keeps them off the chair)
    _RIGID = ((0.55, 0.3, 0.05), (0.55, -0.3, 0.05), (-0.3, 0.3, 0.17), (-0.3, -0.3, 0.17))

    def circle_list(self) -> list[tuple[float, float, float]]:
        return _placed(self._RIGID, self.x, self.y, self.heading)


def _placed(
    discs: tuple[tuple[float, float, float], ...], x: float, y: float, heading: float
) -> list[tuple[float, float, float]]:
    """``discs`` (forward, left, radius; m, body frame) as (cx, cy, r) map-frame circles of a
    body at (x, y) facing ``heading`` (rad)."""
    c, s = math.cos(heading), math.sin(heading)
    return [(x + c * u - s * v, y + s * u + c * v, r) for u, v, r in discs]
