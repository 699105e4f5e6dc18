"""BHV_PeriodicSurface: bring the vehicle up at intervals, wait at the surface for a mark.

Facts from shared/notes/seed-behaviors.md §10.5 (manual §8.5, L4980-5067; Delta L6678-6720) and
upstream-runtime.md §4.10. States and transitions:

- WAITING counts `period` seconds down whatever the run conditions (the clock starts when the
  behavior is created, and again on every mark);
- countdown over: ASCENDING if running, else ASCENDING_BLOCKED (no function) until it runs again;
  conditions failing while ascending also block it;
- ASCENDING: depth 0 and the ascent speed (graded by depth progress) as the function; at the
  surface (depth <= SURFACE_DEPTH) -> AT_SURFACE, which keeps depth 0 and speed 0;
- AT_SURFACE: a mark (a new value of `mark_variable`) or `max_time_at_surface` seconds -> WAITING.
  A mark in any other state also restarts WAITING (a fix is a fix); `acomms_mark_variable` marks
  restart the WAITING countdown only.

Ascent speed with S = ascent_speed (default: the speed when the ascent began), d0 = the depth
then, z = zero_speed_depth and d = the depth now: fullspeed S until d <= z; linear S*(d-z)/(d0-z);
quadratic S*((d-z)/(d0-z))^2; quasi S*((d-z)/(d0-z))^1.5 (the manual names the last two only).
Posts `pending_status_var` (seconds left of WAITING, an integer) and `atsurface_status_var`
(seconds at the surface, 0 elsewhere).
"""

from __future__ import annotations

from typing import ClassVar

from ivpc.runtime.behavior import HelmServices, Value
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    coupled,
    enum_setter,
    number_setter,
    peak,
    typed_setter,
    var_setter,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

SURFACE_DEPTH = 0.5  # metres: "reached the surface" has no threshold in the manual

WAITING = "waiting"
ASCENDING = "ascending"
ASCENDING_BLOCKED = "ascending_blocked"
AT_SURFACE = "at_surface"


class PeriodicSurface(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_PeriodicSurface"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("speed", "depth")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.period = 300.0
        self.mark_variable = "GPS_UPDATE_RECEIVED"
        self.acomms_mark_variable = ""
        self.max_time_at_surface = 300.0
        self.ascent_speed = -1.0
        self.ascent_grade = "linear"
        self.zero_speed_depth = 0.0
        self.pending_var = "PENDING_SURFACE"
        self.at_surface_var = "TIME_AT_SURFACE"
        self.state = WAITING
        self.clock_start: float | None = None
        self.surface_since = 0.0
        self.ascent_start_depth = 0.0
        self.ascent_start_speed = 0.0
        self.last_mark: dict[str, Value | None] = {}
        self.accept("period", number_setter("period", self._set_period))
        self.accept("mark_variable", var_setter("mark_variable", self._set_mark_var))
        self.accept("acomms_mark_variable", typed_setter(self._set_acomms_var))
        self.accept("max_time_at_surface", number_setter("max_time_at_surface", self._set_max_surface))
        self.accept("ascent_speed", typed_setter(self._set_ascent_speed), "speed_to_surface")
        self.accept("ascent_grade", enum_setter("ascent_grade", ("fullspeed", "linear", "quadratic", "quasi"),
                                                self._set_grade))
        self.accept("zero_speed_depth", number_setter("zero_speed_depth", self._set_zero_depth))
        self.accept("pending_status_var", var_setter("pending_status_var", self._set_pending_var),
                    "pending_status_variable")
        self.accept("atsurface_status_var", var_setter("atsurface_status_var", self._set_surface_var),
                    "atsurface_status_variable")

    def _set_period(self, seconds: float) -> None:
        self.period = seconds

    def _set_mark_var(self, name: str) -> None:
        self.mark_variable = name

    def _set_acomms_var(self, mark: object) -> str | None:
        """`VAR, interval, max_time` (the schema's tuple): the variable is the mark; the interval
        and the longest extension are not modelled."""
        if not isinstance(mark, tuple) or not mark:
            return f"`acomms_mark_variable`: {mark!r} is not `VAR, interval, max_time`"
        self.acomms_mark_variable = str(mark[0])
        return None

    def _set_max_surface(self, seconds: float) -> None:
        self.max_time_at_surface = seconds

    def _set_ascent_speed(self, speed: object) -> str | None:
        """A speed >= 0, or `current` (-1 here: the speed the vehicle has when it starts up)."""
        if speed == "current":
            self.ascent_speed = -1.0
        elif isinstance(speed, int | float) and not isinstance(speed, bool):
            self.ascent_speed = float(speed)
        else:
            return f"`ascent_speed`: {speed!r} is not a speed"
        return None

    def _set_grade(self, grade: str) -> None:
        self.ascent_grade = grade

    def _set_zero_depth(self, depth: float) -> None:
        self.zero_speed_depth = depth

    def _set_pending_var(self, name: str) -> None:
        self.pending_var = name

    def _set_surface_var(self, name: str) -> None:
        self.at_surface_var = name

    def info_vars(self) -> tuple[str, ...]:
        extra = (self.acomms_mark_variable,) if self.acomms_mark_variable else ()
        return ("NAV_DEPTH", "NAV_SPEED", self.mark_variable, *extra)

    # --- state machine -------------------------------------------------------------------------

    def _new_mark(self, var: str) -> bool:
        """True when `var` holds a value different from the last one seen (the first value seen
        at creation is the baseline, not a mark)."""
        value: Value | None = self.get_string(var)
        if value is None:
            value = self.get_double(var)
        if var not in self.last_mark:
            self.last_mark[var] = value
            return False
        changed = value is not None and value != self.last_mark[var]
        self.last_mark[var] = value
        return changed

    def _restart(self, now: float) -> None:
        self.state = WAITING
        self.clock_start = now

    def _advance(self, running: bool) -> None:
        now = self.now()
        if self.clock_start is None:
            self.clock_start = now
        mark = self._new_mark(self.mark_variable)
        acomms = bool(self.acomms_mark_variable) and self._new_mark(self.acomms_mark_variable)
        if mark or (acomms and self.state == WAITING):
            self._restart(now)
        if self.state == WAITING and now - self.clock_start >= self.period:
            self.state = ASCENDING_BLOCKED
        if self.state == ASCENDING and not running:
            self.state = ASCENDING_BLOCKED
        if self.state == ASCENDING_BLOCKED and running:
            self.state = ASCENDING
            pose = self.ownship()
            self.ascent_start_depth = pose.depth
            self.ascent_start_speed = pose.speed
        if self.state == ASCENDING and self.ownship().depth <= SURFACE_DEPTH:
            self.state = AT_SURFACE
            self.surface_since = now
        if self.state == AT_SURFACE and now - self.surface_since >= self.max_time_at_surface:
            self._restart(now)
        pending = max(self.period - (now - self.clock_start), 0.0) if self.state == WAITING else 0.0
        self.post_int(self.pending_var, pending)
        self.post_int(self.at_surface_var, now - self.surface_since if self.state == AT_SURFACE else 0.0)

    def ascent_speed_now(self, depth: float) -> float:
        speed = self.ascent_speed if self.ascent_speed >= 0 else self.ascent_start_speed
        z = self.zero_speed_depth
        if depth <= z:
            return 0.0
        if self.ascent_grade == "fullspeed" or self.ascent_start_depth <= z:
            return speed
        share = min(max((depth - z) / (self.ascent_start_depth - z), 0.0), 1.0)
        exponent = {"linear": 1.0, "quadratic": 2.0, "quasi": 1.5}[self.ascent_grade]
        return float(speed * share ** exponent)

    def on_helm_start(self) -> None:
        self.clock_start = self.now()
        self._new_mark(self.mark_variable)

    def on_idle_state(self) -> None:
        self._advance(running=False)

    def on_run_state(self) -> IvPFunction | None:
        self._advance(running=True)
        if self.state not in (ASCENDING, AT_SURFACE):
            return None
        desired = 0.0 if self.state == AT_SURFACE else self.ascent_speed_now(self.ownship().depth)
        speed = peak(self.domain, "speed", desired, 0.0, 0.0 if desired == 0 else 0.5)
        depth = peak(self.domain, "depth", 0.0, 0.0, 0.0)
        return coupled(self, speed, depth)
