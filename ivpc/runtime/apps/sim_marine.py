"""uSimMarine: the marine vehicle simulator, as an in-process MOOS app.

The model is the one in shared/notes/seed-platform.md §11.2 (the reference model) with today's
uSimMarineV22 differences from upstream-runtime.md §6 applied when the block is named
`uSimMarineV22` (or `V22 = true` is forced by the caller):

* speed: target = thrust map(T), times `1 - TURN_SPD_LOSS*|R|/100` (0.85); acceleration limited by
  MAX_ACCELERATION (0 = none), deceleration by MAX_DECELERATION (0.5 m/s^2);
* heading: `dh = R*(TURN_RATE/100)*dt*(T/50) + FORCE_THETA*dt`, no rudder at zero speed; V22 also
  scales the turn rate by min(speed/5, 1);
* depth: rises at BUOYANCY_RATE when stopped; under way the vertical rate is the one carried by
  the previous step's pitch (`-sin(pitch)*speed`) plus the elevator's `E/100 * MAX_DEPTH_RATE *
  sqrt(min(speed/MAX_DEPTH_RATE_SPEED, 1))`, less buoyancy; the new pitch is `-asin(rate/speed)`
  (0 when the rate exceeds the speed). This is today's uSimMarineV22 model (upstream-runtime.md
  §6.3 step 3); the seed's simpler `z += (-b + E/100*rate)*dt` (§11.2) cannot take Delta to its
  15 m with Delta's gains (it dives at 0.004 m/s), so it is not used. The pitch is published as
  `<PREFIX>_PITCH` (radians) for pMarinePID's pitch loop;
* position: the mean of the old and new speed along the circular mean of the old and new heading,
  plus the external force (drift); the stored speed is that mean (today's half-step lag).

Publishes `<PREFIX>_X/_Y/_HEADING/_SPEED/_DEPTH/_PITCH/_HEADING_OVER_GROUND/_SPEED_OVER_GROUND` (and
`_LAT/_LONG` when the mission has an origin); V22 publishes every second iteration, as today.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass, replace

from ivpc.geometry import GeoOrigin, latlon_to_local, local_to_latlon
from ivpc.ir.models import Param, ProcessConfig
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.base import ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import SIM


@dataclass(frozen=True)
class Pose:
    x: float = 0.0
    y: float = 0.0
    heading: float = 0.0
    speed: float = 0.0
    depth: float = 0.0
    pitch: float = 0.0  # radians, negative nose-down (diving)


@dataclass(frozen=True)
class ThrustMap:
    """Thrust percent -> speed (m/s). Without positive points T>0 gives T/factor."""

    points: tuple[tuple[float, float], ...] = ()
    factor: float = 20.0
    reflect: bool = False

    def speed(self, thrust: float) -> float:
        thrust = max(-100.0, min(100.0, thrust))
        if thrust == 0:
            return 0.0
        if thrust > 0:
            positive = sorted(p for p in self.points if p[0] > 0)
            if not positive:
                return thrust / self.factor if self.factor > 0 else 0.0
            return _interpolate(positive, thrust)
        negative = sorted((-t, s) for t, s in self.points if t < 0)
        if negative:
            return _interpolate(negative, -thrust)
        if self.reflect:
            return -self.speed(-thrust)
        return 0.0


def _interpolate(points: Sequence[tuple[float, float]], thrust: float) -> float:
    """Piecewise-linear from an implicit (0,0) through ascending (|thrust|, speed) points; flat above."""
    low_t, low_s = 0.0, 0.0
    for t, s in points:
        if thrust <= t:
            return low_s + (s - low_s) * (thrust - low_t) / (t - low_t) if t > low_t else s
        low_t, low_s = t, s
    return low_s


@dataclass(frozen=True)
class SimConfig:
    start: Pose = Pose(heading=0.0)
    prefix: str = "USM"
    turn_rate: float = 70.0
    thrust_map: ThrustMap = ThrustMap()
    turn_speed_loss: float = 0.85
    max_acceleration: float = 0.0
    max_deceleration: float = 0.5
    max_depth_rate: float = 0.5
    max_depth_rate_speed: float = 2.0
    buoyancy_rate: float = 0.025
    force_x: float = 0.0
    force_y: float = 0.0
    force_theta: float = 0.0
    paused: bool = False
    dual_state: bool = False
    max_speed: float = 5.0
    max_rudder_rate: float = 0.0
    v22: bool = False
    app_tick: float = 4.0


def force_from_vector(text: str) -> tuple[float, float] | None:
    """`"ang,mag"` (compass degrees, m/s) -> (fx, fy), or None when it does not parse."""
    parts = strip_quotes(text).split(",")
    if len(parts) != 2 or not all(is_number_literal(p) for p in parts):
        return None
    ang, mag = math.radians(float(parts[0])), float(parts[1])
    return mag * math.sin(ang), mag * math.cos(ang)


_POS_KEYS = {"x": "x", "y": "y", "heading": "heading", "hdg": "heading", "deg": "heading",
             "speed": "speed", "spd": "speed", "depth": "depth", "dep": "depth"}
_POSITIONAL = ("x", "y", "heading", "speed", "depth")


def parse_start_pos(text: str, base: Pose) -> Pose | str:
    """`x=..,y=..,heading=..,speed=..,depth=..` or positional `x,y,hdg,spd,dep`; a str is the error."""
    raw = strip_quotes(text)
    parts = [p.strip() for p in raw.split(",") if p.strip()]
    if not parts:
        return "empty position"
    fields: dict[str, float] = {}
    if all("=" not in p for p in parts):
        if len(parts) > 5:
            return f"`{raw}` has more than five fields (x,y,heading,speed,depth)"
        for name, part in zip(_POSITIONAL, parts, strict=False):
            if not is_number_literal(part):
                return f"`{part}` is not a number"
            fields[name] = float(part)
    else:
        for part in parts:
            key, eq, value = part.partition("=")
            known = _POS_KEYS.get(key.strip().lower())
            if not eq or known is None:
                return f"`{part}` is not one of x=, y=, heading=, speed=, depth="
            if not is_number_literal(value):
                return f"`{value}` is not a number"
            fields[known] = float(value)
    pose = replace(base, **fields)
    return replace(pose, heading=pose.heading % 360.0, depth=max(0.0, pose.depth))


class SimMarine(SimApp):
    """The simulator app: integrates the pose from DESIRED_THRUST/RUDDER/ELEVATOR each tick."""

    def __init__(self, name: str, config: SimConfig, *, origin: GeoOrigin | None = None) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.origin = origin
        self.pose = config.start
        self.truth = config.start  # with external forces (differs from `pose` only with DUAL_STATE)
        self.thrust = 0.0
        self.rudder = 0.0
        self.elevator = 0.0
        self.force_x = config.force_x
        self.force_y = config.force_y
        self.force_theta = config.force_theta
        self.buoyancy_rate = config.buoyancy_rate
        self.max_deceleration = config.max_deceleration
        self.paused = config.paused
        self.resets = 0
        self.iterations = 0
        self.sog = 0.0
        self.hog = config.start.heading
        self._last_time: float | None = None
        self._last_rudder_time: float | None = None
        self._force_changed = False

    def on_startup(self) -> None:
        for var in ("DESIRED_THRUST", "DESIRED_RUDDER", "DESIRED_ELEVATOR", "USM_SIM_PAUSED", "USM_PAUSE",
                    "USM_BUOYANCY_RATE", "USM_FORCE_THETA", "USM_FORCE_X", "USM_FORCE_Y", "USM_FORCE_VECTOR",
                    "USM_FORCE_VECTOR_ADD", "USM_FORCE_VECTOR_MULT", "USM_RESET", "USM_DECELERATION",
                    "DRIFT_X", "DRIFT_Y", "DRIFT_VECTOR", "DRIFT_VECTOR_ADD", "DRIFT_VECTOR_MULT", "ROTATE_SPEED",
                    "BUOYANCY_RATE"):
            self.register(var)

    # --- mail ------------------------------------------------------------------------------------

    def on_new_mail(self, mail: list[Message]) -> None:
        for message in mail:
            self._handle(message)

    def _number(self, message: Message) -> float | None:
        if isinstance(message.value, float):
            return message.value if math.isfinite(message.value) else None
        text = strip_quotes(message.value)
        return float(text) if is_number_literal(text) else None

    def _handle(self, message: Message) -> None:
        var = message.var
        if var in ("USM_SIM_PAUSED", "USM_PAUSE"):
            word = str(message.value).strip().lower()
            if word in ("true", "false"):
                self.paused = word == "true"
            elif word == "toggle":
                self.paused = not self.paused
            return
        if var in ("USM_FORCE_VECTOR", "DRIFT_VECTOR", "USM_FORCE_VECTOR_ADD", "DRIFT_VECTOR_ADD"):
            force = force_from_vector(str(message.value)) if isinstance(message.value, str) else None
            if force is not None:
                if var.endswith("_ADD"):
                    self.force_x += force[0]
                    self.force_y += force[1]
                else:
                    self.force_x, self.force_y = force
                self._force_changed = True
            return
        if var == "USM_RESET":
            text = message.value if isinstance(message.value, str) else ""
            pose = parse_start_pos(text, self.config.start) if text.strip() else self.config.start
            if isinstance(pose, Pose):
                self.pose = self.truth = pose
                self.resets += 1
                self.notify("USM_RESET_COUNT", float(self.resets))
            return
        number = self._number(message)
        if number is None:
            return
        if var == "DESIRED_THRUST":
            self.thrust = max(-100.0, min(100.0, number))
        elif var == "DESIRED_RUDDER":
            self._set_rudder(number, message.time)
        elif var == "DESIRED_ELEVATOR":
            self.elevator = max(-100.0, min(100.0, number))
        elif var in ("USM_BUOYANCY_RATE", "BUOYANCY_RATE"):
            self.buoyancy_rate = number
        elif var in ("USM_FORCE_THETA", "ROTATE_SPEED"):
            self.force_theta = number
        elif var in ("USM_FORCE_X", "DRIFT_X"):
            self.force_x = number
            self._force_changed = True
        elif var in ("USM_FORCE_Y", "DRIFT_Y"):
            self.force_y = number
            self._force_changed = True
        elif var in ("USM_FORCE_VECTOR_MULT", "DRIFT_VECTOR_MULT"):
            self.force_x *= number
            self.force_y *= number
            self._force_changed = True
        elif var == "USM_DECELERATION" and number >= 0:
            self.max_deceleration = number

    def _set_rudder(self, value: float, when: float) -> None:
        value = max(-100.0, min(100.0, value))
        if self.config.v22:
            # Today's V22 limits the change per message: by MAX_RUDDER_DEGS_PER_SEC*dt when set,
            # otherwise to 100 per message (a full -100 -> +100 swing takes two messages).
            if self.config.max_rudder_rate > 0 and self._last_rudder_time is not None:
                step = self.config.max_rudder_rate * max(0.0, when - self._last_rudder_time)
            else:
                step = 100.0
            value = max(self.rudder - step, min(self.rudder + step, value))
            self._last_rudder_time = when
        self.rudder = value

    # --- the model -------------------------------------------------------------------------------

    def propagate(self, pose: Pose, dt: float, *, with_force: bool) -> tuple[Pose, float, float]:
        """One step of the model: the new pose, speed over ground and heading over ground."""
        cfg = self.config
        s0, h0 = pose.speed, pose.heading
        thrust, rudder = self.thrust, self.rudder
        # 1. speed
        target = cfg.thrust_map.speed(thrust) * (1.0 - cfg.turn_speed_loss * abs(rudder) / 100.0)
        speed = target
        if dt > 0:
            if target > s0 and cfg.max_acceleration > 0 and (target - s0) / dt > cfg.max_acceleration:
                speed = s0 + cfg.max_acceleration * dt
            elif target < s0 and self.max_deceleration > 0 and (s0 - target) / dt > self.max_deceleration:
                speed = s0 - self.max_deceleration * dt
        # 2. heading
        if speed == 0:
            rudder = 0.0
        rate = max(0.0, min(100.0, cfg.turn_rate))
        if cfg.v22:
            rate *= min(abs(speed) / 5.0, 1.0)
        delta = rudder * (rate / 100.0) * dt * (1.0 + (thrust - 50.0) / 50.0) + self.force_theta * dt
        heading = (h0 + delta) % 360.0
        # 3. depth and pitch (today's model): the vertical rate carried over from the pitch of the
        # previous step plus the elevator's rate, less buoyancy; the pitch follows from that rate.
        depth, pitch = pose.depth, 0.0
        if speed <= 0:
            depth -= self.buoyancy_rate * dt
        else:
            portion = math.sqrt(min(speed / cfg.max_depth_rate_speed, 1.0)) if cfg.max_depth_rate_speed > 0 else 1.0
            carried = -math.sin(pose.pitch) * speed
            vertical = carried + (self.elevator / 100.0) * portion * cfg.max_depth_rate
            depth += (-self.buoyancy_rate + vertical) * dt
            pitch = -math.asin(vertical / speed) if abs(vertical) <= speed else 0.0
        depth = max(0.0, depth)
        # 4. position: mean speed along the circular mean heading
        mean_speed = (speed + s0) / 2.0
        h_rad = math.atan2(math.sin(math.radians(h0)) + math.sin(math.radians(heading)),
                           math.cos(math.radians(h0)) + math.cos(math.radians(heading)))
        vx, vy = mean_speed * math.sin(h_rad), mean_speed * math.cos(h_rad)
        fx, fy = (self.force_x, self.force_y) if with_force else (0.0, 0.0)
        x, y = pose.x + (vx + fx) * dt, pose.y + (vy + fy) * dt
        sog = math.hypot(vx + fx, vy + fy)
        hog = (math.degrees(math.atan2(x - pose.x, y - pose.y)) % 360.0) if (x, y) != (pose.x, pose.y) else heading
        return Pose(x, y, heading, mean_speed, depth, pitch), sog, hog

    def iterate(self) -> None:
        now = self.now()
        dt = 0.0 if self._last_time is None else max(0.0, now - self._last_time)
        self._last_time = now
        if self.paused:
            dt = 0.0  # pause time is excluded from the model's clock
        if dt > 0:
            if self.config.dual_state:
                self.pose, _, _ = self.propagate(self.pose, dt, with_force=False)
                self.truth, self.sog, self.hog = self.propagate(self.truth, dt, with_force=True)
            else:
                self.pose, self.sog, self.hog = self.propagate(self.pose, dt, with_force=True)
                self.truth = self.pose
        if self._force_changed:
            self._force_changed = False
            if math.hypot(self.force_x, self.force_y) < 1e-9:
                # Gusts that add up to nothing leave rounding dust; a zero force has no direction.
                self.force_x = self.force_y = 0.0
            mag = math.hypot(self.force_x, self.force_y)
            ang = math.degrees(math.atan2(self.force_x, self.force_y)) % 360.0
            self.notify("USM_FSUMMARY", f"ang={ang:.2f},mag={mag:.2f},xmag={self.force_x:.3f},ymag={self.force_y:.3f}")
        if not self.config.v22 or self.iterations % 2 == 0:
            self._post(self.config.prefix, self.pose)
            if self.config.dual_state:
                self._post(self.config.prefix + "_GT", self.truth)
        self.iterations += 1

    def _post(self, prefix: str, pose: Pose) -> None:
        speed = round(pose.speed, 2)
        if self.config.v22:
            speed = min(speed, self.config.max_speed)
        names = _NAV_NAMES.get(prefix)
        if names is None:
            names = _NAV_NAMES[prefix] = tuple(f"{prefix}_{n}" for n in _NAV_SUFFIXES)
        x_var, y_var, lat_var, long_var, heading_var, speed_var, depth_var, pitch_var, hog_var, sog_var = names
        notify = self.notify
        notify(x_var, pose.x)
        notify(y_var, pose.y)
        if self.origin is not None:
            lat, lon = local_to_latlon(self.origin, pose.x, pose.y)
            notify(lat_var, lat)
            notify(long_var, lon)
        notify(heading_var, pose.heading)
        notify(speed_var, speed + 0.0)
        notify(depth_var, pose.depth)
        notify(pitch_var, pose.pitch)
        notify(hog_var, self.hog)
        notify(sog_var, self.sog)


# The names of the posts, per prefix (`NAV`, `NAV_GT`, ...), in the order `_post` uses them.
_NAV_SUFFIXES = ("X", "Y", "LAT", "LONG", "HEADING", "SPEED", "DEPTH", "PITCH", "HEADING_OVER_GROUND",
                 "SPEED_OVER_GROUND")
_NAV_NAMES: dict[str, tuple[str, ...]] = {}


# ------------------------------------------------------------------------------------ config


def _thrust_points(reader: ConfigReader, param: Param | None) -> tuple[tuple[float, float], ...]:
    if param is None:
        return ()
    points: list[tuple[float, float]] = []
    for part in strip_quotes(param.value).split(","):
        if not part:
            continue
        fields = part.split(":")
        if len(fields) != 2 or not all(is_number_literal(f) for f in fields):
            reader.problem(param, f"THRUST_MAP: `{part}` is not `thrust:speed`; the map is ignored",
                           hint="write `THRUST_MAP = 0:0, 20:1, 40:2, 60:3, 80:4, 100:5`")
            return ()
        points.append((float(fields[0]), float(fields[1])))
    ordered = sorted(points)
    if any(b[1] < a[1] for a, b in zip(ordered, ordered[1:], strict=False) if a[0] >= 0):
        reader.problem(param, "THRUST_MAP: speeds must not decrease as thrust grows; the map is ignored",
                       hint="list the points with ascending speeds")
        return ()
    return tuple(ordered)


def sim_config(block: ProcessConfig, origin: GeoOrigin | None = None) -> tuple[SimConfig, list[ConfigProblem]]:
    """Read a uSimMarine block through its schema (values and defaults); bad values keep the
    default and are reported."""
    r = ConfigReader(block, SIM)
    v22 = block.app.lower().startswith("usimmarinev2")
    start = Pose()
    # Pose parameters are applied as today's app processes the block, last line first, so the
    # first line of the file has the final say.
    pose_lines = [p for name in ("START_X", "START_Y", "START_HEADING", "START_SPEED", "START_DEPTH", "START_POS",
                                 "StartHeading", "StartSpeed", "StartDepth", "StartLat", "StartLon")
                  for p in r.all(name)]
    order = {id(p): i for i, p in enumerate(block.params)}
    for p in sorted(pose_lines, key=lambda p: order[id(p)], reverse=True):
        key = p.key
        if key == "start_pos":
            pose = parse_start_pos(p.value, start)
            if isinstance(pose, str):
                r.problem(p, f"START_POS: {pose}; it is ignored", hint="write `START_POS = x=0, y=0, heading=180, speed=0`")
            else:
                start = pose
            continue
        raw = strip_quotes(p.value)
        if not is_number_literal(raw):
            r.problem(p, f"`{p.name} = {p.value}`: not a number; it is ignored", hint=f"write e.g. `{p.name} = 0`")
            continue
        value = float(raw)
        if key in ("startlat", "startlon"):
            if origin is None:
                r.problem(p, f"`{p.name}` needs the LatOrigin/LongOrigin globals; it is ignored",
                          hint="set LatOrigin and LongOrigin, or use START_X/START_Y")
                continue
            lat, lon = local_to_latlon(origin, start.x, start.y)
            lat, lon = (value, lon) if key == "startlat" else (lat, value)
            x, y = latlon_to_local(origin, lat, lon)
            start = replace(start, x=x, y=y)
            continue
        field_name = key.removeprefix("start_").removeprefix("start")
        if field_name == "heading":
            value %= 360.0
        if field_name == "depth" and value < 0:
            r.problem(p, f"`{p.name} = {p.value}`: depth must be >= 0; 0 is used", hint="write a depth >= 0")
            value = 0.0
        start = replace(start, **{field_name: value})
    force_x = r.number("FORCE_X")
    force_y = r.number("FORCE_Y")
    vector = r.param("FORCE_VECTOR")
    if vector is not None:
        force = force_from_vector(vector.value)
        if force is None:
            r.problem(vector, f"`{vector.name} = {vector.value}` is not `angle,magnitude`; it is ignored",
                      hint="write e.g. `FORCE_VECTOR = 90,0.5`")
        else:
            force_x, force_y = force
    thrust_map = ThrustMap(_thrust_points(r, r.param("THRUST_MAP")), r.number("THRUST_FACTOR"), r.flag("THRUST_REFLECT"))
    config = SimConfig(
        start=start,
        prefix=r.text("PREFIX"),
        turn_rate=r.number("TURN_RATE"),
        thrust_map=thrust_map,
        turn_speed_loss=r.number("TURN_SPD_LOSS"),
        max_acceleration=r.number("MAX_ACCELERATION"),
        max_deceleration=r.number("MAX_DECELERATION"),
        max_depth_rate=r.number("MAX_DEPTH_RATE"),
        max_depth_rate_speed=r.number("MAX_DEPTH_RATE_SPEED"),
        buoyancy_rate=r.number("BUOYANCY_RATE"),
        force_x=force_x,
        force_y=force_y,
        force_theta=r.number("FORCE_THETA"),
        paused=r.flag("SIM_PAUSE"),
        dual_state=r.flag("DUAL_STATE"),
        max_speed=r.number("MAX_SPEED"),
        max_rudder_rate=r.number("MAX_RUDDER_DEGS_PER_SEC"),
        v22=v22,
        app_tick=r.app_tick(),
    )
    return config, r.problems


def build_sim_marine(block: ProcessConfig, community: str, rng: random.Random, *,
                     origin: GeoOrigin | None = None) -> SimMarine | list[ConfigProblem]:
    config, problems = sim_config(block, origin)
    app = SimMarine(block.app, config, origin=origin)
    app.config_problems = problems
    return app
