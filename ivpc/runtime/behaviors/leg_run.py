"""BHV_LegRun: run a leg back and forth between p1 and p2, turning at each end.

Facts from today's source (BHV_LegRun, LegRun, WaypointEngineX, TurnGenWilliamson; read, not
copied):

- modes `init` -> `leg1` (towards p1) -> `turn1` (round p1) -> `leg2` (towards p2) -> `turn2` ->
  `leg1` ...; `init_leg_mode` picks the first leg: `fixed` leg1, `close_turn` towards the nearer
  end, `far_turn` towards the farther one (`resume` is accepted and then a BHV_ERROR "Bad init leg
  direction, check init_leg_mode param."); every mode change posts LR_MODE and LR_MODE_REPORT;
- the legs are one waypoint engine over [p1, p2] (capture/slip radius, capture line, track-line
  lead with a damper, `repeat`), the turns another one over the turn's path points (`_turns.py`);
  on arriving at a leg's end it posts leg_endflag (and leg1_ or leg2_endflag); on finishing a turn
  turn_endflag (and turn1_ or turn2_); once per leg at `mid_leg_pct` percent of it midlegflag,
  once per turn at `mid_turn_pct` midturnflag. After `repeat` + 1 laps it posts its endflags
  without completing; perpetual (the default) it starts the laps over;
- the function: a ZAIC_SPD at the speed (the leg's speed from `leg_spds` while it lasts; LR_NOW_SPD
  says which) coupled with a course ZAIC_PEAK at the track point (base width 180), the course part
  weighted `patience` percent;
- without both end points and both turn radii it posts "Invalid or unset legrun" and builds
  nothing; changing the leg (p1, p2, leg, shift_pt, ...) by an update restarts at `init`;
- entering running in the middle of a turn resumes on the leg after it.

Visual posts (VIEW_SEGLIST of the turn and the turn previews, VIEW_POINT of the next, track and
leg points) carry today's labels; colours and sizes of `visual_hints` are not reproduced. The
retraction of the "Invalid or unset legrun" warning is not posted, and the $[WRAPS] macro is 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

from ivpc.geometry import XYPoint
from ivpc.runtime.behavior import HelmServices
from ivpc.runtime.behaviors._common import ParamTableMixin, bool_setter, fmt, number_setter, typed_setter
from ivpc.runtime.behaviors._engine_x import EngineX
from ivpc.runtime.behaviors._nav import Odometer, course_speed, expand
from ivpc.runtime.behaviors._turns import (
    Point,
    TurnRequest,
    dist_point,
    project_point,
    rel_ang,
    seglist_length,
    williamson_turn,
)
from ivpc.runtime.ivpfunction import IvPDomain, IvPFunction

Assign = Callable[[object], bool]
NEXT_MODE = {"leg1": "turn1", "turn1": "leg2", "leg2": "turn2", "turn2": "leg1"}


class LegShape:
    """The leg and its two turns (today's LegRun object): end points, radii, extensions, biases,
    directions, the turn paths cached until a setting changes."""

    def __init__(self) -> None:
        self.p1: Point | None = None
        self.p2: Point | None = None
        self.radius = [-1.0, -1.0]
        self.radius_min = 2.0
        self.ext = [0.0, 0.0]
        self.bias = [0.0, 0.0]
        self.dirs = ["port", "port"]
        self.point_gap = 20.0
        self.modified = True
        self._turns: list[list[Point] | None] = [None, None]

    @property
    def valid(self) -> bool:
        return self.radius[0] >= 0 and self.radius[1] >= 0 and self.p1 is not None and self.p2 is not None

    def changed(self) -> None:
        self._turns = [None, None]

    def length(self) -> float:
        return -1.0 if self.p1 is None or self.p2 is None else math.hypot(self.p2[0] - self.p1[0], self.p2[1] - self.p1[1])

    def angle(self) -> float:
        return -1.0 if self.p1 is None or self.p2 is None else rel_ang(*self.p1, *self.p2)

    def centre(self) -> Point:
        a, b = self.p1 or (0.0, 0.0), self.p2 or (0.0, 0.0)
        return (a[0] + b[0]) / 2, (a[1] + b[1]) / 2

    def set_by_centre(self, cx: float, cy: float, angle: float, length: float) -> bool:
        if length <= 0:
            return False
        self.p1 = project_point(angle - 180, length / 2, cx, cy)
        self.p2 = project_point(angle, length / 2, cx, cy)
        self.changed()
        return True

    def set_radius(self, which: tuple[int, ...], radius: float) -> bool:
        if radius <= 0:
            return False
        for i in which:
            self.radius[i] = max(radius, self.radius_min)
        self.changed()
        return True

    def turn(self, which: int) -> list[Point]:
        """The path of turn 1 (round p1) or 2 (round p2), as today's initTurnPoints builds it."""
        if self.p1 is None or self.p2 is None:
            return []
        cached = self._turns[which - 1]
        if cached is not None:
            return cached
        here, there = (self.p1, self.p2) if which == 1 else (self.p2, self.p1)
        i = which - 1
        heading = rel_ang(*here, *there)
        points: list[Point] = []
        start = here
        if self.ext[i] > 0:
            points.append(here)
            start = project_point(heading - 180, self.ext[i], *here)
        points += williamson_turn(TurnRequest(start[0], start[1], heading + 180, here[0], here[1], self.radius[i],
                                              self.point_gap, self.bias[i], self.dirs[i] == "port"))
        self._turns[i] = points
        return points


class LegRun(ParamTableMixin):
    KIND: ClassVar[str] = "BHV_LegRun"
    DOMAIN_NEEDS: ClassVar[tuple[str, ...]] = ("course", "speed")
    DEFAULT_PERPETUAL: ClassVar[bool] = True

    def __init__(self, helm: HelmServices, domain: IvPDomain) -> None:
        super().__init__(helm, domain)
        self.shape = LegShape()
        self.legs, self.turns = EngineX(), EngineX()
        self.speed = 0.0
        self.patience = 50.0
        self.mid_leg_pct = self.mid_turn_pct = 25.0
        self.init_mode = "fixed"
        self.leg_speeds: list[float] = []
        self.leg_speed_index = 0
        self.leg_speed_now = -1.0
        self.leg_speeds_repeat = self.leg_speeds_onturn = False
        self.mode, self.pending = "init", ""
        self.mid_leg_done = self.mid_turn_done = False
        self.preview_pending = True
        self.leg_count = self.leg_count1 = self.leg_count2 = 0
        self.track: Point = (0.0, 0.0)
        self.next: Point | None = None
        self.turn_marks: list[Point | None] = [None, None]
        self.odometer = Odometer()
        self.x = self.y = 0.0
        self._accept_params()

    # --- parameters ----------------------------------------------------------------------------

    def _accept_params(self) -> None:
        for name in ("capture_radius", "slip_radius", "lead", "lead_damper"):
            self.accept(name, number_setter(name, self._engines(name)), *(("radius",) if name == "capture_radius" else ()))
        self.accept("capture_line", typed_setter(self._set_capture_line))
        self.accept("repeat", typed_setter(self._set_repeat))
        self.accept("speed", typed_setter(self._set_speed))
        self.accept("patience", number_setter("patience", self._set_patience))
        self.accept("mid_leg_pct", number_setter("mid_leg_pct", self._set_mid_leg))
        self.accept("mid_turn_pct", number_setter("mid_turn_pct", self._set_mid_turn))
        self.accept("init_leg_mode", typed_setter(self._set_init_mode))
        self.accept("leg_spds", typed_setter(self._set_leg_speeds))
        self.accept("leg_spds_repeat", bool_setter("leg_spds_repeat", self._set_spds_repeat,
                                                   lambda: self.leg_speeds_repeat))
        self.accept("leg_spds_onturn", bool_setter("leg_spds_onturn", self._set_spds_onturn,
                                                   lambda: self.leg_speeds_onturn))
        for flag in ("leg_endflag", "leg1_endflag", "leg2_endflag", "turn_endflag", "turn1_endflag", "turn2_endflag",
                     "midlegflag", "midturnflag"):
            aliases = {"midlegflag": ("mid_leg_flag",), "midturnflag": ("mid_turn_flag",)}.get(
                flag, (flag.replace("endflag", "end_flag"),))
            self.accept(flag, typed_setter(lambda _typed: None), *aliases)
        self.accept("visual_hints", typed_setter(lambda _typed: None))
        self.accept("id", typed_setter(lambda _typed: None))
        shape_params: dict[str, Assign] = {
            "p1": self._set_point(0), "vx1": self._set_point(0), "p2": self._set_point(1), "vx2": self._set_point(1),
            "leg": self._set_leg, "leg_len": self._set_leg_len, "leg_len_mod": self._mod_leg_len,
            "leg_ang": self._set_leg_ang, "leg_ang_mod": self._mod_leg_ang, "shift_pt": self._shift,
            "turn_rad_min": self._set_radius_min, "turn_pt_gap": self._set_gap, "turn_dir": self._set_dir((0, 1)),
            "turn1_dir": self._set_dir((0,)), "turn2_dir": self._set_dir((1,)),
        }
        for n, which in (("1", (0,)), ("2", (1,)), ("", (0, 1))):
            shape_params[f"turn{n}_rad"] = self._set_radius(which)
            shape_params[f"turn{n}_rad_mod"] = self._set_radius(which, relative=True)
            shape_params[f"turn{n}_ext"] = self._set_ext(which)
            shape_params[f"turn{n}_ext_mod"] = self._set_ext(which, relative=True)
            shape_params[f"turn{n}_bias"] = self._set_bias(which)
            shape_params[f"turn{n}_bias_mod"] = self._set_bias(which, relative=True)
        for name, assign in shape_params.items():
            self.accept(name, typed_setter(self._shape_change(name, assign)))

    def _shape_change(self, name: str, assign: Assign) -> Callable[[object], str | None]:
        def apply(typed: object) -> str | None:
            self.preview_pending = True
            self.shape.modified = True
            if assign(typed):
                return None
            return f"`{name}`: today's LegRun refuses the value now (the leg is not set, or the result is out of range)"

        return apply

    def _engines(self, name: str) -> Callable[[float], None]:
        def assign(value: float) -> None:
            for engine in (self.legs, self.turns):
                setattr(engine, name, value)

        return assign

    def _set_capture_line(self, typed: object) -> str | None:
        for engine in (self.legs, self.turns):
            engine.capture_line = typed in ("true", "absolute")
            if typed == "absolute":
                engine.capture_radius = engine.slip_radius = 0.0
        return None

    def _set_repeat(self, typed: object) -> str | None:
        if typed == "forever":
            self.legs.max_repeats = -1
        elif isinstance(typed, int) and not isinstance(typed, bool):
            self.legs.max_repeats = typed
        return None

    def _top_speed(self) -> float:
        return self.domain.vars[self.domain.index("speed")].high if self.domain.has("speed") else math.inf

    def _set_speed(self, typed: object) -> str | None:
        if not isinstance(typed, int | float):
            return None
        if typed > self._top_speed():
            return f"`speed`: {fmt(float(typed))} is above the helm's speed domain ({fmt(self._top_speed())}): today's helm refuses it"
        self.speed = float(typed)
        return None

    def _set_patience(self, pct: float) -> None:
        self.patience = pct

    def _set_mid_leg(self, pct: float) -> None:
        self.mid_leg_pct = pct

    def _set_mid_turn(self, pct: float) -> None:
        self.mid_turn_pct = pct

    def _set_init_mode(self, typed: object) -> str | None:
        self.init_mode = str(typed)
        return None

    def _set_leg_speeds(self, typed: object) -> str | None:
        if not isinstance(typed, tuple):
            return None
        action, speeds = typed
        if action == "clear":
            self.leg_speeds, self.leg_speed_index = [], 0
            return None
        if action == "reset":
            self.leg_speed_index = 0
            return None
        if any(s > self._top_speed() for s in speeds):
            return f"`leg_spds`: a speed is above the helm's speed domain ({fmt(self._top_speed())}): today's helm refuses it"
        if action == "replace":
            self.leg_speeds, self.leg_speed_index = [], 0
        self.leg_speeds.extend(speeds)
        return None

    def _set_spds_repeat(self, flag: bool) -> None:
        self.leg_speeds_repeat = flag

    def _set_spds_onturn(self, flag: bool) -> None:
        self.leg_speeds_onturn = flag

    # shape setters: each returns whether today's LegRun accepts the value now

    def _set_point(self, index: int) -> Assign:
        def assign(typed: object) -> bool:
            if not isinstance(typed, XYPoint):
                return False
            if index == 0:
                self.shape.p1 = (typed.x, typed.y)
            else:
                self.shape.p2 = (typed.x, typed.y)
            self.shape.changed()
            return True

        return assign

    def _set_leg(self, typed: object) -> bool:
        return isinstance(typed, tuple) and self.shape.set_by_centre(*typed)

    def _set_leg_len(self, typed: object) -> bool:
        shape = self.shape
        return (typed := _num(typed)) is not None and shape.set_by_centre(*shape.centre(), shape.angle(), typed)

    def _mod_leg_len(self, typed: object) -> bool:
        return (typed := _num(typed)) is not None and self._set_leg_len(self.shape.length() + typed)

    def _set_leg_ang(self, typed: object) -> bool:
        shape = self.shape
        return (typed := _num(typed)) is not None and shape.set_by_centre(*shape.centre(), typed, shape.length())

    def _mod_leg_ang(self, typed: object) -> bool:
        return (typed := _num(typed)) is not None and self._set_leg_ang(self.shape.angle() + typed)

    def _shift(self, typed: object) -> bool:
        shape = self.shape
        if not isinstance(typed, tuple) or shape.p1 is None or shape.p2 is None:
            return False
        return shape.set_by_centre(typed[0], typed[1], shape.angle(), shape.length())

    def _set_radius_min(self, typed: object) -> bool:
        if (typed := _num(typed)) is None or typed <= 0:
            return False
        self.shape.radius_min = typed
        return True

    def _set_gap(self, typed: object) -> bool:
        if (typed := _num(typed)) is None:
            return False
        self.shape.point_gap = max(typed, 0.5)
        self.shape.changed()
        return True

    def _set_dir(self, which: tuple[int, ...]) -> Assign:
        def assign(typed: object) -> bool:
            for i in which:
                word = str(typed)
                self.shape.dirs[i] = ("port" if self.shape.dirs[i] != "port" else "star") if word == "toggle" else \
                    ("star" if word in ("star", "starboard") else "port")
            self.shape.changed()
            return True

        return assign

    def _set_radius(self, which: tuple[int, ...], *, relative: bool = False) -> Assign:
        def assign(typed: object) -> bool:
            if (typed := _num(typed)) is None:
                return False
            return all(self.shape.set_radius((i,), self.shape.radius[i] + typed if relative else typed) for i in which)

        return assign

    def _set_ext(self, which: tuple[int, ...], *, relative: bool = False) -> Assign:
        def assign(typed: object) -> bool:
            if (typed := _num(typed)) is None:
                return False
            for i in which:
                value = self.shape.ext[i] + typed if relative else typed
                if value < 0:
                    return False
                self.shape.ext[i] = value
            self.shape.changed()
            return True

        return assign

    def _set_bias(self, which: tuple[int, ...], *, relative: bool = False) -> Assign:
        def assign(typed: object) -> bool:
            if (typed := _num(typed)) is None:
                return False
            for i in which:
                self.shape.bias[i] = max(-100.0, min(100.0, self.shape.bias[i] + typed if relative else typed))
            self.shape.changed()
            return True

        return assign

    # --- configuration complete -------------------------------------------------------------------

    def on_set_param_complete(self) -> None:
        if self.legs.max_repeats > 0:
            self.make_perpetual()
        if not self.shape.valid:
            self.warn("Invalid or unset legrun")
        if self.shape.modified and self.shape.p1 is not None and self.shape.p2 is not None:
            self.legs.set_points([self.shape.p1, self.shape.p2], retain=True)
            if self.mode in ("turn1", "turn2"):
                self._post_turn_seglist(active=False)
                self._post_steer_points(active=False)
            self._set_mode("init")
            self.shape.modified = False
        self._post_config_status()

    def _post_config_status(self) -> None:
        legs = self.legs
        text = (f"type=BHV_LegRun,name={self.name},speed={fmt(self.speed, 1)},currix={legs.index},"
                f"capture_radius={fmt(legs.capture_radius, 1)},slip_radius={fmt(legs.slip_radius, 1)}")
        if legs.capture_line:
            absolute = legs.capture_radius == 0 and legs.slip_radius == 0
            text += ",capture_line=" + ("absolute" if absolute else "true")
        self.post("BHV_SETTINGS", text + f",patience={fmt(self.patience, 2)}", repeatable=True)

    # --- hooks -----------------------------------------------------------------------------------

    def info_vars(self) -> tuple[str, ...]:
        return ("NAV_X", "NAV_Y", "NAV_SPEED", "NAV_HEADING")

    def _update_nav(self) -> bool:
        x, y = self.get_double("NAV_X"), self.get_double("NAV_Y")
        if x is None or y is None:
            self.error("No ownship X/Y info in info_buffer.")
            return False
        if self.get_double("NAV_HEADING") is None:
            self.error("No ownship heading info in info_buffer.")
            return False
        self.x, self.y = x, y
        self.odometer.update(x, y)
        return True

    def on_idle_state(self) -> None:
        self._update_nav()

    def on_idle_to_run_state(self) -> None:
        self.preview_pending = True
        if self.mode in ("turn1", "turn2"):
            self.mode = "leg2" if self.mode == "turn1" else "leg1"

    def on_run_to_idle_state(self) -> None:
        self._erase_all()
        self.legs.cpa = self.turns.cpa = -1.0

    def on_complete_state(self) -> None:
        self._erase_all()

    def on_run_state(self) -> IvPFunction | None:
        if not self._update_nav():
            self._erase_all()
            return None
        if not self.shape.valid:
            return None
        if self.mode == "init":
            self._init_leg_mode()
        if self.preview_pending:
            self._post_turn_preview()
        ok = self._run_mode()
        self._switch_mode()
        if not ok:
            ok = self._run_mode()
        if not ok:
            return None
        speed = self.leg_speed_now if self.leg_speed_now > 0 else self.speed
        self.post("LR_NOW_SPD", speed)
        return course_speed(self, rel_ang(self.x, self.y, *self.track), speed, low_util=70.0,
                            course_pct=self.patience)

    def _run_mode(self) -> bool:
        if self.mode in ("leg1", "leg2"):
            return self._run_leg()
        if self.mode in ("turn1", "turn2"):
            return self._run_turn()
        return False

    def _run_leg(self) -> bool:
        legs = self.legs
        if not legs.points:
            return False
        legs.step(self.x, self.y)
        if legs.advanced:
            self.post_flags("leg_endflag", repeatable=True)
            self.post_flags(f"{self.mode}_endflag", repeatable=True)
            self.pending = NEXT_MODE[self.mode]
            self.odometer.paused = True
        if legs.completed:
            self.post_flags("endflag")
            if self.perpetual:
                legs.reset_for_new_traversal()
            self._post_steer_points(active=False)
            return False
        self.track, self.next = legs.track, legs.next_point
        self._post_steer_points(active=True)
        self._post_leg_points()
        if 100 * legs.pct_to_next(self.x, self.y) > self.mid_leg_pct and not self.mid_leg_done:
            self.post_flags("midlegflag", repeatable=True)
            self.post_flags("mid_legflag", repeatable=True)
            self.mid_leg_done = True
        return True

    def _run_turn(self) -> bool:
        turns = self.turns
        turns.step(self.x, self.y)
        self.track, self.next = turns.track, turns.next_point
        if turns.completed:
            self.post_flags("turn_endflag", repeatable=True)
            self.post_flags(f"{self.mode}_endflag", repeatable=True)
            self.pending = NEXT_MODE[self.mode]
            self._post_turn_seglist(active=False)
            self._post_steer_points(active=False)
            self.odometer.reset()
            self.odometer.paused = False
            return False
        if turns.advanced:
            self._post_turn_seglist(active=True)
        self._post_steer_points(active=True)
        self._post_leg_points()
        if 100 * turns.pct_to_end(self.x, self.y) > self.mid_turn_pct and not self.mid_turn_done:
            self.post_flags("midturnflag", repeatable=True)
            self.post_flags("mid_turnflag", repeatable=True)
            self.mid_turn_done = True
        return True

    def _set_mode(self, mode: str) -> None:
        if mode not in ("leg1", "turn1", "leg2", "turn2", "init"):
            return
        self.mode = mode
        self.post("LR_MODE", mode)
        self.post("LR_MODE_REPORT", f"vname={self.vehicle_name()},mode={mode},utc={fmt(self.now(), 5)}")

    def _init_leg_mode(self) -> None:
        p1, p2 = self.shape.p1, self.shape.p2
        assert p1 is not None and p2 is not None
        d1 = math.hypot(self.x - p1[0], self.y - p1[1])
        d2 = math.hypot(self.x - p2[0], self.y - p2[1])
        if self.init_mode == "fixed":
            first = True
        elif self.init_mode == "far_turn":
            first = d1 > d2
        elif self.init_mode == "close_turn":
            first = d1 < d2
        else:
            self.error("Bad init leg direction, check init_leg_mode param.")
            return
        self._set_mode("leg1" if first else "leg2")
        self.legs.set_index(0 if first else 1)

    def _switch_mode(self) -> None:
        if not self.pending or self.pending == self.mode:
            return
        self._set_mode(self.pending)
        self.pending = ""
        self.mid_leg_done = self.mid_turn_done = False
        if self.mode in ("turn1", "turn2"):
            self.leg_count += 1
            if self.mode == "turn1":
                self.leg_count1 += 1
            else:
                self.leg_count2 += 1
            self.turns.reset_state()
            self.turns.set_points(self.shape.turn(1 if self.mode == "turn1" else 2))
            self._post_turn_seglist(active=True)
        self._update_leg_speed()

    def _update_leg_speed(self) -> None:
        if self.mode in ("leg1", "leg2"):
            self.leg_speed_now = -1.0
            if self.leg_speeds:
                if self.leg_speed_index >= len(self.leg_speeds):
                    if self.leg_speeds_repeat:
                        self.leg_speed_index = 0
                        self.leg_speed_now = self.leg_speeds[0]
                    else:
                        self.leg_speeds = []
                else:
                    self.leg_speed_now = self.leg_speeds[self.leg_speed_index]
                    self.leg_speed_index += 1
        elif not self.leg_speeds_onturn:
            self.leg_speed_now = -1.0

    # --- visual posts ------------------------------------------------------------------------------

    def _seglist(self, points: list[Point], label: str, *, active: bool = True) -> str:
        if not active:
            return f"label={label},active=false"
        return "pts={" + ":".join(f"{fmt(x)},{fmt(y)}" for x, y in points) + "}" + f",label={label}"

    def _point(self, point: Point | None, label: str, *, active: bool = True) -> str:
        x, y = point if point is not None else (0.0, 0.0)
        return f"x={fmt(x)},y={fmt(y)},label={label}" + ("" if active and point is not None else ",active=false")

    def _post_turn_seglist(self, *, active: bool) -> None:
        self.post("VIEW_SEGLIST", self._seglist(self.turns.points, f"{self.vehicle_name()}_turn", active=active))

    def _post_steer_points(self, *, active: bool) -> None:
        us = self.vehicle_name()
        near = self.next is not None and math.hypot(self.next[0] - self.track[0], self.next[1] - self.track[1]) <= 5
        self.post("VIEW_POINT", self._point(self.track, f"{us}'s track-point", active=active and not near), key="trk")
        self.post("VIEW_POINT", self._point(self.next, f"{us}'s next waypoint", active=active), key="wpt")

    def _post_leg_points(self) -> None:
        us = self.vehicle_name()
        self.post("VIEW_POINT", self._point(self.shape.p1, f"{us}_p1"), key="p1")
        self.post("VIEW_POINT", self._point(self.shape.p2, f"{us}_p2"), key="p2")

    def _post_turn_preview(self, *, active: bool = True) -> None:
        us = self.vehicle_name()
        labels = (f"{us}_pview1", f"{us}_pview2", f"{us}_pview3")
        if not active:
            for label in labels:
                self.post("VIEW_SEGLIST", self._seglist([], label, active=False))
            return
        turn1, turn2 = self.shape.turn(1), self.shape.turn(2)
        ends = [p for p in (self.shape.p1, self.shape.p2) if p is not None]
        for points, label in ((turn1, labels[0]), (turn2, labels[1]), (ends, labels[2])):
            if points:
                self.post("VIEW_SEGLIST", self._seglist(points, label))
        changed = False
        # Both marks sit 42% along the turn, measured on turn 1's length (as today's code does).
        for i, points in enumerate((turn1, turn2)):
            if len(points) > 1:
                mark = dist_point(points, seglist_length(turn1) * 0.42)
                old = self.turn_marks[i]
                if old is None or math.hypot(mark[0] - old[0], mark[1] - old[1]) > 1:
                    self.turn_marks[i] = mark
                    changed = True
        if changed:
            self._post_turn_marks()
        self.preview_pending = False

    def _post_turn_marks(self, *, active: bool = True) -> None:
        us = self.vehicle_name()
        for i, mark in enumerate(self.turn_marks):
            self.post("VIEW_POINT", self._point(mark, f"{us}_fpt{i + 1}", active=active)
                      + ",vertex_size=8,vertex_color=limegreen,label_color=off,duration=600")

    def _erase_all(self) -> None:
        self._post_turn_seglist(active=False)
        self._post_steer_points(active=False)
        self._post_leg_points()
        self._post_turn_preview(active=False)
        self._post_turn_marks(active=False)

    def expand_macros(self, text: str) -> str:
        legs = self.legs
        next_point = legs.next_point or (0.0, 0.0)
        remaining = max(legs.max_repeats - legs.repeats_done, 0) if legs.max_repeats >= 0 else 0
        return expand(text, self, {
            "SPEED": self.speed, "NI": legs.index, "NX": next_point[0], "CYCLES": legs.repeats_done,
            "CYCREM": remaining, "WPTS_HIT": legs.hits, "MODE": self.mode,
            "DIST_NP": legs.dist_to_next(self.x, self.y), "DIST_PP": legs.dist_to_previous(self.x, self.y),
            "PCT_NP": legs.pct_to_next(self.x, self.y), "LEG_ODO": self.odometer.total,
            "LEG_ID": self.leg_count1 + self.leg_count2, "WRAPS": 0})


def _num(typed: object) -> float | None:
    """The schema's number as a float (the readers give ints for whole clipped values), else None."""
    return float(typed) if isinstance(typed, int | float) and not isinstance(typed, bool) else None
