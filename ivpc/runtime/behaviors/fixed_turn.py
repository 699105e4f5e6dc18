"""BHV_FixedTurn: turn through a fixed change of heading (or a schedule of turns), then complete.

Facts from today's source (BHV_FixedTurn, FixedTurn, FixedTurnSet; read, not copied):

- states `stem` -> (`delay` for `turn_delay` seconds, holding the heading) -> `turning`; while
  turning it asks for the current heading plus or minus `mod_hdg` (towards the turn's side) at the
  turn's speed (`auto`: the speed the turn started with), ZAIC_SPD low utility 85, coupled 50/50;
- it sums the heading changes towards the turn's side (changes the other way count against it);
  at `fix_turn` degrees, or after `timeout` seconds, it posts FT_REPORT (speed, mod_hdg, average
  rudder, and from the positions at opposite headings the average/min/max turn radius), draws
  the radius segments, completes (endflags), posts the scheduled turn's `flag=`s and moves to the
  next turn of the schedule (`schedule_repeat` starts it over); perpetual, it starts over;
- a scheduled turn's `spd`, `mhdg`, `fhdg`, `timeout` (> 0) and `tdir` (not `auto`) win over the
  defaults; past the end of the schedule the defaults apply.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from ivpc.ir.condition import atof, is_number
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import (
    ParamTableMixin,
    bool_setter,
    enum_setter,
    fmt,
    number_setter,
    text_setter,
    typed_setter,
)
from ivpc.runtime.behaviors._nav import Odometer, course_speed, expand, fresh_nav
from ivpc.runtime.behaviors._turns import Point, angle360, angle_diff
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction


@dataclass
class Turn:
    """One turn of the schedule; -1 (or `auto`) defers to the behavior's defaults."""

    spd: float = -1.0
    mhdg: float = -1.0
    fhdg: float = -1.0
    timeout: float = -1.0
    tdir: str = "auto"
    key: str = ""
    flags: list[tuple[str, str]] = field(default_factory=list)

    def apply(self, fields: dict[str, object], flags: tuple[tuple[str, str], ...]) -> bool:
        key = str(fields.get("key", ""))
        if key and self.key and key != self.key:
            return False
        for name in ("spd", "mhdg", "fhdg", "timeout"):
            value = fields.get(name)
            if isinstance(value, float):
                setattr(self, name, value)
        tdir = fields.get("tdir")
        if isinstance(tdir, str) and tdir:
            self.tdir = tdir
        self.key = key or self.key
        self.flags.extend(flags)
        return True


NULL_TURN = Turn()


class FixedTurn(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_FixedTurn"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.fix_turn = 0.0
        self.mod_hdg = 20.0
        self.port_turn = True
        self.timeout = -1.0
        self.cruise_speed = 1.0
        self.turn_delay = -1.0
        self.stale_after = 5.0
        self.turns: list[Turn] = []
        self.turn_index = 0
        self.schedule_repeat = False
        self.odometer = Odometer()
        self.radial_labels: list[str] = []
        self.last_turn_radius = -1.0
        self.delay_start = -1.0
        self.reset_state()
        self.accept("fix_turn", number_setter("fix_turn", self._set_fix))
        self.accept("mod_hdg", number_setter("mod_hdg", self._set_mod))
        self.accept("turn_dir", enum_setter("turn_dir", ("port", "star", "starboard", "toggle"), self._set_dir))
        self.accept("speed", typed_setter(self._set_speed))
        self.accept("timeout", number_setter("timeout", self._set_timeout))
        self.accept("turn_delay", number_setter("turn_delay", self._set_delay))
        self.accept("turn_spec", typed_setter(self._add_turn_spec))
        self.accept("schedule_repeat", bool_setter("schedule_repeat", self._set_repeat, lambda: self.schedule_repeat))
        self.accept("stale_nav_thresh", number_setter("stale_nav_thresh", self._set_stale))
        self.accept("radius_rep_var", text_setter("radius_rep_var", lambda _name: None))
        self.accept("visual_hints", text_setter("visual_hints", lambda _hints: None))

    # --- setters -------------------------------------------------------------------------------

    def _set_fix(self, degrees: float) -> None:
        self.fix_turn = degrees

    def _set_mod(self, degrees: float) -> None:
        self.mod_hdg = degrees

    def _set_dir(self, word: str) -> None:
        self.port_turn = (not self.port_turn) if word == "toggle" else word == "port"

    def _set_speed(self, typed: object) -> str | None:
        self.cruise_speed = -1.0 if typed == "auto" else float(typed) if isinstance(typed, int | float) else 1.0
        return None

    def _set_timeout(self, seconds: float) -> None:
        self.timeout = seconds

    def _set_delay(self, seconds: float) -> None:
        self.turn_delay = seconds

    def _set_repeat(self, flag: bool) -> None:
        self.schedule_repeat = flag

    def _set_stale(self, seconds: float) -> None:
        self.stale_after = seconds

    def _add_turn_spec(self, typed: object) -> str | None:
        if not isinstance(typed, tuple):
            return "`turn_spec`: not a turn"
        clear, fields, flags = typed
        if clear:
            self.turns, self.turn_index = [], 0
        if fields is None:
            return None
        turn = Turn()
        turn.apply(fields, flags)
        if turn.key and any(existing.apply(fields, flags) for existing in self.turns):
            return None
        self.turns.append(turn)
        return None

    # --- the current turn ------------------------------------------------------------------------

    @property
    def turn(self) -> Turn:
        return self.turns[self.turn_index] if self.turn_index < len(self.turns) else NULL_TURN

    def turn_speed(self) -> float:
        speed = self.stem_speed if self.cruise_speed < 0 else self.cruise_speed
        return self.turn.spd if self.turn.spd > 0 else speed

    def turn_mod_hdg(self) -> float:
        if self.state == "delay":
            return 0.0
        return self.turn.mhdg if self.turn.mhdg > 0 else self.mod_hdg

    def turn_fix(self) -> float:
        return self.turn.fhdg if self.turn.fhdg > 0 else self.fix_turn

    def turn_dir(self) -> str:
        return self.turn.tdir if self.turn.tdir != "auto" else ("port" if self.port_turn else "star")

    def turn_timeout(self) -> float:
        return self.turn.timeout if self.turn.timeout > 0 else self.timeout

    # --- state ---------------------------------------------------------------------------------

    def reset_state(self) -> None:
        self.state = "stem"
        self.odometer.reset()
        self.heading_before = 0.0
        self.stem_speed = 0.0
        self.turned = 0.0
        self.rudder = 0.0
        self.marks: list[Point | None] = [None] * 360
        self.rudders: list[float] = []
        self.last_turn_radius = -1.0

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_SPEED", "NAV_HEADING", "DESIRED_RUDDER", "DESIRED_RUDDERX")

    def on_idle_to_run_state(self) -> None:
        self.state = "stem"

    def on_run_to_idle_state(self) -> None:
        self.state = "stem"

    def on_run_state(self) -> IvPFunction | None:
        nav = fresh_nav(self, self.stale_after)
        if nav is None:
            return None
        x, y, heading, speed = nav
        for var in ("DESIRED_RUDDER", "DESIRED_RUDDERX"):
            rudder = self.get_double(var)
            if rudder is not None:
                self.rudder = rudder
                break
        self.odometer.update(x, y)
        self.odometer.update_time(self.now())
        timeout = self.turn_timeout()
        timed_out = timeout > 0 and self.odometer.elapsed > timeout
        if self._new_heading(x, y, heading, speed) or timed_out:
            self._report()
            self.set_complete()
            for var, value in self.turn.flags:
                self.post(var, _auto(self.expand_macros(value)), repeatable=True)
            self.turn_index += 1
            if self.schedule_repeat and self.turn_index >= len(self.turns):
                self.turn_index = 0
            if self.perpetual:
                self.reset_state()
            return None
        summit = angle360(heading - self.turn_mod_hdg() if self.turn_dir() == "port" else heading + self.turn_mod_hdg())
        return course_speed(self, summit, self.turn_speed(), low_util=85.0)

    def _new_heading(self, x: float, y: float, heading: float, speed: float) -> bool:
        """Count the heading change of this iteration; True when the turn is done."""
        now = self.now()
        if self.state == "stem" and self.turn_delay > 0:
            self.state, self.delay_start = "delay", now
            return False
        if self.state == "delay" and now - self.delay_start < self.turn_delay:
            return False
        if self.state in ("stem", "delay"):
            self.state = "turning"
            self.heading_before, self.stem_speed = heading, speed
            self.turned = 0.0
            self.odometer.reset(now)
            self._clear_visuals()
        change = angle_diff(self.heading_before, heading)
        if change > 0:
            towards_port = not (heading > self.heading_before or self.heading_before - heading > 180)
            if towards_port != (self.turn_dir() == "port"):
                change = -change
            self.turned += change
            index = int(angle360(self.turned))
            if 0 <= index < 360:
                mark = self.marks[index]
                self.marks[index] = (x, y) if mark is None else ((mark[0] + x) / 2, (mark[1] + y) / 2)
            self.rudders.insert(0, self.rudder)
        self.heading_before = heading
        if self.turned < self.turn_fix():
            return False
        self.state = "stem"
        return True

    def _report(self) -> None:
        radii: list[float] = []
        for i in range(180):
            a, b = self.marks[i], self.marks[i + 180]
            if a is None or b is None:
                continue
            radii.append(math.hypot(a[0] - b[0], a[1] - b[1]) / 2)
            label = f"{self.vehicle_name()}ft{len(radii) - 1}"
            self.radial_labels.append(label)
            self.post("VIEW_SEGLIST", f"pts={{{fmt(a[0])},{fmt(a[1])}:{fmt(b[0])},{fmt(b[1])}}},label={label},"
                                      "label_color=off,edge_color=gray70,vertex_color=light_green,vertex_size=5,"
                                      "duration=60")
        rudder = sum(self.rudders) / len(self.rudders) if self.rudders else 0.0
        text = f"spd={fmt(self.turn_speed(), 5)},mod_hdg={fmt(self.turn_mod_hdg(), 5)},rudder_avg={fmt(rudder, 1)}"
        if sum(radii) > 0:
            average = sum(radii) / len(radii)
            self.last_turn_radius = average
            text += f",avg_rad={fmt(average)},min_rad={fmt(min(radii))},max_rad={fmt(max(radii))}"
        self.post("FT_REPORT", text)

    def _clear_visuals(self) -> None:
        for label in self.radial_labels:
            self.post("VIEW_SEGLIST", f"label={label},active=false")
        self.radial_labels = []

    def expand_macros(self, text: str) -> str:
        return expand(text, self, {"TURN_DIST": round(self.odometer.total, 1), "TURN_TIME": self.odometer.elapsed,
                                   "TURN_RAD": self.last_turn_radius})


def _auto(text: str) -> str | float:
    """A flag value as the helm posts it: a plain number as a double, anything else as a string."""
    return atof(text) if is_number(text) else text
