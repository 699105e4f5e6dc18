"""BHV_Shadow: match the contact's course and speed.

Facts from shared/notes/seed-behaviors.md §11.5 (manual §9.4, L5914-5962) and
upstream-runtime.md §4.8: a course ZAIC_PEAK at the contact's heading (`heading_peakwidth` 20,
`heading_basewidth` 160, summitdelta 50, wrapping) coupled 50/50 with a speed ZAIC_PEAK at its
speed (`speed_peakwidth` 0.1, `speed_basewidth` 2.0, summitdelta 10). No function when the contact
is beyond `pwt_outer_dist` (0 = always active; the manual's `max_range` is refused by today's helm).
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ContactBehavior, coupled, number_setter, peak
from ivpc.runtime.behaviors.cpa import CPAProblem
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


class Shadow(ContactBehavior):
    KIND: ClassVar[str] = "BHV_Shadow"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_contact_params(time_on_leg=60.0)
        self.pwt_outer_dist = 0.0
        self.heading_peakwidth = 20.0
        self.heading_basewidth = 160.0
        self.speed_peakwidth = 0.1
        self.speed_basewidth = 2.0
        self.accept("pwt_outer_dist", number_setter("pwt_outer_dist", self._set_outer))
        self.accept("heading_peakwidth", number_setter("heading_peakwidth", self._set_hpw), "hdg_peakwidth")
        self.accept("heading_basewidth", number_setter("heading_basewidth", self._set_hbw), "hdg_basewidth")
        self.accept("speed_peakwidth", number_setter("speed_peakwidth", self._set_spw), "spd_peakwidth")
        self.accept("speed_basewidth", number_setter("speed_basewidth", self._set_sbw), "spd_basewidth")

    def _set_outer(self, value: float) -> None:
        self.pwt_outer_dist = value

    def _set_hpw(self, value: float) -> None:
        self.heading_peakwidth = value

    def _set_hbw(self, value: float) -> None:
        self.heading_basewidth = value

    def _set_spw(self, value: float) -> None:
        self.speed_peakwidth = value

    def _set_sbw(self, value: float) -> None:
        self.speed_basewidth = value

    def in_range(self, distance: float) -> bool:
        return all(limit <= 0 or distance < limit for limit in (self.pwt_outer_dist,))

    def on_run_state(self) -> IvPFunction | None:
        own = self.ownship_track()
        fix = self.resolve_contact()
        if own is None or fix is None:
            return None
        distance = CPAProblem(own.x, own.y, fix.track).range
        self.post_bearing_line(own, fix, 1.0)
        if not self.in_range(distance):
            return None
        course = peak(self.domain, "course", fix.track.heading, self.heading_peakwidth, self.heading_basewidth,
                      50.0, wrap=True)
        speed = peak(self.domain, "speed", fix.track.speed, self.speed_peakwidth, self.speed_basewidth, 10.0)
        return coupled(self, course, speed)
