"""The text console: type as the guide, see the chair's replies, actions and events.

Lines starting with ``:`` are console commands (``:help`` lists them); anything else is what
the guide says. After each line the loop runs ``step_seconds`` of loop time so the chair can
answer and act. Works with the text body (``:pose``, ``:guide`` place things by hand) and with
the simulated body (``:walk ROOM`` makes the simulated guide walk there).
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable
from typing import Any

import numpy as np

from ..robot.messages import Pose2D
from .session import Session

__all__ = ["Console", "render_map"]

HELP = """\
Type what the guide says (e.g. "I am in front of you", "follow me", "we are in the kitchen").
Console commands:
  :help                 this text
  :where                the chair's pose, mode, state and the guide's position
  :map                  a small text view of the current map (# wall, . free, R chair, letters: tags)
  :tags                 the places and objects recorded so far
  :wait SECONDS         let time pass (the chair keeps following / driving)
  :pose X Y THETA       (text body) set the chair's pose (m, m, rad)
  :guide X Y | none     (text body) put the guide at X, Y in the chair's frame (m), or remove them
  :walk PLACE           (sim body) the simulated guide walks to a room or object of the world
  :quit                 leave"""


def render_map(grid, pose: Pose2D | None, tags, width: int = 72) -> list[str]:
    """A character view of ``grid`` at most ``width`` columns wide (row 0 printed last)."""
    if grid is None:
        return ["(no map yet)"]
    step = max(1, int(math.ceil(grid.width / width)))
    h, w = grid.height // step, grid.width // step
    data = grid.data[: h * step, : w * step].reshape(h, step, w, step)
    occ = (data >= grid.occupied_thresh).any(axis=(1, 3))
    free = ((data >= 0) & (data <= grid.free_thresh)).any(axis=(1, 3))
    chars = np.full((h, w), " ", dtype="<U1")
    chars[free] = "."
    chars[occ] = "#"

    def put(x: float, y: float, ch: str) -> None:
        rc = grid.world_to_cell(np.array([[x, y]]))[0] // step
        if 0 <= rc[0] < h and 0 <= rc[1] < w:
            chars[rc[0], rc[1]] = ch

    for tag in tags:
        if tag.pose is not None:
            put(
                tag.pose.x,
                tag.pose.y,
                tag.label[:1].upper() if tag.kind == "place" else tag.label[:1].lower(),
            )
    if pose is not None:
        put(pose.x, pose.y, "R")
    return ["".join(row) for row in chars[::-1]]


class Console:
    """Drives a Session from typed lines; ``handle(line)`` returns the lines to print."""

    def __init__(
        self,
        session: Session,
        *,
        text_guide: Any = None,
        walk: Callable[[str], str] | None = None,
        step_seconds: float = 0.5,
    ) -> None:
        self.session = session
        self.text_guide = text_guide
        self.walk = walk
        self.step_seconds = step_seconds
        self.done = False

    def _run(self, seconds: float) -> list[str]:
        s = self.session
        n_lines, n_actions = len(s.transcript), len(s.dialog.actions)
        s.advance(seconds)
        out = []
        for line in s.transcript[n_lines:]:
            if line.who == "robot":
                out.append(f"robot: {line.text}")
            elif line.who == "event":
                out.append(f"  (event: {line.text})")
        out += [f"  [{action}]" for _, action in s.dialog.actions[n_actions:]]
        cmd = s.last_command
        if not cmd.is_stop:
            out.append(f"  (driving v={cmd.v:.2f} m/s w={cmd.w:.2f} rad/s: {cmd.reason})")
        return out

    def handle(self, line: str) -> list[str]:
        line = line.strip()
        if not line:
            return []
        if not line.startswith(":"):
            self.session.hear(line)
            return self._run(self.step_seconds)
        try:
            words = shlex.split(line[1:])
        except ValueError as exc:
            return [f"console: {exc}"]
        if not words:
            return [HELP]
        cmd, args = words[0], words[1:]
        try:
            return self._command(cmd, args)
        except (ValueError, IndexError) as exc:
            return [f"console: :{cmd}: {exc}"]

    def _command(self, cmd: str, args: list[str]) -> list[str]:
        s = self.session
        d = s.dialog
        if cmd in ("help", "h", "?"):
            return [HELP]
        if cmd in ("quit", "q", "exit"):
            self.done = True
            return []
        if cmd == "where":
            pose = d.pose
            where = f"x={pose.x:.2f} y={pose.y:.2f} theta={pose.theta:.2f}" if pose else "unknown"
            guide = d.guide
            g = (
                f"guide at x={guide.x:.2f} y={guide.y:.2f} (robot frame)"
                if guide
                else "guide not seen"
            )
            return [f"t={s.now:.2f}s mode={d.mode} state={d.state} pose: {where}; {g}"]
        if cmd == "tags":
            if not d.tags:
                return ["no tags yet"]
            return [
                f"{t.kind:6} {t.label:20} {t.perspective:5} {t.position:11} "
                + (f"({t.pose.x:.2f}, {t.pose.y:.2f})" if t.pose else "(no pose)")
                for t in d.tags
            ]
        if cmd == "map":
            grid = s.hook.tourguide_slam_grid(floor=None)
            return render_map(grid, d.pose, d.tags)
        if cmd == "wait":
            return self._run(float(args[0]))
        if cmd == "pose":
            if not hasattr(s.body, "set_pose"):
                return ["console: :pose works with the text body only"]
            x, y, theta = (float(a) for a in args[:3])
            s.body.set_pose(Pose2D(x, y, theta))
            return self._run(0.05)
        if cmd == "guide":
            if self.text_guide is None:
                return [
                    "console: :guide works with the text body only (use :walk with the sim body)"
                ]
            if args and args[0] == "none":
                self.text_guide.set_guide(None)
            else:
                self.text_guide.set_guide((float(args[0]), float(args[1])))
            return self._run(0.05)
        if cmd == "walk":
            if self.walk is None:
                return ["console: :walk needs the simulated body (tourguide console --body sim)"]
            return [self.walk(" ".join(args))] + self._run(self.step_seconds)
        return [f"console: unknown command :{cmd} (try :help)"]
