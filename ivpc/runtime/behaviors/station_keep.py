"""BHV_StationKeep: hold station at a point, speed falling with range; optional passive mode.

Facts from shared/notes/seed-behaviors.md §10.11 (manual §8.11, L5291-5507) and
upstream-runtime.md §4.4:

- speed by range r to the station point: 0 inside `inner_radius`; `outer_speed * (r - inner) /
  (outer - inner)` between the radii; `transit_speed` at or beyond `outer_radius`; course toward
  the point. inner > outer is not an error: both radii take the inner value;
- `center_activate = true` uses the vehicle's position at every idle->running transition, and
  for `swing_time` seconds after it the point follows the vehicle (and the course summit is the
  current heading) so it does not overshoot and turn back;
- no point and no centre activation: running but no function, BHV_WARNING "STATION POINT NOT SET";
- passive (low-energy) mode when `hibernation_radius` > 0: SEEKING_STATION until inside the inner
  radius or progress stalls over a 10 s window (only after initial progress was seen), then
  HIBERNATING (speed 0, no course preference) until the range exceeds the hibernation radius.
"""

from __future__ import annotations

import math
from collections import deque
from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bearing,
    bool_setter,
    circle_spec,
    coupled,
    number_setter,
    peak,
    point_setter,
    single,
    text_setter,
    typed_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

PROGRESS_WINDOW = 10.0  # seconds of range history for the passive-mode progress tests (L5383-5456)
SEEKING = "SEEKING_STATION"
HIBERNATING = "HIBERNATING"


class StationKeep(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_StationKeep"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.station: tuple[float, float] | None = None
        self.configured_station: tuple[float, float] | None = None
        self.center_activate = False
        self.inner_radius = 4.0
        self.outer_radius = 15.0
        self.outer_speed = 1.2
        self.transit_speed = 2.5
        self.swing_time = 0.0
        self.swing_until = -1.0
        self.hibernation_radius = -1.0
        self.mode_var = "PSKEEP_MODE"
        self.mode = SEEKING
        self.history: deque[tuple[float, float]] = deque()
        self.initial_progress = False
        self.radii_checked = False
        self.accept("station_pt", point_setter("station_pt", self._set_station), "point")
        self.accept("center_activate", bool_setter("center_activate", self._set_center))
        self.accept("inner_radius", number_setter("inner_radius", self._set_inner))
        self.accept("outer_radius", number_setter("outer_radius", self._set_outer))
        self.accept("outer_speed", number_setter("outer_speed", self._set_outer_speed))
        self.accept("transit_speed", number_setter("transit_speed", self._set_transit), "extra_speed")
        self.accept("swing_time", number_setter("swing_time", self._set_swing))
        self.accept("hibernation_radius", typed_setter(self._set_hibernation))
        self.accept("visual_hints", text_setter("visual_hints", lambda _hints: None))

    # --- setters -------------------------------------------------------------------------------

    def _set_station(self, point: tuple[float, float]) -> None:
        self.configured_station = point
        self.station = point

    def _set_center(self, flag: bool) -> None:
        self.center_activate = flag
        if not flag:
            # Station on demand (L5458-5506): `CENTER_ACTIVATE=false` returns to the set point.
            self.station = self.configured_station

    def _set_inner(self, radius: float) -> None:
        self.inner_radius = radius
        self.radii_checked = False

    def _set_outer(self, radius: float) -> None:
        self.outer_radius = radius
        self.radii_checked = False

    def _set_outer_speed(self, speed: float) -> None:
        self.outer_speed = speed

    def _set_transit(self, speed: float) -> None:
        self.transit_speed = speed

    def _set_swing(self, seconds: float) -> None:
        self.swing_time = seconds

    def _set_hibernation(self, radius: object) -> str | None:
        """A radius > 0, or `off` / -1 (-1 here: no hibernation)."""
        if radius in ("off", "-1"):
            self.hibernation_radius = -1.0
        elif isinstance(radius, int | float) and not isinstance(radius, bool):
            self.hibernation_radius = float(radius)
        else:
            return f"`hibernation_radius`: {radius!r} is not a radius"
        return None

    def _set_mode_var(self, name: str) -> None:
        self.mode_var = name

    # --- hooks ---------------------------------------------------------------------------------

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED")

    def on_idle_to_run_state(self) -> None:
        if self.center_activate:
            pose = self.ownship()
            if pose.has_position:
                self.station = (pose.x, pose.y)
                self.swing_until = self.now() + self.swing_time
        self._enter_seeking()

    def on_run_to_idle_state(self) -> None:
        if self.station is not None:
            for radius_name in ("inner", "outer"):
                self.post("VIEW_POLYGON", f"0,0:1,1:2,0:label,{self.name}_{radius_name}:active,false",
                          key=radius_name)

    def desired_speed(self, distance: float) -> float:
        if distance <= self.inner_radius:
            return 0.0
        if distance < self.outer_radius:
            return self.outer_speed * (distance - self.inner_radius) / (self.outer_radius - self.inner_radius)
        return self.transit_speed

    def on_run_state(self) -> IvPFunction | None:
        if not self.radii_checked:
            if self.inner_radius > self.outer_radius:
                self.outer_radius = self.inner_radius
            self.radii_checked = True
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer")
            return None
        swinging = self.now() < self.swing_until
        if swinging:
            self.station = (pose.x, pose.y)
        if self.station is None:
            self.warn("STATION POINT NOT SET")
            return None
        sx, sy = self.station
        distance = math.hypot(pose.x - sx, pose.y - sy)
        self._post_circles(sx, sy)
        if self.hibernation_radius > 0:
            self._update_passive_mode(distance)
            self.post(self.mode_var, self.mode)
            if self.mode == HIBERNATING:
                return single(self, peak(self.domain, "speed", 0.0, 0.0, 0.4, 0.0, maxutil=25.0))
        summit = pose.heading if swinging else bearing(pose.x, pose.y, sx, sy)
        course = peak(self.domain, "course", summit, 0.0, 180.0, wrap=True)
        speed = peak(self.domain, "speed", self.desired_speed(distance), 0.0, 0.4, 0.0, maxutil=25.0)
        return coupled(self, course, speed)

    # --- passive mode --------------------------------------------------------------------------

    def _enter_seeking(self) -> None:
        self.mode = SEEKING
        self.history.clear()
        self.initial_progress = False

    def _range_window_ago(self, now: float) -> float | None:
        """The oldest range of the last PROGRESS_WINDOW seconds, once the window is full."""
        while len(self.history) > 1 and now - self.history[1][0] >= PROGRESS_WINDOW:
            self.history.popleft()
        if not self.history or now - self.history[0][0] < PROGRESS_WINDOW:
            return None
        return self.history[0][1]

    def _update_passive_mode(self, distance: float) -> None:
        now = self.now()
        if self.mode == HIBERNATING:
            if distance > self.hibernation_radius:
                self._enter_seeking()
            else:
                return
        self.history.append((now, distance))
        if distance <= self.inner_radius:
            self.mode = HIBERNATING
            return
        earlier = self._range_window_ago(now)
        if earlier is None:
            return
        if not self.initial_progress:
            self.initial_progress = distance < earlier
            return
        if distance >= earlier:
            self.mode = HIBERNATING

    def _post_circles(self, x: float, y: float) -> None:
        self.post("VIEW_POLYGON", circle_spec(x, y, self.inner_radius, f"{self.name}_inner"), key="inner")
        self.post("VIEW_POLYGON", circle_spec(x, y, self.outer_radius, f"{self.name}_outer"), key="outer")
