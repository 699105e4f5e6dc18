"""BHV_HSLine: no objective function; the helm's desired heading and speed drawn as a line.

Facts from today's source (read, not copied): every running iteration it reads DESIRED_HEADING,
DESIRED_SPEED, NAV_X and NAV_Y (a BHV_WARNING for each one missing, read as 0), keeps the largest
desired speed seen, and posts a VIEW_SEGLIST labelled `<vehicle>_<name>` from the vehicle along the
desired heading, `speed * (speed / largest speed) * time_on_leg` metres long. While idle or once
complete it posts the last line again, inactive.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, fmt, number_setter
from ivpc.runtime.behaviors._turns import Point, project_point
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class HSLine(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_HSLine"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ()

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.time_on_leg = 60.0
        self.max_speed_seen = -1.0
        self.line: tuple[Point, Point] | None = None
        self.accept("time_on_leg", number_setter("time_on_leg", self._set_time))

    def _set_time(self, seconds: float) -> None:
        self.time_on_leg = seconds

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "DESIRED_HEADING", "DESIRED_SPEED")

    def _read(self, var: str) -> float:
        value = self.get_double(var)
        if value is None:
            self.warn(f"No {var} info in the info_buffer")
            return 0.0
        return value

    def on_run_state(self) -> IvPFunction | None:
        heading, speed = self._read("DESIRED_HEADING"), self._read("DESIRED_SPEED")
        x, y = self._read("NAV_X"), self._read("NAV_Y")
        self.max_speed_seen = max(self.max_speed_seen, speed)
        share = speed / self.max_speed_seen if self.max_speed_seen > 0 else 1.0
        end = project_point(heading, speed * share * self.time_on_leg, x, y)
        self.line = ((x, y), end)
        self.post("VIEW_SEGLIST", self._spec(active=True))
        return None

    def _spec(self, *, active: bool) -> str:
        assert self.line is not None
        (x1, y1), (x2, y2) = self.line
        label = f"{self.vehicle_name()}_{self.name}"
        return f"pts={{{fmt(x1)},{fmt(y1)}:{fmt(x2)},{fmt(y2)}}},label={label},active={str(active).lower()}"

    def _erase(self) -> None:
        if self.line is not None:
            self.post("VIEW_SEGLIST", self._spec(active=False))

    def on_idle_state(self) -> None:
        self._erase()

    def on_complete_state(self) -> None:
        self._erase()
