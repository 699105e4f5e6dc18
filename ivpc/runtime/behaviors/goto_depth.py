"""BHV_GoToDepth: work through a list of (depth, hold seconds) targets.

Facts from shared/notes/seed-behaviors.md §10.9 (manual §8.9, L5191-5237) and
upstream-runtime.md §4.13. A target is achieved when |NAV_DEPTH - target| <= `capture_delta`, or
when it lies between the previous iteration's depth and this one's (passed through it). Its hold
time starts then; when it has passed, the next target follows. After the last target (and
`repeat` extra passes) the behavior completes; a perpetual instance starts over from the first
target with the capture counter back at 0. With `capture_flag = NAME` the counter of achieved
targets is posted as GTD_NAME. Function: a depth ZAIC_PEAK at the target (peakwidth 0,
basewidth 5 by default).
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.ir import values
from ivpc.ir.values import DepthLevel
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    number_setter,
    parsed_setter,
    peak,
    single,
    text_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class GoToDepth(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_GoToDepth"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("depth",)

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.levels: tuple[DepthLevel, ...] = ()
        self.capture_delta = 1.0
        self.capture_var = ""
        self.repeat = 0
        self.basewidth = 5.0
        self.peakwidth = 0.0
        self.index = 0
        self.passes = 0
        self.captures = 0
        self.achieved_at: float | None = None
        self.previous_depth: float | None = None
        self.accept("depth", parsed_setter("depth", values.parse_depth_levels, self._set_levels))
        self.accept("capture_delta", number_setter("capture_delta", self._set_delta), "arrival_delta")
        self.accept("capture_flag", text_setter("capture_flag", self._set_capture_var), "arrival_flag")
        self.accept("repeat", number_setter("repeat", self._set_repeat))

    def _set_levels(self, levels: tuple[DepthLevel, ...]) -> None:
        self.levels = levels
        self.restart()

    def _set_delta(self, delta: float) -> None:
        self.capture_delta = delta

    def _set_capture_var(self, name: str) -> None:
        self.capture_var = name  # today's helm posts the counter to `GTD_` + the whole value

    def _set_repeat(self, count: float) -> None:
        self.repeat = int(count)

    def restart(self) -> None:
        self.index = 0
        self.passes = 0
        self.captures = 0
        self.achieved_at = None

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_DEPTH",)

    def _achieved(self, depth: float, target: float) -> bool:
        if abs(depth - target) <= self.capture_delta:
            return True
        before = self.previous_depth
        return before is not None and min(before, depth) <= target <= max(before, depth)

    def on_run_state(self) -> IvPFunction | None:
        if not self.levels:
            return None
        pose = self.ownship()
        if "NAV_DEPTH" in pose.missing:
            self.warn("No NAV_DEPTH info in info_buffer")
            return None
        now = self.now()
        level = self.levels[self.index]
        if self.achieved_at is None and self._achieved(pose.depth, level.depth):
            self.achieved_at = now
            self.captures += 1
            if self.capture_var:
                self.post("GTD_" + self.capture_var, float(self.captures))
        self.previous_depth = pose.depth
        if self.achieved_at is not None and now - self.achieved_at >= level.hold_seconds:
            self.achieved_at = None
            self.index += 1
            if self.index >= len(self.levels):
                self.index = 0
                self.passes += 1
                if self.passes > self.repeat:
                    self.set_complete()
                    self.restart()  # a perpetual instance starts over
                    return None
            level = self.levels[self.index]
        return single(self, peak(self.domain, "depth", level.depth, self.peakwidth, self.basewidth))
