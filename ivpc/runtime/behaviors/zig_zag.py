"""BHV_ZigZag: legs alternately `zig_angle` to port and starboard of a stem heading.

Facts from today's source (read, not copied):

- on entering running, the stem is set (the current heading with `stem_on_active`, the speed with
  `spd_on_active`), the leg count and odometers are reset, and the state is `stem`;
- the first running iteration picks the first side (`zig_first`) and its set heading
  (stem -/+ zig_angle); a leg is done when the heading is within `hdg_thresh` of its set heading
  or is past it (no longer within 170 degrees on the turn's side); then zigflags (and zagflags
  every second leg), portflagx/starflagx of the side ending, the other side starts (portflag or
  starflag while legs remain) with its set heading;
- the heading asked for is the set heading, or with `fierce_zigging` the current heading
  `delta_heading` (else zig_angle) further towards the side; the function is a ZAIC_SPD (speed,
  low utility 85) coupled 50/50 with a course ZAIC_PEAK at that heading (base width 180);
- it completes when more than `max_zig_legs` legs are done (so max_zig_legs + 1 turns), or
  after `max_stem_odo` metres along the stem; leaving running resets the legs.
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, bool_setter, fmt, number_setter, typed_setter
from ivpc.runtime.behaviors._nav import Odometer, course_speed, expand, fresh_nav
from ivpc.runtime.behaviors._turns import (
    angle360,
    angle_diff,
    contains_angle,
    dist_point_to_line,
    perp_segment_point,
)
from ivpc.runtime.behaviors._turns import project_point as project
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class ZigZag(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_ZigZag"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")
    FLAG_PARAMS: ClassVar[frozenset[str]] = frozenset({"portflagx", "starflagx"})

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.speed = self.speed_orig = 0.0
        self.speed_on_active = False
        self.stem_hdg = 0.0
        self.stem_on_active = False
        self.hdg_thresh = 0.0
        self.fierce = False
        self.zig_angle = 0.0
        self.zig_angle_fierce = -1.0
        self.zig_first = "port"
        self.max_legs = 2
        self.max_stem_odo = -1.0
        self.draw_set = self.draw_req = True
        self.set_color, self.req_color = "white", "yellow"
        self.state = "stem"
        self.set_hdg = self.req_hdg = 0.0
        self.legs = self.legs_ever = 0
        self.stem_line: tuple[float, float, float, float] | None = None
        self.stem_dist = self.stem_odo = 0.0
        self.odometer, self.zig_odo, self.zag_odo = Odometer(), Odometer(), Odometer()
        self.x = self.y = self.heading = self.nav_speed = 0.0
        self.accept("speed", number_setter("speed", self._set_speed))
        self.accept("mod_speed", typed_setter(self._mod_speed))
        self.accept("spd_on_active", bool_setter("spd_on_active", self._set_spd_on, lambda: self.speed_on_active),
                    "speed_on_active")
        self.accept("stem_hdg", number_setter("stem_hdg", self._set_stem))
        self.accept("stem_on_active", bool_setter("stem_on_active", self._set_stem_on, lambda: self.stem_on_active))
        self.accept("hdg_thresh", number_setter("hdg_thresh", self._set_thresh))
        self.accept("fierce_zigging", bool_setter("fierce_zigging", self._set_fierce, lambda: self.fierce))
        self.accept("zig_angle", number_setter("zig_angle", self._set_angle))
        self.accept("zig_first", typed_setter(self._set_first))
        self.accept("max_zig_legs", number_setter("max_zig_legs", self._set_legs))
        self.accept("max_zig_zags", number_setter("max_zig_zags", self._set_zigzags))
        self.accept("max_stem_odo", number_setter("max_stem_odo", self._set_stem_odo))
        self.accept("delta_heading", number_setter("delta_heading", self._set_fierce_angle), "zig_angle_fierce")
        for flag in ("zigflag", "zagflag", "portflag", "starflag", "portflagx", "starflagx"):
            self.accept(flag, typed_setter(lambda _typed: None))
        self.accept("visual_hints", typed_setter(self._set_hints))

    # --- setters -------------------------------------------------------------------------------

    def _set_speed(self, speed: float) -> None:
        self.speed = speed

    def _top_speed(self) -> float:
        return self.domain.vars[self.domain.index("speed")].high if self.domain.has("speed") else self.speed

    def _mod_speed(self, typed: object) -> str | None:
        if typed == "reset":
            self.speed = self.speed_orig
        elif isinstance(typed, int | float):
            self.speed = min(max(self.speed + float(typed), 0.0), self._top_speed())
        return None

    def _set_spd_on(self, flag: bool) -> None:
        self.speed_on_active = flag

    def _set_stem(self, heading: float) -> None:
        self.stem_hdg = angle360(heading)

    def _set_stem_on(self, flag: bool) -> None:
        self.stem_on_active = flag

    def _set_thresh(self, degrees: float) -> None:
        self.hdg_thresh = degrees

    def _set_fierce(self, flag: bool) -> None:
        self.fierce = flag

    def _set_angle(self, degrees: float) -> None:
        self.zig_angle = degrees

    def _set_first(self, typed: object) -> str | None:
        word = str(typed).lower()
        self.zig_first = "star" if word in ("star", "starboard", "right") else "port"
        return None

    def _set_legs(self, count: float) -> None:
        self.max_legs = int(count)

    def _set_zigzags(self, count: float) -> None:
        self.max_legs = 2 * int(count)

    def _set_stem_odo(self, metres: float) -> None:
        self.max_stem_odo = metres

    def _set_fierce_angle(self, degrees: float) -> None:
        self.zig_angle_fierce = degrees

    def _set_hints(self, typed: object) -> str | None:
        for key, value in typed if isinstance(typed, tuple) else ():
            if key == "draw_set_hdg":
                self.draw_set = value.lower() in ("true", "on", "yes")
            elif key == "draw_req_hdg":
                self.draw_req = value.lower() in ("true", "on", "yes")
            elif key == "set_hdg_color":
                self.set_color = value
            elif key == "req_hdg_color":
                self.req_color = value
        return None

    # --- hooks ---------------------------------------------------------------------------------

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_SPEED", "NAV_HEADING")

    @property
    def legs_complete(self) -> bool:
        return self.legs > self.max_legs

    def _set_state(self, state: str) -> None:
        if state == self.state:
            return
        if state in ("star", "port") and not self.legs_complete:
            self.post_flags(f"{state}flag")
        self.state = state

    def on_idle_to_run_state(self) -> None:
        heading, speed = self.get_double("NAV_HEADING"), self.get_double("NAV_SPEED")
        if self.stem_on_active and heading is not None:
            self.stem_hdg = heading
        if self.speed_on_active and speed is not None:
            self.speed = self.speed_orig = speed
        self.x, self.y = self.get_double("NAV_X") or self.x, self.get_double("NAV_Y") or self.y
        self.legs = 0
        self._reset_odometry()
        end = project(self.stem_hdg, 5000, self.x, self.y)
        self.stem_line = (self.x, self.y, *end)
        self._set_state("stem")

    def on_run_to_idle_state(self) -> None:
        for which in ("set", "req"):
            self.post("VIEW_SEGLIST", f"label=zig_{which}_{self.vehicle_name()},active=false")
        self._reset_odometry()
        self.legs = 0
        self._set_state("stem")

    def _reset_odometry(self) -> None:
        for odo in (self.odometer, self.zig_odo, self.zag_odo):
            odo.reset()
        self.stem_dist = self.stem_odo = 0.0

    def on_run_state(self) -> IvPFunction | None:
        nav = fresh_nav(self, 5.0)
        if nav is None:
            return None
        self.x, self.y, self.heading, self.nav_speed = nav
        for odo in (self.odometer, self.zig_odo, self.zag_odo):
            odo.update(self.x, self.y)
        if self.stem_line is not None and any(self.stem_line):
            x1, y1, x2, y2 = self.stem_line
            self.stem_dist = dist_point_to_line(self.x, self.y, x1, y1, x2, y2)
            ix, iy = perp_segment_point(x1, y1, x2, y2, self.x, self.y)
            self.stem_odo = ((x1 - ix) ** 2 + (y1 - iy) ** 2) ** 0.5
        self._update_set_heading()
        if not self.fierce:
            self.req_hdg = self.set_hdg
        else:
            delta = self.zig_angle_fierce if self.zig_angle_fierce > 0 else self.zig_angle
            self.req_hdg = {"port": self.heading - delta, "star": self.heading + delta}.get(self.state, self.stem_hdg)
        self.req_hdg = angle360(self.req_hdg)
        self._draw("set", self.set_hdg, self.draw_set, self.set_color)
        self._draw("req", self.req_hdg, self.draw_req, self.req_color)
        if self.legs_complete or (self.max_stem_odo > 0 and self.stem_odo >= self.max_stem_odo):
            self.set_complete()
            return None
        return course_speed(self, self.req_hdg, self.speed, low_util=85.0)

    def _update_set_heading(self) -> None:
        if self.state == "stem":
            first = self.zig_first
            self._set_state(first)
            self.set_hdg = angle360(self.stem_hdg - self.zig_angle if first == "port" else self.stem_hdg + self.zig_angle)
            return
        diff = angle_diff(self.heading, self.set_hdg)
        sweep = -170.0 if self.state == "port" else 170.0
        done = diff < self.hdg_thresh or not contains_angle(self.heading, self.heading + sweep, self.set_hdg)
        if not done:
            return
        self.legs += 1
        self.legs_ever += 1
        self.post_flags("zigflag")
        if self.legs % 2 == 0:
            self.post_flags("zagflag")
        if self.state == "port":
            self.post_flags("portflagx")
            self._set_state("star")
            self.set_hdg = angle360(self.stem_hdg + self.zig_angle)
        else:
            self.post_flags("starflagx")
            self._set_state("port")
            self.set_hdg = angle360(self.stem_hdg - self.zig_angle)
        self.zig_odo.reset()
        if self.legs % 2 == 0:
            self.zag_odo.reset()

    def _draw(self, which: str, heading: float, enabled: bool, color: str) -> None:
        if not enabled:
            return
        x2, y2 = project(heading, 20, self.x, self.y)
        self.post("VIEW_SEGLIST", f"pts={{{fmt(self.x)},{fmt(self.y)}:{fmt(x2)},{fmt(y2)}}},"
                                  f"label=zig_{which}_{self.vehicle_name()},label_color=off,edge_color={color},"
                                  f"vertex_color={color},edge_size=1,vertex_size=2,duration=5")

    def expand_macros(self, text: str) -> str:
        togo = max(self.max_legs - self.legs, 0)
        return expand(text, self, {
            "ODO": self.odometer.total, "ZIG_ODO": self.zig_odo.total, "ZAG_ODO": self.zag_odo.total,
            "STEM_DIST": fmt(self.stem_dist), "STEM_ODO": fmt(self.stem_odo), "ZIGS": self.legs,
            "ZAGS": self.legs // 2, "ZIGS_EVER": self.legs_ever, "ZAGS_EVER": self.legs_ever // 2,
            "STEM_HDG": self.stem_hdg, "STEM_SPD": self.speed_orig, "ZIGS_TOGO": togo, "ZAGS_TOGO": togo + 1 // 2,
            "ZIG_PORT": str(self.state == "port").lower(), "ZIG_STAR": str(self.state == "star").lower(),
            "ZIG_SIDE": self.state})
