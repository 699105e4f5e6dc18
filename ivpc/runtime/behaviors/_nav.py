"""What today's ZigZag, FixedTurn and LegRun share: fresh ownship readings, an odometer, their
course/speed objective function and macro expansion (facts from today's source, read, not copied).

- `fresh_nav`: NAV_X/NAV_Y, NAV_HEADING and NAV_SPEED must be known and not older than the
  behavior's staleness limit, else a BHV_ERROR ("ownship NAV_X/Y not found or stale." ...);
- `course_speed`: a ZAIC_SPD over speed (summit, 0.1, summit + 0.4, `low_util`, 20) coupled with a
  ZAIC_PEAK over course (summit at the heading asked for, base width 180, wrapping), the course
  part weighted `course_pct` percent;
- `Odometer`: distance travelled and time elapsed since a reset (lib_mbutil's Odometer).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ivpc.runtime.behavior import Behavior
from ivpc.runtime.behaviors._common import coupled, fmt, peak
from ivpc.runtime.ivpfunction import IvPFunction
from ivpc.runtime.zaic import zaic_spd

NAV_FAILURES = (("NAV_Y", "ownship NAV_X/Y not found or stale."), ("NAV_HEADING", "ownship NAV_HEADING not found or stale."),
                ("NAV_SPEED", "ownship NAV_SPEED not found or stale."))


def fresh_nav(behavior: Behavior, stale_after: float) -> tuple[float, float, float, float] | None:
    """(x, y, heading, speed), or None after a BHV_ERROR when one is unknown or stale. As today's
    code does, only NAV_Y's presence is tested for the position (NAV_X is read as 0 when absent)."""
    for var, message in NAV_FAILURES:
        age = behavior.time_since(var)
        stale_x = var == "NAV_Y" and (behavior.time_since("NAV_X") or 0.0) > stale_after
        if behavior.get_double(var) is None or age is None or age > stale_after or stale_x:
            behavior.error(message)
            return None
    return (behavior.get_double("NAV_X") or 0.0, behavior.get_double("NAV_Y") or 0.0,
            behavior.get_double("NAV_HEADING") or 0.0, behavior.get_double("NAV_SPEED") or 0.0)


def course_speed(behavior: Behavior, heading: float, speed: float, *, low_util: float,
                 course_pct: float = 50.0) -> IvPFunction | None:
    course = peak(behavior.domain, "course", heading, 0.0, 180.0, 0.0, wrap=True)
    speed_fn = zaic_spd(behavior.domain, "speed", speed, 0.1, speed + 0.4, low_util, 20.0)
    return coupled(behavior, course, speed_fn, course_pct, 100.0 - course_pct)


class Odometer:
    """Distance since the last reset (not while paused) and time since the first update."""

    def __init__(self) -> None:
        self.paused = False
        self.reset()

    def reset(self, utc: float = 0.0) -> None:
        self.previous: tuple[float, float] | None = None
        self.total = 0.0
        self.start = self.current = utc

    def update(self, x: float, y: float) -> None:
        if self.previous is not None and not self.paused:
            self.total += math.hypot(x - self.previous[0], y - self.previous[1])
        self.previous = (x, y)

    def update_time(self, utc: float) -> None:
        if self.start == 0:
            self.start = utc
        self.current = utc

    @property
    def elapsed(self) -> float:
        return self.current - self.start


def expand(text: str, behavior: Behavior, values: Mapping[str, str | float | int]) -> str:
    """`$[MACRO]` (and `$(MACRO)`) replaced: the behavior's own `values` (floats with up to 3
    decimals, trailing zeros dropped), then the general ones (OWNSHIP, BHVNAME, NAME, PWT)."""
    if "$" not in text:
        return text
    general: dict[str, str | float | int] = {"OWNSHIP": behavior.vehicle_name(), "BHVNAME": behavior.name,
                                             "NAME": behavior.name, "BHVTYPE": behavior.KIND, "PWT": behavior.pwt}
    for macro, value in (*values.items(), *general.items()):
        shown = fmt(value, 3) if isinstance(value, float) else str(value)
        text = text.replace(f"$[{macro}]", shown).replace(f"$({macro})", shown)
    return text
