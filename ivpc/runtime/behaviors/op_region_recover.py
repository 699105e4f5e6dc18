"""BHV_OpRegionRecover: outside its region, steer back in, slowly.

Facts from today's source (`lib_behaviors-marine/BHV_OpRegionRecover.cpp`; read, not copied):

* the working region is `polygon` grown by `buffer_dist` (corners every 15 degrees); its points are
  posted once to `opregion_poly_var` when set;
* the vehicle is "in" the region while inside it, and for `trigger_exit_time` seconds after
  leaving; with `trigger_entry_time` > 0 (which also turns on "trigger on entry"), it is "in"
  until it has once been inside that long;
* "in": no function; posts OPR_TRAJECTORY_PERIM_DIST/ETA and OPR_ABSOLUTE_PERIM_DIST/ETA (the
  distance along the heading and the nearest distance to the edge, rounded to integers above 1 m;
  the ETAs at the current speed and at the top of the speed domain) and the region as
  VIEW_POLYGON;
* "out": a course ZAIC_Vector toward the region (the committed-turn rule of `_recover`) coupled
  50/50 with a ZAIC_SPD at 0.3 m/s (low 0.1, high 0.5; utility 80 at speed 0, 30 at the top speed);
  OPR_TURN names the committed turn;
* `reset_var` posting exactly `true` (this iteration; case-sensitive, as today's test is written)
  restarts the entry state; `dynamic_region_var` posts replace the polygon.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc import geometry
from ivpc.ir.values import Parsed
from ivpc.runtime import polyops
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    coupled,
    fmt,
    number_setter,
    text_setter,
    typed_setter,
)
from ivpc.runtime.behaviors._recover import heading_preference, initial_turn, range_cache
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError, zaic_spd

GROW_STEP_DEGREES = 15.0


class OpRegionRecover(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_OpRegionRecover"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.name = "op_recover"
        self.core: polyops.Vertices = ()
        self.buffer_dist = 0.0
        self.entry_time = 1.0
        self.exit_time = 0.5
        self.trigger_on_poly_entry = False
        self.reset_var = ""
        self.region_var = ""
        self.poly_var = ""
        self.previously_in = False
        self.entered_at = 0.0
        self.exited_at = float("-inf")  # never inside yet: "out" for ever (today's 0 time stamp)
        self.entry_made = False
        self.committed_turn = "none"
        self._posted_poly_var = False
        self.accept("polygon", typed_setter(self._set_polygon))
        self.accept("buffer_dist", number_setter("buffer_dist", self._set_buffer))
        self.accept("trigger_entry_time", number_setter("trigger_entry_time", self._set_entry_time))
        self.accept("trigger_exit_time", number_setter("trigger_exit_time", self._set_exit_time))
        self.accept("reset_var", text_setter("reset_var", self._set_reset_var))
        self.accept("dynamic_region_var", text_setter("dynamic_region_var", self._set_region_var))
        self.accept("opregion_poly_var", text_setter("opregion_poly_var", self._set_poly_var))
        self.accept("visual_hints", typed_setter(lambda _hints: None))

    def _set_polygon(self, value: object) -> str | None:
        if not isinstance(value, geometry.XYPolygon):
            return f"`polygon`: {value!r} is not a polygon"
        self.core = value.vertices
        return None

    def _set_buffer(self, value: float) -> None:
        self.buffer_dist = value

    def _set_entry_time(self, value: float) -> None:
        self.entry_time = value
        if value > 0:
            self.trigger_on_poly_entry = True

    def _set_exit_time(self, value: float) -> None:
        self.exit_time = value

    def _set_reset_var(self, name: str) -> None:
        self.reset_var = name

    def _set_region_var(self, name: str) -> None:
        self.region_var = name

    def _set_poly_var(self, name: str) -> None:
        self.poly_var = name

    def info_vars(self) -> tuple[str, ...]:
        extra = tuple(v for v in (self.reset_var, self.region_var) if v)
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED", *extra)

    @property
    def region(self) -> polyops.Vertices:
        if self.core and self.buffer_dist > 0:
            return polyops.buffer_polygon(self.core, self.buffer_dist, GROW_STEP_DEGREES)
        return self.core

    # --- hooks ----------------------------------------------------------------------------------

    def on_helm_start(self) -> None:
        if self.poly_var and self.region:
            shape = ":".join(f"{fmt(x)},{fmt(y)}" for x, y in self.region)
            self.post(self.poly_var, f"pts={{{shape}}}")

    def on_idle_state(self) -> None:
        self._check_reset()
        if self.region:
            self.post("VIEW_POLYGON", self._spec(active=False), key="region")

    def on_run_state(self) -> IvPFunction | None:
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer.")
            return None
        if "NAV_HEADING" in pose.missing:
            self.error("No ownship heading info in info_buffer.")
            return None
        self._dynamic_region()
        region = self.region
        if not region:
            return None
        self._check_reset()
        x, y, heading, speed = pose.x, pose.y, polyops.angle360(pose.heading), pose.speed
        if self._in_region(region, x, y):
            self.committed_turn = "none"
            self._post_status(region, x, y, heading, speed)
            self.post("VIEW_POLYGON", self._spec(active=True), key="region")
            return None
        cache = range_cache(region, x, y, heading, self.domain, straight_is_right=False)
        if cache is None:
            return None
        if polyops.ray_distance(region, x, y, heading) != -1:
            self.committed_turn = "none"
        elif self.committed_turn == "none":
            self.committed_turn = initial_turn(cache, heading)
        self.post("OPR_TURN", self.committed_turn, repeatable=True)
        course = heading_preference(self.domain, cache, self.committed_turn, self.name)
        if isinstance(course, BuildError):
            self.post("OPR_ZAIC_HDG_ERR", str(course), repeatable=True)
            return None
        speed_fn = zaic_spd(self.domain, "speed", 0.3, 0.1, 0.5, minspd_util=80.0, maxspd_util=30.0,
                            context=self.name)
        if isinstance(speed_fn, BuildError):
            self.post("OPR_ZAIC_SPD_ERR", str(speed_fn), repeatable=True)
            return None
        function = coupled(self, course, speed_fn, 50.0, 50.0)
        self._post_status(region, x, y, heading, speed)
        self.post("VIEW_POLYGON", self._spec(active=True), key="region")
        return function

    # --- state ------------------------------------------------------------------------------------

    def _dynamic_region(self) -> None:
        if not self.region_var or self.time_since(self.region_var) != 0.0:
            return
        polygon = geometry.parse_polygon(self.get_string(self.region_var) or "")
        if isinstance(polygon, Parsed):
            self.core = polygon.value.vertices

    def _check_reset(self) -> None:
        if not self.reset_var or self.time_since(self.reset_var) != 0.0:
            return
        # Today's test is `tolower(reset_str == "true")`: exactly `true`, case-sensitive.
        if self.get_string(self.reset_var) == "true":
            self.previously_in = False
            self.entry_made = False

    def _in_region(self, region: polyops.Vertices, x: float, y: float) -> bool:
        now = self.now()
        contained = polyops.contains(region, x, y)
        if contained:
            if not self.previously_in:
                self.entered_at = now
            self.previously_in = True
            if now - self.entered_at >= self.entry_time:
                self.entry_made = True
            return True
        if self.previously_in:
            self.exited_at = now
        self.previously_in = False
        outside = now - self.exited_at
        if not self.trigger_on_poly_entry:
            return outside < self.exit_time
        return not self.entry_made or outside < self.exit_time

    def _post_status(self, region: polyops.Vertices, x: float, y: float, heading: float, speed: float) -> None:
        top = self.domain.vars[self.domain.index("speed")].high
        trajectory = polyops.ray_distance(region, x, y, heading)
        absolute = polyops.dist_to_poly(region, x, y)
        self._post_distance("OPR_TRAJECTORY_PERIM_DIST", trajectory)
        self.post_int("OPR_TRAJECTORY_PERIM_ETA", trajectory / speed if speed > 0 else 0.0)
        self._post_distance("OPR_ABSOLUTE_PERIM_DIST", absolute)
        self.post_int("OPR_ABSOLUTE_PERIM_ETA", absolute / top if top > 0 else 0.0)

    def _post_distance(self, var: str, value: float) -> None:
        if value <= 1:
            self.post(var, value)
        else:
            self.post_int(var, value)

    def _spec(self, *, active: bool) -> str:
        shape = ":".join(f"{fmt(x)},{fmt(y)}" for x, y in self.region)
        label = f"{self.vehicle_name()}:{self.name}:opreg"
        tail = ",vertex_color=brown,edge_color=aqua,edge_size=1,vertex_size=1" if active else ",active=false"
        return f"pts={{{shape}}},label={label}{tail}"
