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
from typing import TYPE_CHECKING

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
        amp = 0.5 * self.stride * min(1.0, abs(speed) / 0.8)
        fwd = amp * math.sin(self.phase)
        c, s = math.cos(heading), math.sin(heading)
        # leg 1 left, leg 2 right; forward offsets in antiphase
        l1 = (x + c * fwd - s * self.hip, y + s * fwd + c * self.hip)
        l2 = (x - c * fwd + s * self.hip, y - s * fwd - c * self.hip)
        r = self.leg_radius
        return np.array([[l1[0], l1[1], r], [l2[0], l2[1], r]])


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

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def circles(self) -> np.ndarray:
        return self.gait.legs(self.x, self.y, self.heading, self.speed)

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

    # -- motion helpers shared by walkers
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
        pos = self.position
        to = target - pos
        dist = float(np.hypot(*to))
        if dist < 1e-6:
            self.speed = 0.0
            return 0.0
        want = to / dist * min(desired_speed, dist / dt)
        if avoid:
            want = want + self._repulsion(ctx)
        sp = float(np.hypot(*want))
        if sp > desired_speed and sp > 0:
            want = want * (desired_speed / sp)
            sp = desired_speed
        new = pos + want * dt
        if ctx.world.clearance_at(new[0], new[1]) < self.body_radius * 0.8:
            new = pos + to / dist * min(desired_speed, dist / dt) * dt  # plain path step
            sp = float(np.hypot(*(new - pos))) / dt
        moved = float(np.hypot(*(new - pos)))
        if moved > 1e-6:
            target_heading = math.atan2(new[1] - pos[1], new[0] - pos[0])
            dh = math.atan2(
                math.sin(target_heading - self.heading), math.cos(target_heading - self.heading)
            )
            self.heading += max(-4.0 * dt, min(4.0 * dt, dh))  # turn at most 4 rad/s
        self.x, self.y = float(new[0]), float(new[1])
        self.speed = sp
        self.gait.advance(moved)
        return moved

    def _repulsion(self, ctx: SimContext) -> np.ndarray:
        """Social-force repulsion (m/s) from the chair and the other agents: 0.8 e^(-gap/0.4)
        away from each within 1.5 m (gap between body circles)."""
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
        return np.array([fx, fy])


@dataclass
class Walker(Agent):
    """A pedestrian walking a list of places (rooms/objects/points), looping if ``loop``.

    ``path`` is the planned polyline (K×2) of the current leg; ``goals`` the remaining goal
    points. ``start_time`` (s) delays the start; ``pause`` (s) is the wait at each goal.
    """

    kind: str = "pedestrian"
    goals: list[tuple[float, float]] = field(default_factory=list)
    walk_speed: float = 1.0
    loop: bool = True
    start_time: float = 0.0
    pause: float = 2.0
    path: np.ndarray | None = None
    _goal_index: int = 0
    _wait_until: float = 0.0

    def step(self, t: float, dt: float, ctx: SimContext) -> None:
        if t < self.start_time or t < self._wait_until or not self.goals:
            self.speed = 0.0
            return
        if self.path is None or len(self.path) == 0:
            goal = self.goals[self._goal_index % len(self.goals)]
            try:
                self.path = ctx.world.plan((self.x, self.y), goal, clearance=0.3)[1:]
            except ValueError:
                self.path = np.array([goal])
        target = self.path[0]
        self._move_towards(target, self.walk_speed, dt, ctx)
        if np.hypot(*(self.position - target)) < 0.25:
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

    def circles(self) -> np.ndarray:
        c, s = math.cos(self.heading), math.sin(self.heading)
        pts = np.array([[0.55, 0.3], [0.55, -0.3], [-0.3, 0.3], [-0.3, -0.3]])
        rad = np.array([0.05, 0.05, 0.17, 0.17])
        xy = pts @ np.array([[c, s], [-s, c]]) + np.array([self.x, self.y])
        return np.column_stack([xy, rad])
