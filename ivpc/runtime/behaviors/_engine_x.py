"""The waypoint engine of today's LegRun (`WaypointEngineX`, lib_bhvutil; read, not copied).

It differs from the Waypoint behavior's engine (`_waypoints.py`) in ways that change where a
vehicle turns: after an advance the closest range seen starts at the range to the new point (so a
range that grows on the next step is a slip hit at once when it is inside the slip radius); the
capture line is crossed when the angle at the waypoint between the previous point and ownship is
90 degrees or more; the track point is used only when both `lead` and `lead_damper` are > 0; and
a completed list stays completed until `reset_for_new_traversal`.

`step(x, y)` returns the state: "empty", "transit", "advanced", "cycled" or "completed".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ivpc.runtime.behaviors._turns import (
    Point,
    angle_from_three_points,
    perp_segment_point,
    project_point,
    rel_ang,
    seglist_length,
)


@dataclass
class EngineX:
    capture_radius: float = 3.0
    slip_radius: float = 15.0
    capture_line: bool = False
    lead: float = 0.0
    lead_damper: float = 0.0
    max_repeats: int = 0  # -1 = forever
    points: list[Point] = field(default_factory=list)
    index: int = 0
    state: str = "transit"
    cpa: float = -1.0
    previous: Point | None = None
    repeats_done: int = 0
    capture_hits: int = 0
    slip_hits: int = 0
    line_hits: int = 0
    track: Point = (0.0, 0.0)

    # --- configuration ----------------------------------------------------------------------------

    def set_points(self, points: list[Point], *, retain: bool = False) -> None:
        """New points: transit state, no closest range, cycle count 0; the index back to 0 unless
        `retain` (then the previous point is the one before the kept index)."""
        self.state = "transit"
        self.cpa = -1.0
        self.repeats_done = 0
        self.points = list(points)
        if retain and self.points:
            self.previous = self.points[self.index - 1] if 0 < self.index <= len(self.points) else self.points[-1]
        else:
            self.index = 0

    def set_index(self, index: int) -> None:
        if 0 <= index < len(self.points):
            self.index = index
            self.cpa = -1.0

    def reset_state(self) -> None:
        """An empty engine in transit (resetState)."""
        self.points = []
        self.previous = None
        self.index = 0
        self.state = "transit"
        self.cpa = -1.0
        self.capture_hits = self.slip_hits = self.line_hits = 0
        self.repeats_done = 0

    def reset_for_new_traversal(self) -> None:
        self.index = 0
        self.state = "transit"
        self.cpa = -1.0
        self.previous = None
        self.repeats_done = 0

    # --- queries ----------------------------------------------------------------------------------

    @property
    def next_point(self) -> Point | None:
        return self.points[self.index] if 0 <= self.index < len(self.points) else None

    @property
    def completed(self) -> bool:
        return self.state == "completed"

    @property
    def advanced(self) -> bool:
        return self.state in ("completed", "cycled", "advanced")

    @property
    def hits(self) -> int:
        return self.capture_hits + self.slip_hits + self.line_hits

    def dist_to_next(self, x: float, y: float) -> float:
        target = self.next_point
        return -1.0 if target is None else math.hypot(x - target[0], y - target[1])

    def dist_to_previous(self, x: float, y: float) -> float:
        return -1.0 if self.previous is None else math.hypot(x - self.previous[0], y - self.previous[1])

    def pct_to_next(self, x: float, y: float) -> float:
        """The share of the way from the point before the next one to the next one (pctToNextWpt):
        the range to the previous point over the sum of the ranges to both."""
        if not self.points:
            return -1.0
        current = self.points[min(self.index, len(self.points) - 1)]
        before = self.points[self.index - 1] if self.index > 0 else self.points[-1]
        to_next = math.hypot(x - current[0], y - current[1])
        to_prev = math.hypot(x - before[0], y - before[1])
        total = to_next + to_prev
        return -1.0 if total <= 0 else to_prev / total

    def pct_to_end(self, x: float, y: float) -> float:
        """The share of the list's length already covered (pctToEnd)."""
        length = seglist_length(self.points)
        if length <= 0:
            return 0.0
        to_end = max(self.dist_to_next(x, y), 0.0) + seglist_length(self.points[self.index:])
        return max(length - to_end, 0.0) / length

    # --- one iteration ------------------------------------------------------------------------------

    def step(self, x: float, y: float) -> str:
        """Apply ownship at (x, y) (setNextWaypoint); the new state."""
        if self.previous is None:
            self.previous = (x, y)
        self.state = self._arrive(x, y)
        target = self.next_point
        self.track = target if target is not None else (0.0, 0.0)
        if self.state not in ("completed", "empty"):
            self._track_point(x, y)
        return self.state

    def _arrive(self, x: float, y: float) -> str:
        count = len(self.points)
        if count == 0:
            return "empty"
        if self.completed:
            return "completed"
        cx, cy = self.points[self.index]
        dist = math.hypot(x - cx, y - cy)
        if self.cpa == -1.0 or dist < self.cpa:
            self.cpa = dist
        advance = False
        if dist < self.capture_radius:
            advance = True
            self.capture_hits += 1
        elif self.slip_radius > self.capture_radius and dist > self.cpa and self.cpa <= self.slip_radius:
            advance = True
            self.slip_hits += 1
        if not advance and self.capture_line and self.previous is not None:
            if angle_from_three_points(cx, cy, *self.previous, x, y) >= 90:
                advance = True
                self.line_hits += 1
        if not advance:
            return "transit"
        self.index += 1
        self.previous = self.points[self.index - 1]
        if self.index >= count:
            self.index = 0
            self.cpa = -1.0
            self.repeats_done += 1
            if 0 <= self.max_repeats < self.repeats_done:
                self.previous = None
                return "completed"
            return "cycled"
        nx, ny = self.points[self.index]
        self.cpa = math.hypot(x - nx, y - ny)
        return "advanced"

    def _track_point(self, x: float, y: float) -> None:
        """The point `lead` (stretched by the damper) ahead of ownship's foot on the track-line."""
        if self.lead <= 0 or self.lead_damper <= 0 or self.previous is None:
            return
        cx, cy = self.points[self.index]
        px, py = self.previous
        nx, ny = perp_segment_point(px, py, cx, cy, x, y)
        factor = 1.0
        off_track = math.hypot(nx - x, ny - y)
        if off_track < self.lead_damper:
            factor += 2 * (1 - off_track / self.lead_damper)
        reach = self.lead * factor
        if math.hypot(nx - cx, ny - cy) <= reach:
            return
        self.track = project_point(rel_ang(px, py, cx, cy), reach, nx, ny)

