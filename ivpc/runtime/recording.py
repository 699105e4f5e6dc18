"""What a run keeps of itself in bounded memory, however long it runs (issue 18).

A run no longer has to keep every message and every simulator step: the alog and the trajectory
CSV are streamed to disk as the run goes (`ivpc.runtime.outputs.OutputStream`, a `RunSink`), and
the summary and the plot are made from state whose size does not grow with mission time:

* `TrackSampler`: the rows of a track for the plot, at most `TRACK_POINTS` (+ the mode changes):
  every row while the run is short, then every 2nd, 4th, ... row (the stride doubles each time the
  sample is full), always keeping the rows where the mode changes and the one before each;
* `ClosestApproaches`: the closest approach of every pair of tracks, computed online with exactly
  the comparison the whole-track version made (each row of one track against the latest row at or
  before it of the other);
* the events (modes, all-stops, behavior state changes, waypoints, BHV_ERROR posts), counts and
  the last row, in `ivpc.runtime.runner.CommunityRecord`.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Protocol

from ivpc.runtime.moosdb import Message

TRAJECTORY_COLUMNS = ("t", "x", "y", "heading", "speed", "depth", "desired_heading", "desired_speed",
                      "desired_depth", "mode")
# One simulator step: t, x, y, heading, speed, depth, desired heading/speed/depth, mode.
TrajectoryRow = tuple[float, float, float, float, float, float, float, float, float, str]

# Rows of a track kept for the plot: a 600 s run at 10 Hz (6,000 rows) is drawn from every row.
TRACK_POINTS = 8192
# Rows of one track whose times differ by at most this are taken as simultaneous.
SAME_TIME = 1e-9


class RunSink(Protocol):
    """Sees a run as it goes: every message each community records and every trajectory row, in
    the order they happen; `boundary(now)` after each lock step (every message and row at or
    before `now` has been seen, none later can come before it)."""

    def message(self, community: int, message: Message) -> None: ...

    def row(self, community: int, row: TrajectoryRow) -> None: ...

    def boundary(self, now: float) -> None: ...


class TrackSampler:
    """A bounded sample of one track's rows, in time order (see the module docstring)."""

    __slots__ = ("capacity", "_count", "_last_mode", "_pinned", "_previous", "_rows", "_stride")

    def __init__(self, capacity: int = TRACK_POINTS) -> None:
        self.capacity = max(2, capacity)
        # (row index, pinned, row): pinned rows (mode changes) survive every thinning.
        self._rows: list[tuple[int, bool, TrajectoryRow]] = []
        self._stride = 1
        self._count = 0
        self._pinned = 0
        self._last_mode: str | None = None
        self._previous: TrajectoryRow | None = None

    def add(self, row: TrajectoryRow) -> None:
        index = self._count
        self._count += 1
        rows = self._rows
        changed = row[9] != self._last_mode
        self._last_mode = row[9]
        if changed:
            if self._previous is not None and rows and rows[-1][0] != index - 1:
                rows.append((index - 1, True, self._previous))  # where the stretch before ended
                self._pinned += 1
            self._pinned += 1
        self._previous = row
        if changed or index % self._stride == 0:
            rows.append((index, changed, row))
            if len(rows) > self.capacity + self._pinned:
                self._thin()

    def _thin(self) -> None:
        self._stride *= 2
        stride = self._stride
        self._rows = [item for item in self._rows if item[1] or item[0] % stride == 0]

    @property
    def count(self) -> int:
        """Rows seen."""
        return self._count

    def rows(self) -> list[TrajectoryRow]:
        """The sample, with the last row seen always at its end."""
        kept = [row for _, _, row in self._rows]
        if self._previous is not None and (not self._rows or self._rows[-1][0] != self._count - 1):
            kept.append(self._previous)
        return kept


class _Pair:
    """The closest approach of two tracks, fed row by row (rows of each in time order)."""

    __slots__ = ("best_distance", "best_time", "first", "second", "_current", "_pending_a", "_pending_b")

    def __init__(self, first: int, second: int) -> None:
        self.first = first
        self.second = second
        self._pending_a: deque[TrajectoryRow] = deque()
        self._pending_b: deque[TrajectoryRow] = deque()
        self._current: TrajectoryRow | None = None
        self.best_distance = math.inf
        self.best_time = math.nan

    def add(self, track: int, row: TrajectoryRow) -> None:
        (self._pending_a if track == self.first else self._pending_b).append(row)
        self.drain(final=False)

    def drain(self, *, final: bool) -> None:
        pending_a, pending_b = self._pending_a, self._pending_b
        while pending_a:
            row = pending_a[0]
            t = row[0]
            while pending_b and pending_b[0][0] <= t + SAME_TIME:
                self._current = pending_b.popleft()
            if not pending_b and not final:
                return  # a row of the second track at or before t may still come
            pending_a.popleft()
            other = self._current
            if other is None:
                continue
            d = math.hypot(row[1] - other[1], row[2] - other[2])
            if d < self.best_distance:
                self.best_distance, self.best_time = d, t


class ClosestApproaches:
    """Closest approaches of every pair of tracks `(i, j)`, i < j in the order given; `tracks`
    says which of the names have a track (all by default): the others get no row, and pairing
    with them would hold the other track's rows forever."""

    def __init__(self, names: Sequence[str], tracks: Sequence[bool] | None = None) -> None:
        self.names = list(names)
        has = list(tracks) if tracks is not None else [True] * len(names)
        self._pairs = [_Pair(i, j) for i in range(len(names)) for j in range(i + 1, len(names)) if has[i] and has[j]]
        self._of: list[list[_Pair]] = [[p for p in self._pairs if i in (p.first, p.second)] for i in range(len(names))]

    def add(self, track: int, row: TrajectoryRow) -> None:
        for pair in self._of[track]:
            pair.add(track, row)

    def held(self) -> int:
        """Rows held back until the other track of their pair catches up (a few per pair)."""
        return sum(len(p._pending_a) + len(p._pending_b) for p in self._pairs)

    def result(self) -> list[tuple[str, str, float, float]]:
        """(a, b, distance, time) of each pair with an approach (both tracks have a row)."""
        found: list[tuple[str, str, float, float]] = []
        for pair in self._pairs:
            pair.drain(final=True)
            if math.isfinite(pair.best_distance):
                found.append((self.names[pair.first], self.names[pair.second], pair.best_distance, pair.best_time))
        return found
