"""BHV_BearingLine: no objective function; a line from the vehicle toward a point (Echo mission).

Facts from shared/notes/seed-behaviors.md §10.13 (manual §7.7.3 L3984-3993, Echo L6934-7167):
it posts a VIEW_SEGLIST from ownship toward `bearing_point`, `line_pct` percent of the distance
long, and with `show_pt = true` a VIEW_POINT at the point. The manual gives no defaults; here
line_pct is 100 and show_pt false. When it goes idle it erases both.
"""

from __future__ import annotations

import math
from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    fmt,
    number_setter,
    point_setter,
    point_spec,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class BearingLine(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_BearingLine"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ()

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.point: tuple[float, float] | None = None
        self.line_pct = 100.0
        self.show_pt = False
        self.accept("bearing_point", point_setter("bearing_point", self._set_point))
        self.accept("line_pct", number_setter("line_pct", self._set_pct))
        self.accept("show_pt", bool_setter("show_pt", self._set_show))

    def _set_point(self, point: tuple[float, float]) -> None:
        self.point = point

    def _set_pct(self, pct: float) -> None:
        self.line_pct = pct

    def _set_show(self, flag: bool) -> None:
        self.show_pt = flag

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y")

    def line_end(self, x: float, y: float) -> tuple[float, float]:
        assert self.point is not None
        share = self.line_pct / 100.0
        return x + share * (self.point[0] - x), y + share * (self.point[1] - y)

    def on_run_state(self) -> IvPFunction | None:
        pose = self.ownship()
        if self.point is None or not pose.has_position:
            return None
        end = self.line_end(pose.x, pose.y)
        length = math.hypot(end[0] - pose.x, end[1] - pose.y)
        self.post("VIEW_SEGLIST", f"{fmt(pose.x)},{fmt(pose.y)}:{fmt(end[0])},{fmt(end[1])}:label,{self.name}"
                                  f":msg,{fmt(length, 1)}")
        if self.show_pt:
            self.post("VIEW_POINT", point_spec(self.point[0], self.point[1], f"{self.name}_pt"))
        return None

    def on_run_to_idle_state(self) -> None:
        self.post("VIEW_SEGLIST", f"0,0:0,0:label,{self.name}:active,false")
        if self.show_pt and self.point is not None:
            self.post("VIEW_POINT", point_spec(self.point[0], self.point[1], f"{self.name}_pt", active=False))
