"""BHV_Convoy: follow a contact through the marks its track leaves.

Facts from today's source (lib_behaviors-marine/BHV_Convoy.cpp, read, not copied):

* Every running iteration the contact's position becomes a new **mark** when it is more than
  `inter_mark_range` from the newest one; the oldest mark is dropped while the marks' total length
  exceeds `max_mark_range`. Ownship steers for the oldest mark; a mark closer than `radius` is
  reached and dropped (and the next one taken). With no mark left the behavior builds no function.
* **Speed**: 0 inside `rng_estop` of the contact; else `cruise_speed` when set; else the contact's
  average speed over the last 2 s, times `spd_faster` beyond `rng_lagging`, times `spd_slower`
  inside `rng_tgating`, as it is in between.
* **Function**: a course ZAIC_PEAK toward the mark (peak 0, base 180, summit delta 50) plus a
  lesser one for the present heading (peak 30, base 180, delta 5, max 20), summed; a speed
  ZAIC_PEAK on the set speed (peak half of it, base 1.6, delta 20); coupled 50/50.
* With `rng_safety` (the default) the ranges are spaced (`rng_estop` >= 5, `rng_tgating` >=
  `rng_estop` + 10, `rng_lagging` >= `rng_tgating` + 10) and `cruise_speed` capped at `spd_max`,
  each with its BHV_WARNING.
* **Posts** every running iteration: TLEN (marks' length), QLEN (marks), MXRNG, AVG2 and AVG5
  (the contact's 2 s and 5 s average speeds), WPTX and WPTY (the mark steered for); a VIEW_POINT per
  mark (`<vehicle>_<contact>_<id>`), made inactive when the mark goes or the behavior leaves the
  running state.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from typing import ClassVar

from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import bool_setter, coupled, number_setter, peak
from ivpc.runtime.behaviors._contact import TodaysContactBehavior, fmt_x
from ivpc.runtime.behaviors.cpx import rel_ang
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction
from ivpc.runtime.zaic import PeakComponent
from ivpc.schemas.bhv.convoy import CRUISE_WARNING, SAFETY_WARNING, safety_ranges


class Convoy(TodaysContactBehavior):
    KIND: ClassVar[str] = "BHV_Convoy"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.init_todays_contact(time_on_leg=60.0)
        self.radius, self.nm_radius = 5.0, 20.0
        self.cruise_speed = -1.0
        self.spd_max, self.spd_faster, self.spd_slower = 2.0, 1.5, 0.5
        self.inter_mark_range, self.max_mark_range = 10.0, 150.0
        self.marks_up_bound = 200
        self.rng_estop, self.rng_tgating, self.rng_lagging = 15.0, 30.0, 70.0
        self.rng_safety = True
        # (x, y, id), newest first; the contact's speeds (time, speed), newest first.
        self.marks: deque[tuple[float, float, int]] = deque()
        self.speeds: deque[tuple[float, float]] = deque()
        self.next_id = 0
        self.total_length = 0.0
        self.avg2 = self.avg5 = 0.0
        self.wptx = self.wpty = 0.0
        self.set_speed = 0.0
        self._startup_warnings: list[str] = []
        for name, attr in (("radius", "radius"), ("nm_radius", "nm_radius"), ("max_mark_range", "max_mark_range"),
                           ("inter_mark_range", "inter_mark_range"), ("cruise_speed", "cruise_speed"),
                           ("spd_max", "spd_max"), ("spd_slower", "spd_slower"), ("spd_faster", "spd_faster")):
            self.accept(name, number_setter(name, self._assign(attr)))
        for name, attr, alias in (("rng_estop", "rng_estop", "range_estop"),
                                  ("rng_tgating", "rng_tgating", "range_tailgating"),
                                  ("rng_lagging", "rng_lagging", "range_lagging")):
            self.accept(name, number_setter(name, self._assign(attr)), alias)
        self.accept("rng_safety", bool_setter("rng_safety", self._set_safety, lambda: self.rng_safety))

    def _assign(self, attr: str) -> Callable[[float], None]:
        def assign(value: float) -> None:
            setattr(self, attr, value)
        return assign

    def _set_safety(self, flag: bool) -> None:
        self.rng_safety = flag

    def check_params(self) -> str | None:
        """onSetParamComplete: the marks' id bound, and the safety adjustments."""
        if self.inter_mark_range > 0:
            self.marks_up_bound = int(self.max_mark_range / self.inter_mark_range + 1)
        if self.rng_safety:
            self.rng_estop, self.rng_tgating, self.rng_lagging, moved = safety_ranges(
                self.rng_estop, self.rng_tgating, self.rng_lagging)
            if moved:
                self._startup_warnings.append(SAFETY_WARNING)
            if self.cruise_speed > self.spd_max:
                self.cruise_speed = self.spd_max
                self._startup_warnings.append(CRUISE_WARNING)
        return None

    def on_helm_start(self) -> None:
        for message in self._startup_warnings:
            self.warn(message)
        self._startup_warnings.clear()

    # --- marks ----------------------------------------------------------------------------------

    def _mark_label(self, mark_id: int) -> str:
        return f"{self.vehicle_name()}_{self.contact_name}_{mark_id}"

    def _push(self, x: float, y: float) -> None:
        if self.marks:
            self.total_length += math.hypot(x - self.marks[0][0], y - self.marks[0][1])
        self.marks.appendleft((x, y, self.next_id))
        self.post("VIEW_POINT", f"x={fmt_x(x, 2)},y={fmt_x(y, 2)},label={self._mark_label(self.next_id)},"
                                f"label_color=invisible,vertex_color=white")
        self.next_id = 0 if self.next_id + 1 > self.marks_up_bound else self.next_id + 1

    def _pop(self) -> None:
        x, y, mark_id = self.marks.pop()
        self.post("VIEW_POINT", f"x=0,y=0,active=false,label={self._mark_label(mark_id)}")
        if self.marks:
            self.total_length -= math.hypot(self.marks[-1][0] - x, self.marks[-1][1] - y)

    def _speed_averages(self, now: float) -> None:
        self.speeds.appendleft((now, self.cnv))
        while self.speeds and now - self.speeds[-1][0] > 5:
            self.speeds.pop()
        if self.speeds:
            self.avg5 = sum(v for _, v in self.speeds) / len(self.speeds)
        recent = [v for t, v in self.speeds if now - t <= 2]
        if recent:
            self.avg2 = sum(recent) / len(recent)

    # --- life cycle -----------------------------------------------------------------------------

    def on_run_state(self) -> IvPFunction | None:
        if not self.update_platform():
            return None
        self.post("TLEN", self.total_length)
        self.post("QLEN", float(len(self.marks)))
        self.post("MXRNG", self.max_mark_range)
        self._speed_averages(self.now())
        self.post("AVG2", self.avg2)
        self.post("AVG5", self.avg5)
        if not self.marks or math.hypot(self.cnx - self.marks[0][0], self.cny - self.marks[0][1]) > self.inter_mark_range:
            self._push(self.cnx, self.cny)
        if self.marks and self.total_length > self.max_mark_range:
            self._pop()
        active = False
        while self.marks:
            self.wptx, self.wpty = self.marks[-1][0], self.marks[-1][1]
            if math.hypot(self.osx - self.wptx, self.osy - self.wpty) < self.radius:
                self._pop()
                continue
            active = True
            break
        self.post("WPTX", self.wptx)
        self.post("WPTY", self.wpty)
        if not active:
            return None
        self.set_speed = self.updated_speed()
        return self.build_function()

    def updated_speed(self) -> float:
        if self.contact_range < self.rng_estop:
            return 0.0
        if self.cruise_speed > 0:
            return self.cruise_speed
        if self.contact_range > self.rng_lagging:
            return self.avg2 * self.spd_faster
        if self.contact_range > self.rng_tgating:
            return self.avg2
        return self.avg2 * self.spd_slower

    def build_function(self) -> IvPFunction | None:
        speed = peak(self.domain, "speed", self.set_speed, self.set_speed / 2, 1.6, 20)
        toward = rel_ang(self.osx, self.osy, self.wptx, self.wpty)
        course = peak(self.domain, "course", toward, 0, 180, 50, wrap=True,
                      extra=(PeakComponent(self.osh, 30, 180, 5, 0, 20),), combine="sum")
        return coupled(self, course, speed)

    def on_run_to_idle_state(self) -> None:
        for _, _, mark_id in self.marks:
            self.post("VIEW_POINT", f"x=0,y=0,active=false,label={self._mark_label(mark_id)}")
        self.marks.clear()
        self.total_length = 0.0
