"""BHV_OpRegion: a safety monitor (region, run time, depth, altitude); never an objective function.

Facts from shared/notes/seed-behaviors.md §10.2 (manual §8.2, L4426-4574) and
upstream-runtime.md §4.5. A breach posts BHV_ERROR, on which the helm posts all-stop and
disengages; with `soft_poly_breach = true` a region breach posts MOOS_MANUAL_OVERRIDE=true and a
warning instead. The `breached_<what>_flag` flags are posted on a breach.

- region: the check is armed once the vehicle has been inside for `trigger_entry_time` seconds
  (0 = armed at once, even outside); once armed, it is breached when the vehicle has been
  outside continuously for `trigger_exit_time` seconds (0 = the first reading outside);
- time: seconds since the helm started > `max_time`; depth: NAV_DEPTH > `max_depth`; altitude:
  NAV_ALTITUDE < `min_altitude` (each check off when its limit is 0).

Defaults of the trigger times are today's (entry 1.0 s, exit 0.5 s); the manual's tables say 0.
Published: OPREG_TRAJECTORY_PERIM_DIST/ETA (along the current heading, at the current speed),
OPREG_ABSOLUTE_PERIM_DIST/ETA (nearest edge, at the current speed: Table 10's reading),
OPREG_TIME_REMAINING and VIEW_POLYGON.
"""

from __future__ import annotations

import math
from typing import ClassVar

from ivpc import geometry
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    flag_setter,
    fmt,
    number_setter,
    parsed_setter,
    polygon_spec,
    text_setter,
    var_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

Point = tuple[float, float]


def parse_region(text: str) -> ParseResult[geometry.XYPolygon]:
    polygon = geometry.parse_polygon(text)
    if isinstance(polygon, Invalid):
        return polygon
    return Parsed(polygon.value)


def ray_exit_distance(polygon: geometry.XYPolygon, x: float, y: float, heading: float) -> float | None:
    """Distance along compass `heading` from (x, y) to the first edge crossing ahead, or None."""
    dx, dy = math.sin(math.radians(heading)), math.cos(math.radians(heading))
    best: float | None = None
    vertices = polygon.vertices
    for i, a in enumerate(vertices):
        b = vertices[(i + 1) % len(vertices)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        denominator = dx * ey - dy * ex
        if abs(denominator) < 1e-12:
            continue
        wx, wy = a[0] - x, a[1] - y
        along_ray = (wx * ey - wy * ex) / denominator
        along_edge = (wx * dy - wy * dx) / denominator
        if along_ray >= 0 and -1e-12 <= along_edge <= 1 + 1e-12 and (best is None or along_ray < best):
            best = along_ray
    return best


class OpRegion(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_OpRegion"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ()

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.region: geometry.XYPolygon | None = None
        self.max_time = 0.0
        self.max_depth = 0.0
        self.min_altitude = 0.0
        self.entry_time = 1.0
        self.exit_time = 0.5
        self.soft_poly_breach = False
        self.reset_var = ""
        self.start_time: float | None = None
        self.inside_since: float | None = None
        self.outside_since: float | None = None
        self.armed = False
        self.accept("polygon", parsed_setter("polygon", parse_region, self._set_region))
        self.accept("max_time", number_setter("max_time", self._set_max_time))
        self.accept("max_depth", number_setter("max_depth", self._set_max_depth))
        self.accept("min_altitude", number_setter("min_altitude", self._set_min_altitude))
        self.accept("trigger_entry_time", number_setter("trigger_entry_time", self._set_entry))
        self.accept("trigger_exit_time", number_setter("trigger_exit_time", self._set_exit))
        self.accept("soft_poly_breach", bool_setter("soft_poly_breach", self._set_soft))
        self.accept("reset_var", var_setter("reset_var", self._set_reset_var))
        self.accept("visual_hints", text_setter("visual_hints", lambda _hints: None))
        self.accept_unmodelled("time_remaining_var", "opregion_poly_var")
        for what in ("poly", "time", "depth", "altitude"):
            name = f"breached_{what}_flag"
            self.accept(name, flag_setter(name))

    def _set_region(self, polygon: geometry.XYPolygon) -> None:
        self.region = polygon
        self.armed = False
        self.inside_since = self.outside_since = None

    def _set_max_time(self, seconds: float) -> None:
        self.max_time = seconds

    def _set_max_depth(self, depth: float) -> None:
        self.max_depth = depth

    def _set_min_altitude(self, altitude: float) -> None:
        self.min_altitude = altitude

    def _set_entry(self, seconds: float) -> None:
        self.entry_time = seconds

    def _set_exit(self, seconds: float) -> None:
        self.exit_time = seconds

    def _set_soft(self, flag: bool) -> None:
        self.soft_poly_breach = flag

    def _set_reset_var(self, name: str) -> None:
        self.reset_var = name

    def info_vars(self) -> tuple[str, ...]:
        extra = (self.reset_var,) if self.reset_var else ()
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", "NAV_DEPTH", "NAV_ALTITUDE", *extra)

    def on_helm_start(self) -> None:
        self.start_time = self.now()

    def on_run_state(self) -> IvPFunction | None:
        now = self.now()
        if self.start_time is None:
            self.start_time = now
        if self.reset_var and self.time_since(self.reset_var) == 0.0:
            self.start_time = now
            self.armed = False
            self.inside_since = self.outside_since = None
        pose = self.ownship()
        elapsed = now - self.start_time
        if self.max_time > 0:
            self.post("OPREG_TIME_REMAINING", round(max(self.max_time - elapsed, 0.0), 1))
            if elapsed > self.max_time:
                self._breach("time", f"Max Time ({fmt(self.max_time)}) exceeded")
        if self.max_depth > 0 and "NAV_DEPTH" not in pose.missing and pose.depth > self.max_depth:
            self._breach("depth", f"Max Depth ({fmt(self.max_depth)}) exceeded: {fmt(pose.depth)}")
        altitude = self.get_double("NAV_ALTITUDE")
        if self.min_altitude > 0 and altitude is not None and altitude < self.min_altitude:
            self._breach("altitude", f"Min Altitude ({fmt(self.min_altitude)}) exceeded: {fmt(altitude)}")
        if self.region is not None and pose.has_position:
            self._check_region(now, pose.x, pose.y, pose.heading, pose.speed)
        return None

    def _check_region(self, now: float, x: float, y: float, heading: float, speed: float) -> None:
        assert self.region is not None
        inside = self.region.contains(x, y)
        if not self.armed:
            if self.entry_time <= 0:
                self.armed = True
            elif inside:
                self.inside_since = now if self.inside_since is None else self.inside_since
                self.armed = now - self.inside_since >= self.entry_time
            else:
                self.inside_since = None
        if self.armed:
            if inside:
                self.outside_since = None
            else:
                self.outside_since = now if self.outside_since is None else self.outside_since
                if now - self.outside_since >= self.exit_time:
                    self._breach("poly", f"OpRegion Polygon containment failure: x={fmt(x)} y={fmt(y)}")
        self._post_distances(x, y, heading, speed)

    def _post_distances(self, x: float, y: float, heading: float, speed: float) -> None:
        assert self.region is not None
        absolute = self.region.dist_to_boundary(x, y)
        along = ray_exit_distance(self.region, x, y, heading)
        trajectory = -1.0 if along is None else along
        self.post("OPREG_ABSOLUTE_PERIM_DIST", round(absolute, 1))
        self.post("OPREG_ABSOLUTE_PERIM_ETA", round(absolute / speed, 1) if speed > 0 else -1.0)
        self.post("OPREG_TRAJECTORY_PERIM_DIST", round(trajectory, 1))
        self.post("OPREG_TRAJECTORY_PERIM_ETA", round(trajectory / speed, 1) if speed > 0 and along is not None else -1.0)
        label = self.region.label or self.name
        self.post("VIEW_POLYGON", polygon_spec(self.region.vertices, label))

    def _breach(self, what: str, message: str) -> None:
        self.post_flags(f"breached_{what}_flag")
        if what == "poly" and self.soft_poly_breach:
            self.post("MOOS_MANUAL_OVERRIDE", "true")
            self.warn(message)
        else:
            self.error(message)
