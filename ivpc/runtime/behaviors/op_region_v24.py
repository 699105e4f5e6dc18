"""BHV_OpRegionV24: halt and save regions, depth, altitude and time limits, and a recovery function.

Facts from today's source (`lib_behaviors-marine/BHV_OpRegionV24.cpp`; read, not copied):

* `save_dist` / `halt_dist` >= 0 make the save / halt polygon the core polygon grown by that much
  (0: the core itself; corners rounded every 15 degrees); otherwise they are `save_poly` /
  `halt_poly` as given (none by default);
* every running iteration checks, in order, `max_depth` (NAV_DEPTH), `min_altitude`
  (NAV_ALTITUDE), `max_time` (seconds since the helm started, or since a `reset`) and the halt
  polygon; each breach posts its `breached_*_flag`s and a BHV_ERROR ("OpRegion Depth failure",
  "OpRegion Altitude failure", "OpRegion timeout failure", "OpRegion HaltPoly Failure"): all-stop.
  A missing NAV_DEPTH / NAV_ALTITUDE with a limit set is an error too;
* the halt polygon counts once the vehicle has been inside it for `trigger_entry_time` (with
  `trigger_on_poly_entry`, the default; without it at once), and is breached after
  `trigger_exit_time` seconds outside;
* inside the save polygon nothing happens (it marks the entry); outside it after an entry, the
  `save_flag`s are posted once and the `savex_flag`s every iteration, and the behavior returns a
  course ZAIC_Vector toward the save polygon (the committed-turn rule of `_recover`) coupled with a
  speed ZAIC_PEAK at `recover_spd` (peak width half of it, base 0.2, summit delta 20); the coupling
  weights cycle with the helm iteration: 95/5, 80/20, 50/50, 20/80, 5/95;
* `reset = true` restarts the clocks and the entry states; `dynamic_region_var` posts replace the
  core polygon.

VIEW_POLYGON posts: the core, save and halt polygons (when grown), and a status circle around the
vehicle while outside the save polygon or on a halt breach.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc import geometry
from ivpc.ir.values import Parsed
from ivpc.runtime import polyops
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    coupled,
    flag_setter,
    fmt,
    number_setter,
    peak,
    typed_setter,
)
from ivpc.runtime.behaviors._recover import heading_preference, initial_turn, range_cache
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError

GROW_STEP_DEGREES = 15.0
COUPLING_WEIGHTS = ((95.0, 5.0), (80.0, 20.0), (50.0, 50.0), (20.0, 80.0), (5.0, 95.0))


def poly_spec(vertices: polyops.Vertices, label: str, extra: str = "") -> str:
    shape = ":".join(f"{fmt(x, 3)},{fmt(y, 3)}" for x, y in vertices)
    return f"pts={{{shape}}},label={label}{extra}"


class OpRegionV24(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_OpRegionV24"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "opregx"
        self.core: polyops.Vertices = ()
        self.save_given: polyops.Vertices = ()
        self.halt_given: polyops.Vertices = ()
        self.save_dist = -1.0
        self.halt_dist = -1.0
        self.max_depth = 0.0
        self.min_altitude = 0.0
        self.max_time = 0.0
        self.recover_spd = 0.8
        self.trigger_on_poly_entry = True
        self.entry_time = 1.0
        self.exit_time = 0.5
        self.draw_save_status = True
        self.draw_halt_status = True
        self.region_var = ""
        self.start_time: float | None = None
        self._reset_state()
        self.accept("core_poly", typed_setter(lambda v: self._set_poly("core", v)))
        self.accept("save_poly", typed_setter(lambda v: self._set_poly("save", v)))
        self.accept("halt_poly", typed_setter(lambda v: self._set_poly("halt", v)))
        self.accept("save_dist", number_setter("save_dist", self._set_save_dist))
        self.accept("halt_dist", number_setter("halt_dist", self._set_halt_dist))
        self.accept("max_depth", number_setter("max_depth", self._set_max_depth))
        self.accept("min_altitude", number_setter("min_altitude", self._set_min_altitude))
        self.accept("max_time", number_setter("max_time", self._set_max_time))
        self.accept("recover_spd", number_setter("recover_spd", self._set_recover_spd), "recover_speed")
        self.accept("reset", typed_setter(self._reset))
        self.accept("trigger_on_poly_entry", bool_setter("trigger_on_poly_entry", self._set_trigger,
                                                         lambda: self.trigger_on_poly_entry))
        self.accept("trigger_entry_time", number_setter("trigger_entry_time", self._set_entry_time))
        self.accept("trigger_exit_time", number_setter("trigger_exit_time", self._set_exit_time))
        for name in ("breached_poly_flag", "breached_time_flag", "breached_altitude_flag", "breached_depth_flag",
                     "save_flag", "savex_flag"):
            self.accept(name, flag_setter(name))
        self.accept("draw_save_status", bool_setter("draw_save_status", self._set_draw_save,
                                                    lambda: self.draw_save_status))
        self.accept("draw_halt_status", bool_setter("draw_halt_status", self._set_draw_halt,
                                                    lambda: self.draw_halt_status))
        self.accept("visual_hints", typed_setter(lambda _hints: None))
        self.accept("dynamic_region_var", typed_setter(self._set_region_var))

    def _reset_state(self) -> None:
        self.halt_entered_at: float | None = None
        self.halt_exited_at: float | None = None
        self.halt_entry_made = False
        self.save_entry_made = False
        self.save_flags_posted = False
        self.committed_turn = "none"

    # --- configuration ------------------------------------------------------------------------

    def _set_poly(self, which: str, value: object) -> str | None:
        if not isinstance(value, geometry.XYPolygon):
            return f"`{which}_poly`: {value!r} is not a polygon"
        if which == "core":
            self.core = value.vertices
        elif which == "save":
            self.save_given = value.vertices
        else:
            self.halt_given = value.vertices
        return None

    def _set_save_dist(self, value: float) -> None:
        self.save_dist = value

    def _set_halt_dist(self, value: float) -> None:
        self.halt_dist = value

    def _set_max_depth(self, value: float) -> None:
        self.max_depth = value

    def _set_min_altitude(self, value: float) -> None:
        self.min_altitude = value

    def _set_max_time(self, value: float) -> None:
        self.max_time = value

    def _set_recover_spd(self, value: float) -> None:
        self.recover_spd = value

    def _reset(self, _value: object) -> str | None:
        self._reset_state()
        self.start_time = None  # restarted at this iteration's time (today's onSetParamComplete)
        return None

    def _set_trigger(self, flag: bool) -> None:
        self.trigger_on_poly_entry = flag

    def _set_entry_time(self, value: float) -> None:
        self.entry_time = value

    def _set_exit_time(self, value: float) -> None:
        self.exit_time = value

    def _set_draw_save(self, flag: bool) -> None:
        self.draw_save_status = flag

    def _set_draw_halt(self, flag: bool) -> None:
        self.draw_halt_status = flag

    def _set_region_var(self, value: object) -> str | None:
        self.region_var = str(value)  # subscribed through info_vars()
        return None

    def info_vars(self) -> tuple[str, ...]:
        extra = (self.region_var,) if self.region_var else ()
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", "NAV_DEPTH", "NAV_ALTITUDE", *extra)

    # --- the regions ----------------------------------------------------------------------------

    def _grown(self, dist: float, given: polyops.Vertices) -> polyops.Vertices:
        if dist < 0:
            return given
        if not self.core:
            return given
        return self.core if dist == 0 else polyops.buffer_polygon(self.core, dist, GROW_STEP_DEGREES)

    @property
    def save_poly(self) -> polyops.Vertices:
        return self._grown(self.save_dist, self.save_given)

    @property
    def halt_poly(self) -> polyops.Vertices:
        return self._grown(self.halt_dist, self.halt_given)

    def _post_polys(self) -> None:
        us = self.vehicle_name()
        if self.core:
            self.post("VIEW_POLYGON", poly_spec(self.core, f"core{us}", ",edge_color=gray30"), key="core")
        if self.save_dist > 0 and self.core:
            self.post("VIEW_POLYGON", poly_spec(self.save_poly, f"opreg_save_{us}", ",edge_color=gray50"), key="save")
        if self.halt_dist > 0 and self.core:
            self.post("VIEW_POLYGON", poly_spec(self.halt_poly, f"opreg_halt_{us}", ",edge_color=pink"), key="halt")

    # --- hooks ----------------------------------------------------------------------------------

    def on_helm_start(self) -> None:
        if self.start_time is None:
            self.start_time = self.now()
        self._post_polys()

    def on_idle_to_run_state(self) -> None:
        self._post_polys()

    def on_run_to_idle_state(self) -> None:
        for vertices, label in ((self.core, "core"), (self.save_poly, "save"), (self.halt_poly, "halt")):
            if vertices:
                self.post("VIEW_POLYGON", poly_spec(vertices, label, ",active=false"), key=label)

    def on_every_state(self, state: str) -> None:
        if self.start_time is None:
            self.start_time = self.now()

    def on_run_state(self) -> IvPFunction | None:
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer.")
            return None
        if "NAV_HEADING" in pose.missing:
            self.error("No ownship heading info in info_buffer.")
            return None
        self._dynamic_region()
        x, y, heading = pose.x, pose.y, polyops.angle360(pose.heading)
        checks = [self._depth_ok(), self._altitude_ok(), self._time_ok(), self._halt_ok(x, y)]
        if not all(checks):
            return None
        save = self.save_poly
        if save and polyops.contains(save, x, y):
            self.committed_turn = "none"
            self.save_flags_posted = False
            self.save_entry_made = True
            self.post("VIEW_POLYGON", poly_spec(polyops.radial(x, y, 4, 12), f"{self.vehicle_name()}_stat",
                                                ",active=false"), key="stat")
            return None
        if not self.save_entry_made:
            return None
        if not self.save_flags_posted:
            self.save_flags_posted = True
            self.post_flags("save_flag")
        self.post_flags("savex_flag")
        if self.draw_save_status:
            self.post("VIEW_POLYGON", poly_spec(polyops.radial(x, y, 4, 12), f"{self.vehicle_name()}_stat",
                                                ",edge_color=yellow,duration=2"), key="stat")
        function = self._recovery(save, x, y, heading)
        self._post_polys()
        return function

    def _dynamic_region(self) -> None:
        if not self.region_var or self.time_since(self.region_var) != 0.0:
            return
        polygon = geometry.parse_polygon(self.get_string(self.region_var) or "")
        if isinstance(polygon, Parsed):
            self.core = polygon.value.vertices

    def _recovery(self, save: polyops.Vertices, x: float, y: float, heading: float) -> IvPFunction | None:
        cache = range_cache(save, x, y, heading, self.domain, straight_is_right=True)
        if cache is None:
            return None
        if polyops.ray_distance(save, x, y, heading) != -1:
            self.committed_turn = "none"
        elif self.committed_turn == "none":
            self.committed_turn = initial_turn(cache, heading)
        self.post("COMMITTED", self.committed_turn, repeatable=True)
        course = heading_preference(self.domain, cache, self.committed_turn, self.name)
        if isinstance(course, BuildError):
            self.post("OPR_ZAIC_HDG_ERR", str(course), repeatable=True)
            return None
        speed = peak(self.domain, "speed", self.recover_spd, self.recover_spd / 2, 0.2, 20.0)
        if isinstance(speed, BuildError):
            self.post("OPR_ZAIC_SPD_ERR", str(speed), repeatable=True)
            return None
        first, second = COUPLING_WEIGHTS[self.helm_iteration() % 5]
        return coupled(self, course, speed, first, second)

    # --- the checks -----------------------------------------------------------------------------

    def _depth_ok(self) -> bool:
        if self.max_depth <= 0:
            return True
        depth = self.get_double("NAV_DEPTH")
        if depth is None:
            self.error("No ownship depth in info_buffer.")
            return False
        if depth > self.max_depth:
            self.post_flags("breached_depth_flag")
            self.error("OpRegion Depth failure")
            return False
        return True

    def _altitude_ok(self) -> bool:
        if self.min_altitude <= 0:
            return True
        altitude = self.get_double("NAV_ALTITUDE")
        if altitude is None:
            self.error("No ownship altitude in info_buffer.")
            return False
        if altitude < self.min_altitude:
            self.post_flags("breached_altitude_flag")
            self.error("OpRegion Altitude failure")
            return False
        return True

    def _time_ok(self) -> bool:
        if self.max_time <= 0:
            return True
        start = self.start_time if self.start_time is not None else self.now()
        if self.now() - start > self.max_time:
            self.post_flags("breached_time_flag")
            self.error("OpRegion timeout failure")
            return False
        return True

    def _halt_ok(self, x: float, y: float) -> bool:
        now = self.now()
        halt = self.halt_poly
        contained = bool(halt) and polyops.contains(halt, x, y)
        if contained:
            self.halt_entered_at = now if self.halt_entered_at is None else self.halt_entered_at
            if now - self.halt_entered_at >= self.entry_time:
                self.halt_entry_made = True
            self.halt_exited_at = None
            return True
        self.halt_exited_at = now if self.halt_exited_at is None else self.halt_exited_at
        self.halt_entered_at = None
        outside = now - self.halt_exited_at
        if not self.trigger_on_poly_entry and outside < self.exit_time:
            return True
        if self.trigger_on_poly_entry and (not self.halt_entry_made or outside < self.exit_time):
            return True
        if self.draw_halt_status:
            self.post("VIEW_POLYGON", poly_spec(polyops.radial(x, y, 4, 8), f"{self.vehicle_name()}_stat",
                                                ",edge_color=red"), key="stat")
        self.post_flags("breached_poly_flag")
        self.error("OpRegion HaltPoly Failure")
        return False
