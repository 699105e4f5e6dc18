"""BHV_Loiter: go round a convex polygon again and again, (re)acquiring it when away from it.

Facts from shared/notes/seed-behaviors.md §10.3 (manual §8.3, L4575-4889) and
upstream-runtime.md §4.2. The same waypoint engine as Waypoint (capture and slip arrival) runs
endlessly over the polygon's vertices in the chosen direction.

Zones: *stable* within `acquire_dist` of the edge (inside or out), *internal* / *external*
farther in / out. On entering running the behavior is acquiring (`acquiring_external` or
`acquiring_internal`, or `stable` when already in the stable zone); later, leaving the stable zone
starts `recovering_*`. In those modes the target vertex is recomputed every iteration and the mode
ends at the first arrival. The approach vertex is chosen so the entry is smooth in the direction
of travel: from outside, the tangent vertex that has the polygon on the side of the turn (on the
right when clockwise), so the vehicle arrives along a tangent; from inside, the vertex needing the
least turn. `clockwise = best` picks the direction once per idle->running transition: the one
whose approach and first edge need the least total turn from the current heading.
"""

from __future__ import annotations

import math
from typing import ClassVar

from ivpc import geometry
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bearing,
    bool_setter,
    coupled,
    enum_setter,
    heading_gap,
    ignored_number,
    number_setter,
    parsed_setter,
    peak,
    point_spec,
    polygon_spec,
    text_setter,
    typed_setter,
)
from ivpc.runtime.behaviors._waypoints import Point, WaypointEngine
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import zaic_spd

PRESENT_POSITION = "present_position"


def parse_loiter_polygon(text: str) -> ParseResult[list[Point]]:
    polygon = geometry.parse_polygon(text)
    if isinstance(polygon, Invalid):
        return polygon
    return Parsed(list(polygon.value.vertices))


def signed_area(vertices: list[Point]) -> float:
    n = len(vertices)
    return sum(vertices[i][0] * vertices[(i + 1) % n][1] - vertices[(i + 1) % n][0] * vertices[i][1]
               for i in range(n)) / 2.0


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


class Loiter(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_Loiter"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.vertices: list[Point] = []  # as configured (either winding)
        self.clockwise_setting = "true"
        self.clockwise = True
        self.speed = 0.0
        self.acquire_dist = 10.0
        self.center_activate = False
        self.center_pending = False  # center_assign = present_position, applied on the next run
        self.post_suffix = ""
        self.engine = WaypointEngine(capture_radius=3.0, slip_radius=15.0, repeats=-1)
        self.route_index: list[int] = []  # route position -> configured vertex index
        self.acquiring = False
        self.need_acquire = True
        self.mode = "stable"
        self.entered_run = False
        self.accept("polygon", parsed_setter("polygon", parse_loiter_polygon, self.set_polygon))
        self.accept("speed", number_setter("speed", self._set_speed))
        self.accept("capture_radius", number_setter("capture_radius", self._set_capture), "radius")
        self.accept("slip_radius", number_setter("slip_radius", self._set_slip), "nm_radius")
        self.accept("clockwise", typed_setter(self._set_clockwise))
        self.accept("acquire_dist", number_setter("acquire_dist", self._set_acquire), "acquire_distance")
        self.accept("center_activate", bool_setter("center_activate", self._set_center_activate))
        # The schema reads the centre: `present_position`, or a dict of the coordinates it moves.
        self.accept("center_assign", typed_setter(self._assign_center))
        self.accept("xcenter_assign", typed_setter(self._assign_center))
        self.accept("ycenter_assign", typed_setter(self._assign_center))
        self.accept("post_suffix", text_setter("post_suffix", self._set_suffix))
        self.accept("visual_hints", text_setter("visual_hints", lambda _hints: None))
        # Today's helm (upstream-runtime.md §4.2).
        self.course_pct = 50.0
        self.speed_alt = -1.0
        self.use_alt_speed = False
        self.ipf_type = "zaic"
        self.accept("patience", number_setter("patience", self._set_patience))
        self.accept("speed_alt", number_setter("speed_alt", self._set_speed_alt))
        self.accept("use_alt_speed", bool_setter("use_alt_speed", self._set_use_alt, lambda: self.use_alt_speed))
        self.accept("ipf_type", enum_setter("ipf_type", ("zaic", "zaic_spd"), self._set_ipf_type), "ipf-type")
        self.accept_unmodelled("mod_poly_rad", "slingshot", "spiral_factor", check=ignored_number)

    # --- setters -------------------------------------------------------------------------------

    def set_polygon(self, vertices: list[Point]) -> None:
        self.vertices = list(vertices)
        self._build_route()
        self.need_acquire = True  # a new polygon is acquired afresh

    def _build_route(self) -> None:
        """The vertices in travel order (clockwise or counter-clockwise)."""
        order = list(range(len(self.vertices)))
        counter_clockwise_as_given = signed_area(self.vertices) > 0
        if counter_clockwise_as_given == self.clockwise:
            order.reverse()
        self.route_index = order
        self.engine.set_points([self.vertices[i] for i in order])

    def _set_speed(self, speed: float) -> None:
        self.speed = speed

    def _set_capture(self, radius: float) -> None:
        self.engine.capture_radius = radius

    def _set_slip(self, radius: float) -> None:
        self.engine.slip_radius = radius

    def _set_clockwise(self, setting: object) -> str | None:
        """`best`, or a boolean (`toggle` flips the direction)."""
        if setting == "toggle":
            setting = not self.clockwise
        if setting == "best":
            self.clockwise_setting = "best"
        elif isinstance(setting, bool):
            self.clockwise_setting = "true" if setting else "false"
            self._set_direction(setting)
        else:
            return f"`clockwise`: {setting!r} is not `best` or a boolean"
        return None

    def _set_direction(self, clockwise: bool) -> None:
        changed = clockwise != self.clockwise
        self.clockwise = clockwise
        if changed and self.vertices:
            self._build_route()

    def _set_acquire(self, distance: float) -> None:
        self.acquire_dist = distance

    def _set_center_activate(self, flag: bool) -> None:
        self.center_activate = flag

    def _assign_center(self, center: object) -> str | None:
        """`present_position` (applied on the next run), or the coordinates to move the centre to
        (`{"x": .., "y": ..}`, either may be missing)."""
        if center == PRESENT_POSITION:
            self.center_pending = True
        elif isinstance(center, dict):
            if self.vertices:
                cx, cy = self.center()
                self.move_center(float(center.get("x", cx)), float(center.get("y", cy)))
        else:
            return f"`center_assign`: {center!r} is not a centre"
        return None

    def _set_suffix(self, suffix: str) -> None:
        self.post_suffix = suffix

    def _set_patience(self, pct: float) -> None:
        self.course_pct = pct

    def _set_speed_alt(self, speed: float) -> None:
        self.speed_alt = speed

    def _set_use_alt(self, flag: bool) -> None:
        self.use_alt_speed = flag

    def _set_ipf_type(self, kind: str) -> None:
        self.ipf_type = kind

    # --- geometry ------------------------------------------------------------------------------

    def center(self) -> Point:
        n = len(self.vertices)
        return sum(v[0] for v in self.vertices) / n, sum(v[1] for v in self.vertices) / n

    def move_center(self, x: float, y: float) -> None:
        """Keep the shape, move the centre; the position in the route is kept."""
        if not self.vertices:
            return
        cx, cy = self.center()
        index, cycles = self.engine.index, self.engine.cycles
        self.vertices = [(vx - cx + x, vy - cy + y) for vx, vy in self.vertices]
        self._build_route()
        self.engine.index, self.engine.cycles = index, cycles
        self.need_acquire = True

    def polygon(self) -> geometry.XYPolygon:
        return geometry.XYPolygon(vertices=tuple(self.vertices))

    def zone(self, x: float, y: float) -> str:
        poly = self.polygon()
        if poly.dist_to_boundary(x, y) <= self.acquire_dist:
            return "stable"
        return "internal" if poly.contains(x, y) else "external"

    def acquire_position(self, x: float, y: float, heading: float, clockwise: bool) -> int:
        """The route position (for a route in the given direction) to approach first."""
        route = self._route_for(clockwise)
        here = (x, y)
        if not self.polygon().contains(x, y):
            tangents = []
            for k, v in enumerate(route):
                crosses = [_cross(here, v, w) for w in route if w != v]
                # Polygon on the right of here->v for clockwise travel, on the left otherwise.
                if clockwise and all(c <= 1e-9 for c in crosses) or not clockwise and all(c >= -1e-9 for c in crosses):
                    tangents.append(k)
            if tangents:
                return min(tangents, key=lambda k: math.dist(here, route[k]))
        return min(range(len(route)), key=lambda k: heading_gap(heading, bearing(x, y, *route[k])))

    def _route_for(self, clockwise: bool) -> list[Point]:
        counter_clockwise_as_given = signed_area(self.vertices) > 0
        as_given = list(self.vertices)
        return list(reversed(as_given)) if counter_clockwise_as_given == clockwise else as_given

    def best_direction(self, x: float, y: float, heading: float) -> bool:
        def turn(clockwise: bool) -> float:
            route = self._route_for(clockwise)
            k = self.acquire_position(x, y, heading, clockwise)
            first, after = route[k], route[(k + 1) % len(route)]
            approach = bearing(x, y, *first)
            return heading_gap(heading, approach) + heading_gap(approach, bearing(*first, *after))

        return turn(True) <= turn(False)

    # --- hooks ---------------------------------------------------------------------------------

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_HEADING", "NAV_SPEED")

    def on_idle_to_run_state(self) -> None:
        self.entered_run = True

    def on_run_to_idle_state(self) -> None:
        self.post("VIEW_POINT", point_spec(0, 0, f"{self.name}_pt", active=False))

    def _on_entry(self, x: float, y: float, heading: float) -> None:
        self.entered_run = False
        if self.center_activate:
            self.move_center(x, y)
        if self.clockwise_setting == "best":
            self._set_direction(self.best_direction(x, y, heading))
        self.need_acquire = True

    def _start_acquire(self, x: float, y: float, heading: float) -> None:
        self.need_acquire = False
        zone = self.zone(x, y)
        self.acquiring = zone != "stable"
        self.mode = "stable" if zone == "stable" else f"acquiring_{zone}"
        # Even from the stable zone, start at the vertex that suits the direction of travel.
        self._retarget(x, y, heading)

    def _retarget(self, x: float, y: float, heading: float) -> None:
        k = self.acquire_position(x, y, heading, self.clockwise)
        if k != self.engine.index:
            self.engine.index = k
            self.engine.closest = -1.0

    def on_run_state(self) -> IvPFunction | None:
        if not self.vertices:
            return None
        pose = self.ownship()
        if not pose.has_position:
            self.error("No ownship X/Y info in info_buffer")
            return None
        x, y, heading = pose.x, pose.y, pose.heading
        if self.center_pending:
            self.center_pending = False
            self.move_center(x, y)
        if self.entered_run:
            self._on_entry(x, y, heading)
        if self.need_acquire:
            self._start_acquire(x, y, heading)
        else:
            zone = self.zone(x, y)
            if not self.acquiring and zone != "stable":
                self.acquiring = True
                self.mode = f"recovering_{zone}"
        if self.acquiring:
            self._retarget(x, y, heading)
        before = self.engine.hits
        self.engine.step(x, y)
        if self.acquiring and self.engine.hits > before:
            self.acquiring = False
            self.mode = "stable"
        target = self.engine.current
        assert target is not None
        self._post_status(x, y, pose.speed, target)
        course = peak(self.domain, "course", bearing(x, y, *target), 0.0, 180.0, wrap=True)
        cruise = self.speed_alt if self.use_alt_speed and self.speed_alt >= 0 else self.speed
        if self.ipf_type == "zaic_spd":
            speed = zaic_spd(self.domain, "speed", cruise, 0.1, cruise + 0.4, 85.0, 20.0)
        else:
            speed = peak(self.domain, "speed", cruise, 0.0, 0.3, 0.0)
        return coupled(self, course, speed, self.course_pct, 100.0 - self.course_pct)

    def _post_status(self, x: float, y: float, nav_speed: float, target: Point) -> None:
        poly = self.polygon()
        outside = not poly.contains(x, y)
        distance = poly.dist_to_boundary(x, y) if outside else 0.0
        eta = distance / nav_speed if nav_speed > 0 else (0.0 if distance == 0 else -1.0)
        index = self.route_index[self.engine.index]
        suffix = self.post_suffix
        self.post(self.suffixed("LOITER_ACQUIRE", suffix), 1.0 if self.acquiring else 0.0)
        self.post(self.suffixed("LOITER_DIST_TO_POLY", suffix), round(distance, 1))
        self.post(self.suffixed("LOITER_ETA_TO_POLY", suffix), round(eta, 1))
        self.post(self.suffixed("LOITER_INDEX", suffix), float(index))
        self.post(self.suffixed("LOITER_MODE", suffix), self.mode)
        self.post(self.suffixed("LOITER_REPORT", suffix),
                  f"index={index},capture_hits={self.engine.capture_hits},nonmono_hits={self.engine.slip_hits},"
                  f"acquire_mode={'true' if self.acquiring else 'false'}")
        self.post("VIEW_POINT", point_spec(target[0], target[1], f"{self.name}_pt"))
        self.post("VIEW_POLYGON", polygon_spec(self.vertices, self.name))
