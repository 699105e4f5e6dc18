"""BHV_MemoryTurnLimit: keep the heading near its recent average, so the vehicle does not turn
back across its own path (e.g. with towed gear).

Facts from shared/notes/seed-behaviors.md §10.10 (manual §8.10, L5238-5290) and
upstream-runtime.md §4.12. Every iteration the observed heading is remembered with its time;
entries older than `memory_time` are dropped. The circular mean atan2(sum sin, sum cos) is the
summit of a course ZAIC_PEAK (wrap, summitdelta 0.2, basewidth 0: utility 0 outside the peak)
whose peak width is `turn_range`, narrowed at low speed: x0.2 below 0.3 m/s, x speed/1.5 below
1.5 m/s. Without both `memory_time` and `turn_range` there is no function. Posts MEM_HDG_AVG.
"""

from __future__ import annotations

import math
from collections import deque
from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, angle360, number_setter, peak, single
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


def circular_mean(headings: list[float]) -> float:
    s = sum(math.sin(math.radians(h)) for h in headings)
    c = sum(math.cos(math.radians(h)) for h in headings)
    return angle360(math.degrees(math.atan2(s, c)))


class MemoryTurnLimit(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_MemoryTurnLimit"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course",)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.memory_time = -1.0
        self.turn_range = -1.0
        self.history: deque[tuple[float, float]] = deque()
        self.accept("memory_time", number_setter("memory_time", self._set_memory))
        self.accept("turn_range", number_setter("turn_range", self._set_range))

    def _set_memory(self, seconds: float) -> None:
        self.memory_time = seconds

    def _set_range(self, degrees: float) -> None:
        self.turn_range = degrees

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_HEADING", "NAV_SPEED")

    def remember(self, now: float, heading: float) -> float:
        """Add a heading, forget the ones older than memory_time, return the average."""
        self.history.append((now, angle360(heading)))
        while self.history and now - self.history[0][0] > self.memory_time:
            self.history.popleft()
        return circular_mean([h for _, h in self.history])

    def peak_width(self, speed: float) -> float:
        if speed < 0.3:
            return self.turn_range * 0.3 / 1.5
        if speed < 1.5:
            return self.turn_range * speed / 1.5
        return self.turn_range

    def on_run_state(self) -> IvPFunction | None:
        if self.memory_time <= 0 or self.turn_range < 0:
            return None
        pose = self.ownship()
        if "NAV_HEADING" in pose.missing:
            return None
        average = self.remember(self.now(), pose.heading)
        self.post("MEM_HDG_AVG", round(average, 1))
        built = peak(self.domain, "course", average, self.peak_width(pose.speed), 0.0, 0.2, wrap=True)
        return single(self, built)
