"""BHV_AvoidCollision: penalise (course, speed) candidates whose CPA to the contact is small.

Facts from shared/notes/seed-behaviors.md §11.3 (manual §9.2, L5701-5841; Berta L7281-7390) and
upstream-runtime.md §4.6. For every candidate the CPA over a leg of `time_on_leg` seconds (cpa.py)
is mapped to a utility: 0 below the collision distance (`min_util_cpa_dist`, or half the current
range when the contact is already that close), 100 above `max_util_cpa_dist`, and 25 + 75 x the
fraction in between. The Reflector turns it into pieces of 3x3 grid points (today's build_info).

Weight: priority x grade(pct) with pct = (outer - range) / (outer - inner), 0 at or beyond
`pwt_outer_dist`. Today's helm does not cap pct at 1 inside `pwt_inner_dist` (so the weight
exceeds the priority there); that is reproduced. A zero weight means no function (running, not
active). Beyond 1.1 x `completed_dist` the behavior completes (endflags; it then dies). Defaults
are today's: pwt_grade quasi, time_on_leg 120 s, extrapolate true.
Posts RANGE_AVD, CLOSING_SPD_AVD and, with `bearing_lines`, a coloured bearing line.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ContactBehavior,
    CpaRangePairs,
    Grade,
    enum_setter,
    graded,
    ignored_bool,
    ignored_number,
    number_setter,
    reflected,
)
from ivpc.runtime.behaviors.cpa import CPAProblem, FloatArray, closing_speed
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

COMPLETION_MARGIN = 1.1  # today's helm completes at range >= 1.1 * completed_dist


def cpa_utility(cpa: FloatArray, collision: float, all_clear: float) -> FloatArray:
    """0 below `collision`, 100 above `all_clear`, 25..100 linearly in between."""
    span = max(all_clear - collision, 1e-9)
    between = 25.0 + 75.0 * (cpa - collision) / span
    return np.where(cpa < collision, 0.0, np.where(cpa > all_clear, 100.0, between))


class AvoidCollision(CpaRangePairs, ContactBehavior):
    KIND: ClassVar[str] = "BHV_AvoidCollision"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_contact_params(time_on_leg=120.0)
        self.pwt_outer_dist = 200.0
        self.pwt_inner_dist = 50.0
        self.pwt_grade: Grade = "quasi"
        self.completed_dist = 500.0
        self.min_util_cpa_dist = 10.0
        self.max_util_cpa_dist = 75.0
        self.relevance = 0.0
        self.accept("pwt_outer_dist", number_setter("pwt_outer_dist", self._set_outer))
        self.accept("pwt_inner_dist", number_setter("pwt_inner_dist", self._set_inner))
        self.accept("pwt_grade", enum_setter("pwt_grade", ("linear", "quadratic", "quasi"), self._set_grade))
        self.accept("completed_dist", number_setter("completed_dist", self._set_completed))
        self.accept("min_util_cpa_dist", number_setter("min_util_cpa_dist", self._set_min_util))
        self.accept("max_util_cpa_dist", number_setter("max_util_cpa_dist", self._set_max_util))
        # Options of today's helm that change nothing modelled here.
        self.accept_unmodelled("use_refinery", "can_disable", "check_plateaus", "check_validity", "verbose",
                               check=ignored_bool)
        self.accept_unmodelled("pcheck_thresh", "roc_max_dampen", "roc_max_heighten", "collision_depth",
                               check=ignored_number)

    def _set_grade(self, grade: str) -> None:
        self.pwt_grade = "quadratic" if grade == "quadratic" else "quasi" if grade == "quasi" else "linear"

    def _set_completed(self, value: float) -> None:
        self.completed_dist = value

    def relevance_at(self, distance: float) -> float:
        """The share of the priority at this range (today's: not capped at 1 inside inner)."""
        if distance >= self.pwt_outer_dist:
            return 0.0
        span = self.pwt_outer_dist - self.pwt_inner_dist
        pct = 1.0 if span <= 0 else (self.pwt_outer_dist - distance) / span
        return graded(pct, self.pwt_grade)

    def on_run_state(self) -> IvPFunction | None:
        own = self.ownship_track()
        fix = self.resolve_contact()
        if own is None or fix is None:
            return None
        problem = CPAProblem(own.x, own.y, fix.track)
        distance = problem.range
        self.post("RANGE_AVD", round(distance, 2))
        self.post("CLOSING_SPD_AVD", round(closing_speed(own, fix.track), 2))
        if distance >= COMPLETION_MARGIN * self.completed_dist:
            self.set_complete()
            return None
        self.relevance = self.relevance_at(distance)
        self.post_bearing_line(own, fix, self.relevance)
        if self.relevance <= 0.0:
            return None
        collision = self.min_util_cpa_dist if distance > self.min_util_cpa_dist else distance / 2.0
        all_clear = max(self.max_util_cpa_dist, collision)
        leg = self.time_on_leg

        def utility(points: FloatArray) -> FloatArray:
            course = points[:, self.domain.index("course")]
            speed = points[:, self.domain.index("speed")]
            return cpa_utility(problem.cpa(course, speed, leg), collision, all_clear)

        return reflected(self, utility, {"course": 3, "speed": 3}, {"course": 9, "speed": 6},
                         self.pwt * self.relevance)

