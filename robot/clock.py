"""Clocks for the loop: virtual (simulation, tests; deterministic) and wall (a real chair)."""

from __future__ import annotations

import time
from dataclasses import dataclass

__all__ = ["Clock", "VirtualClock", "WallClock"]


class Clock:
    """A source of the current time (s). ``sleep_until`` waits (wall) or jumps (virtual)."""

    def now(self) -> float:
        raise NotImplementedError

    def sleep_until(self, t: float) -> None:
        raise NotImplementedError

    @property
    def is_virtual(self) -> bool:
        return False


@dataclass
class VirtualClock(Clock):
    """Time that moves only when told: ``advance(dt)`` or ``sleep_until(t)``. Starts at ``t``."""

    t: float = 0.0

    def now(self) -> float:
        return self.t

    def advance(self, dt: float) -> float:
        if dt < 0:
            raise ValueError(f"a virtual clock cannot go backwards (dt={dt})")
        self.t += dt
        return self.t

    def sleep_until(self, t: float) -> None:
        if t > self.t:
            self.t = t

    @property
    def is_virtual(self) -> bool:
        return True


class WallClock(Clock):
    """Monotonic wall time in seconds since the clock was made."""

    def __init__(self) -> None:
        self._t0 = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._t0

    def sleep_until(self, t: float) -> None:
        delay = t - self.now()
        if delay > 0:
            time.sleep(delay)
