"""BHV_CutRange: close the range to a contact.

Facts from shared/notes/seed-behaviors.md §11.4 (manual §9.3, L5842-5913) and
upstream-runtime.md §4.7. Utility of a candidate (course h, speed v), with p = patience / 100:

    (1 - p) * nroc + p * metric
    nroc   = 100 * (roc - min_roc) / (max_roc - min_roc), roc = v cos(h - bearing to contact)
             + the contact's speed toward ownship; min/max over all headings at the top speed
    metric = 100 * (1 - cpa / range), the CPA over `time_on_leg` seconds

so patience 0 steers straight at the contact and 100 at the point of closest approach on its
projected track. Weight: 0 inside the inner distance, full priority beyond the outer, linear in
between (`pwt_inner_dist` / `pwt_outer_dist`; the manual's `dist_priority_interval` is refused by
today's helm). At or beyond `giveup_range` (> 0) there is no function. Today's helm never produces a function with
the default give_up_range 0 (a bug: `in_pursuit` is only set when it is > 0); here 0 means never
give up, as the manual says. Pieces of 2x3 grid points (today's build_info).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ivpc.ir import values
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    NONNEG,
    ContactBehavior,
    bearing,
    flag_setter,
    number_setter,
    reflected,
)
from ivpc.runtime.behaviors.cpa import CPAProblem, FloatArray
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


def _interval(text: str) -> values.ParseResult[tuple[float, float]]:
    return values.parse_number_pair(text, ordered=True, allowed=NONNEG)


def pursuit_utility(problem: CPAProblem, own_x: float, own_y: float, top_speed: float, patience: float,
                    leg: float, headings: FloatArray, speeds: FloatArray) -> FloatArray:
    """The CutRange utility of each (heading, speed) candidate (see the module doc)."""
    contact = problem.contact
    to_contact = bearing(own_x, own_y, contact.x, contact.y)
    to_own = bearing(contact.x, contact.y, own_x, own_y)
    contact_toward = contact.speed * math.cos(math.radians(contact.heading - to_own))
    roc = speeds * np.cos(np.radians(headings - to_contact)) + contact_toward
    max_roc = top_speed + contact_toward
    min_roc = -top_speed + contact_toward
    nroc = 100.0 * (roc - min_roc) / max(max_roc - min_roc, 1e-9)
    share = patience / 100.0
    if share <= 0.0:
        return nroc
    distance = max(problem.range, 1e-9)
    metric = 100.0 * (1.0 - problem.cpa(headings, speeds, leg) / distance)
    return (1.0 - share) * nroc + share * metric


class CutRange(ContactBehavior):
    KIND: ClassVar[str] = "BHV_CutRange"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_contact_params(time_on_leg=15.0)
        self.inner = 0.0
        self.outer = 0.0
        self.give_up_range = 0.0
        self.patience = 0.0
        self.max_patience = 85.0
        self.accept("pwt_inner_dist", number_setter("pwt_inner_dist", self._set_inner))
        self.accept("pwt_outer_dist", number_setter("pwt_outer_dist", self._set_outer))
        self.accept("giveup_range", number_setter("giveup_range", self._set_give_up), "giveup_dist")
        self.accept("patience", number_setter("patience", self._set_patience))
        self.accept("max_patience", number_setter("max_patience", self._set_max_patience))
        self.accept("giveupflag", flag_setter("giveupflag"))
        self.accept("pursueflag", flag_setter("pursueflag"))
        self.pursuing = False

    def _set_inner(self, value: float) -> None:
        self.inner = value
        self.outer = max(self.outer, value)  # today's helm moves the other end of the pair

    def _set_outer(self, value: float) -> None:
        self.outer = value
        self.inner = min(self.inner, value)

    def _set_give_up(self, value: float) -> None:
        self.give_up_range = value

    def _set_patience(self, value: float) -> None:
        self.patience = value

    def _set_max_patience(self, value: float) -> None:
        self.max_patience = value

    def relevance_at(self, distance: float) -> float:
        if distance >= self.outer:
            return 1.0
        if distance <= self.inner:
            return 0.0
        return (distance - self.inner) / (self.outer - self.inner)

    def on_run_state(self) -> IvPFunction | None:
        own = self.ownship_track()
        fix = self.resolve_contact()
        if own is None or fix is None:
            return None
        problem = CPAProblem(own.x, own.y, fix.track)
        distance = problem.range
        self.post_bearing_line(own, fix, 1.0)
        pursuing = self.give_up_range <= 0 or distance < self.give_up_range
        if pursuing != self.pursuing:
            self.post_flags("pursueflag" if pursuing else "giveupflag")
            self.pursuing = pursuing
        relevance = self.relevance_at(distance)
        if not pursuing or relevance <= 0.0:
            return None
        speed_var = self.domain.vars[self.domain.index("speed")]
        patience = min(self.patience, self.max_patience)
        leg = self.time_on_leg

        def utility(points: FloatArray) -> FloatArray:
            return pursuit_utility(problem, own.x, own.y, speed_var.high, patience, leg,
                                   points[:, self.domain.index("course")], points[:, self.domain.index("speed")])

        return reflected(self, utility, {"course": 2, "speed": 3}, {"course": 8, "speed": 6}, self.pwt * relevance)

