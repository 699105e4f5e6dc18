"""The waypoint engine shared by Waypoint and Loiter: arrival by capture or slip, cycles, repeats.

Facts from shared/notes/seed-behaviors.md §10.1 (manual L4273-4306, L4393-4425) and
upstream-runtime.md §4.1 (today's WaypointEngine):

- capture hit: the range to the current waypoint is below `capture_radius`;
- slip hit (non-monotonic arrival): `slip_radius > capture_radius`, the closest range seen so far
  for this waypoint is within `slip_radius`, and the range has started to grow again;
- at most one advance per call; after the last point the cycle count grows and the index returns
  to 0; the list is covered `repeat + 1` times before the engine reports completion (`forever`
  never completes).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

Point = tuple[float, float]


class Arrival(enum.Enum):
    NONE = "none"
    ADVANCED = "advanced"  # moved on to the next point within the list
    CYCLED = "cycled"  # finished a pass, another one follows
    COMPLETED = "completed"  # finished the last pass


@dataclass
class WaypointEngine:
    points: list[Point] = field(default_factory=list)
    capture_radius: float = 3.0
    slip_radius: float = 15.0
    repeats: int = 0  # extra passes; -1 = forever
    toggle: bool = False  # reverse the list after every pass (order = toggle)
    capture_line: bool = False  # also arrive on crossing the line through the point, square to the leg
    index: int = 0
    cycles: int = 0
    capture_hits: int = 0
    slip_hits: int = 0
    closest: float = -1.0  # the smallest range seen to the current point; -1 = none yet
    last_range: float = -1.0

    def set_points(self, points: list[Point]) -> None:
        """New points restart the list (index 0) and the cycle count."""
        self.points = list(points)
        self.reset()

    def reset(self) -> None:
        self.index = 0
        self.cycles = 0
        self.closest = -1.0
        self.last_range = -1.0

    @property
    def current(self) -> Point | None:
        return self.points[self.index] if self.points else None

    def range_to_current(self, x: float, y: float) -> float:
        target = self.current
        return -1.0 if target is None else math.hypot(x - target[0], y - target[1])

    def step(self, x: float, y: float, previous: Point | None = None) -> Arrival:
        """One iteration with ownship at (x, y): test the current waypoint for arrival.

        `previous` is the start of the current leg (for `capture_line`)."""
        if not self.points:
            return Arrival.NONE
        distance = self.range_to_current(x, y)
        self.last_range = distance
        closest_before = self.closest
        self.closest = distance if closest_before < 0 else min(closest_before, distance)
        if distance < self.capture_radius:
            self.capture_hits += 1
            return self._advance()
        slipping = (self.slip_radius > self.capture_radius and closest_before >= 0
                    and distance > closest_before and closest_before <= self.slip_radius)
        if slipping:
            self.slip_hits += 1
            return self._advance()
        if self.capture_line and previous is not None and self._crossed(x, y, previous):
            self.capture_hits += 1
            return self._advance()
        return Arrival.NONE

    def _crossed(self, x: float, y: float, previous: Point) -> bool:
        """The angle at the waypoint between the leg start and ownship is 90 degrees or more:
        ownship is past the line through the waypoint perpendicular to the leg."""
        target = self.current
        assert target is not None
        ax, ay = previous[0] - target[0], previous[1] - target[1]
        bx, by = x - target[0], y - target[1]
        if (ax == 0 and ay == 0) or (bx == 0 and by == 0):
            return False
        return ax * bx + ay * by <= 0.0

    def _advance(self) -> Arrival:
        self.closest = -1.0
        self.index += 1
        if self.index < len(self.points):
            return Arrival.ADVANCED
        self.index = 0
        self.cycles += 1
        if self.toggle:
            self.points.reverse()
        if self.repeats >= 0 and self.cycles > self.repeats:
            return Arrival.COMPLETED
        return Arrival.CYCLED

    @property
    def hits(self) -> int:
        return self.capture_hits + self.slip_hits
