"""BHV_Waypoint: visit a list of points in order, optionally following the track-line.

Facts from shared/notes/seed-behaviors.md §10.1 (manual §8.1, L4156-4425) and
upstream-runtime.md §4.1. The objective function is today's: a course ZAIC_PEAK summing a
preference for the bearing to the steering point (peakwidth 0, basewidth 180) and a small one
for the current heading (peakwidth 30, basewidth 180, utility 0..20), coupled 50/50 with a speed
ZAIC_PEAK (summit = speed, peakwidth speed/2, basewidth 1.6, summitdelta 20).
"""

from __future__ import annotations

import math
from typing import ClassVar

from ivpc import geometry
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bearing,
    bool_setter,
    coupled,
    enum_setter,
    flag_setter,
    fmt,
    number_setter,
    peak,
    perpendicular_foot,
    point_spec,
    text_setter,
    typed_setter,
    var_setter,
)
from ivpc.runtime.behaviors._waypoints import Arrival, Point, WaypointEngine
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import PeakComponent, zaic_spd


class Waypoint(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_Waypoint"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        # Today's WaypointEngine radii (the manual's tables say 0, which would never arrive).
        self.engine = WaypointEngine(capture_radius=3.0, slip_radius=15.0)
        self.reverse = False
        self.speed = 0.0
        self.lead = -1.0
        self.lead_damper = -1.0
        self.lead_to_start = False
        self.post_suffix = ""
        self.start_position: Point | None = None
        self.configured_points: list[Point] = []
        self._seglist_key: tuple[tuple[Point, ...], str] | None = None
        self._seglist = ""
        self._target_key: tuple[Point, str] | None = None
        self._target_text = ""
        self.points_init = ""  # `empty` or `start` (points = start: the position where it first runs)
        self.accept("points", typed_setter(self._set_point_list), "polygon")
        self.accept("point", typed_setter(self._set_point_list))
        self.accept("order", enum_setter("order", ("normal", "reverse", "reversed", "toggle"), self._set_order))
        self.accept("repeat", typed_setter(self._set_repeat))
        self.accept("speed", number_setter("speed", self._set_speed))
        self.accept("capture_radius", number_setter("capture_radius", self._set_capture), "radius")
        self.accept("slip_radius", number_setter("slip_radius", self._set_slip), "nm_radius")
        self.accept("lead", number_setter("lead", self._set_lead))
        self.accept("lead_damper", number_setter("lead_damper", self._set_lead_damper))
        self.accept("lead_to_start", bool_setter("lead_to_start", self._set_lead_to_start, lambda: self.lead_to_start))
        self.accept("cycleflag", flag_setter("cycleflag"))
        self.accept("wptflag", flag_setter("wptflag"))
        self.accept("post_suffix", text_setter("post_suffix", self._set_suffix))
        self.accept("visual_hints", text_setter("visual_hints", lambda _hints: None))
        # Today's helm (upstream-runtime.md §4.1).
        self.course_pct = 50.0
        self.speed_alt = -1.0
        self.use_alt_speed = False
        self.ipf_type = "zaic"
        self.reset_on_idle = False
        self.status_var, self.index_var, self.cycle_var = "WPT_STAT", "WPT_INDEX", "CYCLE_INDEX"
        self.accept("capture_line", enum_setter("capture_line", ("true", "false", "absolute"), self._set_line))
        self.accept("crs_spd_zaic_ratio", number_setter("crs_spd_zaic_ratio", self._set_ratio), "patience")
        self.accept("speed_alt", number_setter("speed_alt", self._set_speed_alt))
        self.accept("use_alt_speed", bool_setter("use_alt_speed", self._set_use_alt))
        self.accept("ipf_type", enum_setter("ipf_type", ("zaic", "zaic_spd", "roc", "rate_of_closure"),
                                            self._set_ipf_type), "ipf-type")
        self.accept("reset_on_idle", bool_setter("reset_on_idle", self._set_reset_on_idle, lambda: self.reset_on_idle))
        self.accept("wpt_status_var", var_setter("wpt_status_var", self._set_status_var), "wpt_status")
        self.accept("wpt_index_var", var_setter("wpt_index_var", self._set_index_var), "wpt_index")
        self.accept("cycle_index_var", var_setter("cycle_index_var", self._set_cycle_var))
        self.accept("currix", number_setter("currix", self._set_currix))
        self.accept_unmodelled("lead_condition", "end_spd", "efficiency_measure", "xpoints", "newpt",
                               "wptflag_on_start", "eager_prev_index_flag", "draw_path_loop", "greedy_tour",
                               "shortest_tour", "wpt_dist_to_next", "wpt_dist_to_prev")

    # --- setters -------------------------------------------------------------------------------

    def set_points(self, points: list[Point]) -> None:
        self.configured_points = list(points)
        self.engine.set_points(list(reversed(points)) if self.reverse else list(points))

    def _set_point_list(self, value: object) -> str | None:
        """`points`/`polygon` (a seglist, or a polygon's vertices) and `point`; the keywords
        `empty` and `start` keep the points and say what an empty list means."""
        if value in ("empty", "start"):
            self.points_init = str(value)
        elif isinstance(value, geometry.XYSegList | geometry.XYPolygon):
            self.set_points(list(value.vertices))
        elif isinstance(value, geometry.XYPoint):
            self.set_points([(value.x, value.y)])
        else:
            return f"`points`: {value!r} is not a list of points"
        return None

    def _set_order(self, order: str) -> None:
        self.reverse = order in ("reverse", "reversed")
        self.engine.toggle = order == "toggle"
        self.set_points(self.configured_points)

    def _set_repeat(self, repeats: object) -> str | None:
        """A whole number >= 0, or `forever` (-1 here)."""
        if repeats == "forever":
            self.engine.repeats = -1
        elif isinstance(repeats, int | float) and not isinstance(repeats, bool):
            self.engine.repeats = int(repeats)
        else:
            return f"`repeat`: {repeats!r} is not a number"
        return None

    def _set_speed(self, speed: float) -> None:
        self.speed = speed

    def _set_capture(self, radius: float) -> None:
        self.engine.capture_radius = radius

    def _set_slip(self, radius: float) -> None:
        self.engine.slip_radius = radius

    def _set_lead(self, lead: float) -> None:
        self.lead = lead if lead > 0 else -1.0  # today's helm: a lead <= 0 turns it off

    def _set_lead_damper(self, damper: float) -> None:
        self.lead_damper = damper

    def _set_lead_to_start(self, flag: bool) -> None:
        self.lead_to_start = flag

    def _set_suffix(self, suffix: str) -> None:
        self.post_suffix = suffix.removeprefix("_")  # the helm puts the `_` in front itself

    def _set_line(self, mode: str) -> None:
        self.engine.capture_line = mode != "false"
        if mode == "absolute":
            self.engine.capture_radius = self.engine.slip_radius = 0.0

    def _set_ratio(self, pct: float) -> None:
        self.course_pct = pct

    def _set_speed_alt(self, speed: float) -> None:
        self.speed_alt = speed

    def _set_use_alt(self, flag: bool) -> None:
        self.use_alt_speed = flag

    def _set_ipf_type(self, kind: str) -> None:
        self.ipf_type = kind

    def _set_reset_on_idle(self, flag: bool) -> None:
        self.reset_on_idle = flag

    def _set_status_var(self, name: str) -> None:
        self.status_var = "" if name.lower() == "silent" else name

    def _set_index_var(self, name: str) -> None:
        self.index_var = "" if name.lower() == "silent" else name

    def _set_cycle_var(self, name: str) -> None:
        self.cycle_var = "" if name.lower() == "silent" else name

    def _set_currix(self, value: float) -> None:
        index = int(value)
        if 0 <= index < len(self.engine.points):
            self.engine.index = index
            self.engine.closest = -1.0

    # --- hooks ---------------------------------------------------------------------------------

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED")

    def on_idle_to_run_state(self) -> None:
        pose = self.ownship()
        if pose.has_position and self.start_position is None:
            self.start_position = (pose.x, pose.y)

    def on_run_to_idle_state(self) -> None:
        self.post("VIEW_POINT", point_spec(0, 0, f"{self.name}_wpt", active=False))
        if self.reset_on_idle:
            self.engine.reset()

    def on_run_state(self) -> IvPFunction | None:
        if not self.engine.points and self.points_init == "start":
            start = self.ownship()
            if start.has_position:
                self.set_points([(start.x, start.y)])
        if not self.engine.points:
            return None
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer")
            return None
        if self.start_position is None:
            self.start_position = (pose.x, pose.y)
        arrival = self.engine.step(pose.x, pose.y, self.leg_start())
        if arrival is not Arrival.NONE:
            self.post_flags("wptflag")
        if arrival in (Arrival.CYCLED, Arrival.COMPLETED):
            self.post_flags("cycleflag", repeatable=True)  # today's BHV_Waypoint: "Cycle flags repeatble"
            if self.cycle_var:
                self.post(self.suffixed(self.cycle_var, self.post_suffix), float(self.engine.cycles))
        if arrival is Arrival.COMPLETED:
            self._post_status(pose.x, pose.y)
            self.set_complete()
            # A perpetual waypoint behavior starts over: cycle counter and index back to 0.
            self.engine.reset()
            return None
        target = self.engine.current
        assert target is not None
        track = self.track_point(pose.x, pose.y)
        self._post_status(pose.x, pose.y)
        self.post("VIEW_POINT", self._target_spec(target))
        if track != target:
            self.post("VIEW_POINT", point_spec(track[0], track[1], f"{self.name}_trk"), key="track")
        return self.build(pose.x, pose.y, pose.heading, track)

    # --- pieces --------------------------------------------------------------------------------

    def anchor(self) -> Point | None:
        """The start of the current track-line: the previous waypoint, the last one after a
        completed pass, or (with lead_to_start) where the behavior first ran."""
        engine = self.engine
        if engine.index > 0:
            return engine.points[engine.index - 1]
        if engine.cycles >= 1:
            return engine.points[-1]
        if self.lead_to_start:
            return self.start_position
        return None

    def leg_start(self) -> Point | None:
        """Where the current leg starts: the previous waypoint, the last one after a pass, or
        where the behavior first ran."""
        engine = self.engine
        if engine.index > 0:
            return engine.points[engine.index - 1]
        return engine.points[-1] if engine.cycles >= 1 else self.start_position

    def track_point(self, x: float, y: float) -> Point:
        target = self.engine.current
        assert target is not None
        anchor = self.anchor()
        if self.lead < 0 or anchor is None or anchor == target:
            return target
        foot = perpendicular_foot(x, y, anchor, target)
        off_track = math.hypot(foot[0] - x, foot[1] - y)
        factor = 1.0
        if self.lead_damper > 0 and off_track < self.lead_damper:
            factor = 1.0 + 2.0 * (1.0 - off_track / self.lead_damper)
        along = min(math.hypot(target[0] - foot[0], target[1] - foot[1]), self.lead * factor)
        leg = math.hypot(target[0] - anchor[0], target[1] - anchor[1])
        return (foot[0] + along * (target[0] - anchor[0]) / leg, foot[1] + along * (target[1] - anchor[1]) / leg)

    def cruise_speed(self) -> float:
        wanted = self.speed_alt if self.use_alt_speed and self.speed_alt >= 0 else self.speed
        top = self.domain.vars[self.domain.index("speed")].high if self.domain.has("speed") else wanted
        return min(wanted, top)

    def build(self, x: float, y: float, heading: float, track: Point) -> IvPFunction | None:
        course = peak(self.domain, "course", bearing(x, y, track[0], track[1]), 0.0, 180.0, 50.0, wrap=True,
                      extra=(PeakComponent(heading, 30.0, 180.0, 5.0, 0.0, 20.0),), combine="sum")
        cruise = self.cruise_speed()
        if self.ipf_type == "zaic_spd":
            speed = zaic_spd(self.domain, "speed", cruise, 0.1, cruise + 0.4, 70.0, 20.0)
        else:
            speed = peak(self.domain, "speed", cruise, cruise / 2.0, 1.6, 20.0)
        return coupled(self, course, speed, self.course_pct, 100.0 - self.course_pct)

    def _post_status(self, x: float, y: float) -> None:
        engine = self.engine
        distance = max(engine.range_to_current(x, y), 0.0)
        eta = distance / self.speed if self.speed > 0 else -1.0
        vname = self.get_string("VNAME")
        prefix = f"vname={vname}," if vname else ""
        if self.status_var:
            self.post(self.suffixed(self.status_var, self.post_suffix),
                      f"{prefix}behavior-name={self.name},index={engine.index},hits={engine.capture_hits}/"
                      f"{engine.hits},cycles={engine.cycles},dist={fmt(distance, 0)},eta={fmt(eta, 0)}")
        if self.index_var:
            self.post(self.suffixed(self.index_var, self.post_suffix), float(engine.index))
        self.post("VIEW_SEGLIST", self._seglist_spec())

    def _target_spec(self, target: Point) -> str:
        """VIEW_POINT of the current waypoint, kept while the waypoint stays the same."""
        key = (target, self.name)
        if key != self._target_key:
            self._target_key, self._target_text = key, point_spec(target[0], target[1], f"{self.name}_wpt")
        return self._target_text

    def _seglist_spec(self) -> str:
        """VIEW_SEGLIST of the points: posted every iteration, changed only when the points (or
        their order) do, so the formatted text is kept until then."""
        key = (tuple(self.engine.points), self.name)
        if key != self._seglist_key:
            seglist = ":".join(f"{fmt(px)},{fmt(py)}" for px, py in key[0])
            self._seglist_key, self._seglist = key, f"{seglist}:label,{self.name}"
        return self._seglist
