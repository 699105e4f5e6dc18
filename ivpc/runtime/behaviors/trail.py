"""BHV_Trail: follow the contact at an offset (trail point), for formation flying.

Facts from shared/notes/seed-behaviors.md §11.6 (manual §9.5, L5963-6035) and
upstream-runtime.md §4.9. The trail point is `trail_range` metres from the contact at
`trail_angle` (relative to the contact's heading, or a true bearing with `trail_angle_type =
absolute`; 180 = directly behind). By distance d from ownship to the trail point:

- d > `nm_radius`: close on the trail point moving with the contact, by CPA over 60 s
  (utility 100 x (1 - cpa / d), Reflector pieces of 3x2 grid points);
- `radius` < d <= `nm_radius`: head for the point `nm_radius` ahead of the trail point along the
  contact's heading (course ZAIC 30/150/50), at the contact's speed scaled by
  (1 - 0.5 x ahead / nm_radius) where `ahead` is how far ownship is ahead of the trail point
  along the contact's heading (slower when ahead, faster when behind; never below 0);
- d <= `radius`: shadow the contact (its heading and speed, course ZAIC 30/150/50, speed
  0.1/2.0/50).

No function beyond `pwt_outer_dist` (0 = always; the manual's `max_range` is refused by today's helm).
"""

from __future__ import annotations

import math
from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ContactBehavior,
    angle180,
    angle360,
    bearing,
    coupled,
    enum_setter,
    ignored_bool,
    ignored_number,
    number_setter,
    peak,
    point_spec,
    project,
    reflected,
)
from ivpc.runtime.behaviors.cpa import CPAProblem, FloatArray, Track
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

PURSUIT_LEG = 60.0  # seconds: today's tolerance of the trail point's CPA


class Trail(ContactBehavior):
    KIND: ClassVar[str] = "BHV_Trail"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_contact_params(time_on_leg=60.0)
        self.trail_range = 50.0
        self.trail_angle = 180.0
        self.relative = True
        self.radius = 5.0
        self.nm_radius = 20.0
        self.pwt_outer_dist = 0.0
        self.accept("trail_range", number_setter("trail_range", self._set_range))
        self.accept("trail_angle", number_setter("trail_angle", self._set_angle))
        self.accept("trail_angle_type", enum_setter("trail_angle_type", ("relative", "absolute"), self._set_type))
        self.accept("radius", number_setter("radius", self._set_radius))
        self.accept("nm_radius", number_setter("nm_radius", self._set_nm_radius))
        self.accept("pwt_outer_dist", number_setter("pwt_outer_dist", self._set_outer))
        self.accept_unmodelled("mod_trail_range", "mod_trail_range_pct", check=ignored_number)
        self.accept_unmodelled("post_trail_dist_on_idle", check=ignored_bool)

    def _set_range(self, value: float) -> None:
        self.trail_range = value

    def _set_angle(self, value: float) -> None:
        self.trail_angle = angle180(value)  # today's helm folds it into (-180, 180]

    def _set_type(self, kind: str) -> None:
        self.relative = kind == "relative"

    def _set_radius(self, value: float) -> None:
        self.radius = value

    def _set_nm_radius(self, value: float) -> None:
        self.nm_radius = value

    def _set_outer(self, value: float) -> None:
        self.pwt_outer_dist = value

    def trail_point(self, contact: Track) -> tuple[float, float]:
        angle = self.trail_angle + (contact.heading if self.relative else 0.0)
        return project(contact.x, contact.y, angle360(angle), self.trail_range)

    def on_run_state(self) -> IvPFunction | None:
        own = self.ownship_track()
        fix = self.resolve_contact()
        if own is None or fix is None:
            return None
        contact = fix.track
        distance_to_contact = math.hypot(own.x - contact.x, own.y - contact.y)
        self.post_bearing_line(own, fix, 1.0)
        if any(limit > 0 and distance_to_contact >= limit for limit in (self.pwt_outer_dist,)):
            return None
        tx, ty = self.trail_point(contact)
        self.post("VIEW_POINT", point_spec(tx, ty, f"{self.name}_trail_pt"))
        distance = math.hypot(own.x - tx, own.y - ty)
        self.post("TRAIL_DISTANCE", round(distance, 1))
        if distance > self.nm_radius:
            return self._pursue(own, Track(tx, ty, contact.heading, contact.speed), distance)
        if distance > self.radius:
            ahead_x, ahead_y = project(tx, ty, contact.heading, self.nm_radius)
            rad = math.radians(contact.heading)
            ahead_by = (own.x - tx) * math.sin(rad) + (own.y - ty) * math.cos(rad)
            speed_wanted = max(contact.speed * (1.0 - 0.5 * ahead_by / self.nm_radius), 0.0)
            course = peak(self.domain, "course", bearing(own.x, own.y, ahead_x, ahead_y), 30.0, 150.0, 50.0,
                          wrap=True)
            speed = peak(self.domain, "speed", speed_wanted, 0.1, 2.0, 50.0)
            return coupled(self, course, speed)
        course = peak(self.domain, "course", contact.heading, 30.0, 150.0, 50.0, wrap=True)
        speed = peak(self.domain, "speed", contact.speed, 0.1, 2.0, 50.0)
        return coupled(self, course, speed)

    def _pursue(self, own: Track, moving_point: Track, distance: float) -> IvPFunction | None:
        problem = CPAProblem(own.x, own.y, moving_point)

        def utility(points: FloatArray) -> FloatArray:
            cpa = problem.cpa(points[:, self.domain.index("course")], points[:, self.domain.index("speed")],
                              PURSUIT_LEG)
            return 100.0 * (1.0 - cpa / max(distance, 1e-9))

        return reflected(self, utility, {"course": 3, "speed": 2}, {"course": 9, "speed": 6}, self.pwt)
