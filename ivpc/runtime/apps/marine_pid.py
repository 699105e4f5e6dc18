"""pMarinePID: desired heading/speed/depth -> DESIRED_RUDDER/THRUST/ELEVATOR, as an in-process app.

Facts from shared/notes/seed-platform.md §11.3 and upstream-runtime.md §7 (today's pMarinePIDV22):

* engagement: no control until `MOOS_MANUAL_OVER(R)IDE = false` unless `ACTIVE_START = true`;
  without control the zeros are posted once (on entering that state), then nothing;
* staleness: no DESIRED_HEADING/SPEED (and DESIRED_DEPTH with depth control) for more than
  TARDY_HELM_THRESHOLD s, or no NAV_HEADING/SPEED (NAV_DEPTH) for more than TARDY_NAV_THRESHOLD s
  (2 s each) is "no control" too: thrust 0 (the helm must post its decision every iteration);
* thrust: `SPEED_FACTOR * v_desired` when SPEED_FACTOR != 0, else the last thrust plus the speed
  PID of the speed error; below 0.01 it is 0, then clipped to MAXTHRUST; 0 when |v_desired| <= 0.001;
* rudder (only when thrust > 0): `-yawPID(angle180(h - angle180(h_desired)))`, plus the optional
  SIM_INSTABILITY bias, clipped to MAXRUDDER (positive rudder = starboard turn);
* elevator (depth control, thrust > 0): `pitch_des = zPID(z - z_desired)` clipped to MAXPITCH,
  `elevator = deg(pitchPID(pitch - pitch_des))` clipped to MAXELEVATOR.

NAV_PITCH: today's controller waits for it with depth control on; this one takes pitch 0 until a
NAV_PITCH arrives (the seed's reading, §11.3, where the simulator never posts it). Our simulator
posts it, so the pitch loop closes and Delta settles at its depth.
"""

from __future__ import annotations

import math
import random
from collections import deque
from dataclasses import dataclass

from ivpc.geometry import GeoOrigin
from ivpc.ir.models import ProcessConfig
from ivpc.ir.values import is_number_literal, strip_quotes
from ivpc.runtime.apps.base import R101, ConfigProblem, ConfigReader, SimApp
from ivpc.runtime.moosdb import Message
from ivpc.schemas.apps import PID


def angle180(degrees: float) -> float:
    """An angle in (-180, 180]."""
    value = math.fmod(degrees, 360.0)
    if value > 180.0:
        value -= 360.0
    elif value <= -180.0:
        value += 360.0
    return value


@dataclass(frozen=True)
class Gains:
    kp: float = 0.0
    kd: float = 0.0
    ki: float = 0.0
    integral_limit: float = 0.0


class ScalarPID:
    """One PID loop as today's ScalarPID runs it (upstream-runtime.md §7.3)."""

    HISTORY = 9

    def __init__(self, gains: Gains, output_limit: float) -> None:
        self.gains = gains
        self.output_limit = output_limit
        self.integral = 0.0
        self.output = 0.0
        self._last: tuple[float, float] | None = None
        self._rates: deque[float] = deque(maxlen=self.HISTORY)

    def run(self, error: float, time: float) -> float:
        g = self.gains
        derivative = 0.0
        dt = 0.0
        if self._last is not None:
            dt = time - self._last[1]
            if dt <= 0:
                return self.output
            self._rates.append((error - self._last[0]) / dt)
            derivative = sum(self._rates) / len(self._rates)
        self._last = (error, time)
        if g.ki > 0:
            # The limit bounds the Ki-scaled sum, as today.
            self.integral = max(-g.integral_limit, min(g.integral_limit, self.integral + g.ki * error * dt))
        else:
            self.integral = 0.0
        out = g.kp * error + g.kd * derivative + self.integral
        self.output = max(-self.output_limit, min(self.output_limit, out))
        return self.output


@dataclass(frozen=True)
class PidConfig:
    yaw: Gains
    speed: Gains
    max_rudder: float
    max_thrust: float
    speed_factor: float = 0.0
    depth_control: bool = True
    z_to_pitch: Gains = Gains()
    pitch: Gains = Gains()
    max_pitch: float = 15.0
    max_elevator: float = 13.0
    active_start: bool = False
    tardy_helm: float = 2.0
    tardy_nav: float = 2.0
    sim_instability: float = 0.0
    app_tick: float = 20.0


class MarinePID(SimApp):
    def __init__(self, name: str, config: PidConfig) -> None:
        super().__init__(name, config.app_tick)
        self.config = config
        self.yaw_pid = ScalarPID(config.yaw, config.max_rudder)
        self.speed_pid = ScalarPID(config.speed, config.max_thrust)
        self.z_pid = ScalarPID(config.z_to_pitch, math.radians(config.max_pitch))
        self.pitch_pid = ScalarPID(config.pitch, math.radians(config.max_elevator))
        self.override = not config.active_start
        self.speed_factor = config.speed_factor
        # Latest value and the (app) time it was received, per input.
        self.inputs: dict[str, tuple[float, float]] = {}
        self.thrust = 0.0
        self.rudder = 0.0
        self.elevator = 0.0
        self._zeros_posted = False
        self._inputs_needed = self._needed()  # fixed by the configuration; checked at 20 Hz

    def on_startup(self) -> None:
        for var in ("NAV_HEADING", "NAV_YAW", "NAV_SPEED", "NAV_DEPTH", "NAV_PITCH", "DESIRED_HEADING",
                    "DESIRED_SPEED", "DESIRED_DEPTH", "SPEED_FACTOR", "MOOS_MANUAL_OVERIDE", "MOOS_MANUAL_OVERRIDE"):
            self.register(var)

    def on_new_mail(self, mail: list[Message]) -> None:
        now = self.now()
        for message in mail:
            if message.var in ("MOOS_MANUAL_OVERIDE", "MOOS_MANUAL_OVERRIDE"):
                word = str(message.value).strip().lower()
                if word == "true":
                    self.override = True
                elif word == "false" and self.override:
                    self.override = False
                    # Lifting the override restamps every input: a value that arrived while
                    # overridden counts as fresh.
                    self.inputs = {k: (v, now) for k, (v, _) in self.inputs.items()}
                continue
            value = message.value
            if isinstance(value, str):
                text = strip_quotes(value)
                if not is_number_literal(text):
                    continue
                value = float(text)
            if not math.isfinite(value):
                continue
            if message.var == "SPEED_FACTOR":
                self.speed_factor = value
            elif message.var == "NAV_YAW":
                self.inputs["NAV_HEADING"] = ((-math.degrees(value)) % 360.0, now)
            elif message.var == "NAV_HEADING":
                self.inputs["NAV_HEADING"] = (value % 360.0, now)
            else:
                self.inputs[message.var] = (value, now)

    def _needed(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        helm = ("DESIRED_HEADING", "DESIRED_SPEED")
        nav = ("NAV_HEADING", "NAV_SPEED")
        if self.config.depth_control:
            return helm + ("DESIRED_DEPTH",), nav + ("NAV_DEPTH",)
        return helm, nav

    def has_control(self, now: float) -> bool:
        """Every input known, the helm's no older than tardy_helm, the nav's no older than tardy_nav
        (one pass, no generators: the PID runs at 20 Hz for the whole mission)."""
        if self.override:
            return False
        helm, nav = self._inputs_needed
        inputs = self.inputs
        tardy_helm, tardy_nav = self.config.tardy_helm, self.config.tardy_nav
        for var in helm:
            entry = inputs.get(var)
            if entry is None or now - entry[1] > tardy_helm:
                return False
        for var in nav:
            entry = inputs.get(var)
            if entry is None or not now - entry[1] <= tardy_nav:
                return False
        return True

    def _value(self, var: str, default: float = 0.0) -> float:
        entry = self.inputs.get(var)
        return default if entry is None else entry[0]

    def iterate(self) -> None:
        now = self.now()
        if not self.has_control(now):
            if not self._zeros_posted:
                self._zeros_posted = True
                self.thrust = self.rudder = self.elevator = 0.0
                self.notify("DESIRED_RUDDER", 0.0)
                self.notify("DESIRED_THRUST", 0.0)
                if self.config.depth_control:
                    self.notify("DESIRED_ELEVATOR", 0.0)
            return
        self._zeros_posted = False
        cfg = self.config
        self.thrust = self._desired_thrust(now)
        self.rudder = 0.0
        self.elevator = 0.0
        if self.thrust > 0:
            error = angle180(self._value("NAV_HEADING") - angle180(self._value("DESIRED_HEADING")))
            rudder = -self.yaw_pid.run(error, now) + self._instability(now)
            self.rudder = max(-cfg.max_rudder, min(cfg.max_rudder, rudder))
            if cfg.depth_control:
                pitch_des = self.z_pid.run(self._value("NAV_DEPTH") - self._value("DESIRED_DEPTH"), now)
                limit = math.radians(cfg.max_pitch)
                pitch_des = max(-limit, min(limit, pitch_des))
                elevator = math.degrees(self.pitch_pid.run(self._value("NAV_PITCH") - pitch_des, now))
                self.elevator = max(-cfg.max_elevator, min(cfg.max_elevator, elevator))
        self.notify("DESIRED_RUDDER", self.rudder)
        self.notify("DESIRED_THRUST", self.thrust)
        if cfg.depth_control:
            self.notify("DESIRED_ELEVATOR", self.elevator)

    def _desired_thrust(self, now: float) -> float:
        desired = self._value("DESIRED_SPEED")
        if abs(desired) <= 0.001:
            return 0.0
        if self.speed_factor != 0:
            thrust = desired * self.speed_factor
        else:
            thrust = self.thrust + self.speed_pid.run(desired - self._value("NAV_SPEED"), now)
        if thrust < 0.01:
            thrust = 0.0
        return max(-self.config.max_thrust, min(self.config.max_thrust, thrust))

    def _instability(self, now: float) -> float:
        """A triangular rudder bias of amplitude SIM_INSTABILITY and period 10 s (0 by default)."""
        amplitude = self.config.sim_instability
        if amplitude == 0:
            return 0.0
        phase = (now % 10.0) / 10.0
        return amplitude * (4.0 * phase - 1.0 if phase < 0.5 else 3.0 - 4.0 * phase)


# ------------------------------------------------------------------------------------ config


def _gains(r: ConfigReader, prefix: str, missing: list[str], mandatory: bool) -> Gains:
    values: dict[str, float] = {}
    for part in ("KP", "KD", "KI"):
        name = f"{prefix}_PID_{part}"
        if r.param(name) is None and mandatory:
            missing.append(name)
        values[part] = r.number(name)
    limit = r.number(f"{prefix}_PID_INTEGRAL_LIMIT")
    return Gains(values["KP"], values["KD"], values["KI"], limit)


def pid_config(block: ProcessConfig) -> tuple[PidConfig | None, list[ConfigProblem]]:
    """Read a pMarinePID block; None (with R101 problems) when today's app would not start."""
    r = ConfigReader(block, PID)
    missing: list[str] = []
    # Not set: on, as pMarinePIDV22's engine starts (the schema has no default: see DEPTH_CONTROL there).
    depth_control = r.value("DEPTH_CONTROL") is not False
    yaw = _gains(r, "YAW", missing, True)
    if r.param("MAXRUDDER") is None:
        missing.append("MAXRUDDER")
    speed = _gains(r, "SPEED", missing, True)
    if r.param("MAXTHRUST") is None:
        missing.append("MAXTHRUST")
    z_to_pitch = _gains(r, "Z_TO_PITCH", missing, depth_control)
    pitch = _gains(r, "PITCH", missing, depth_control)
    if depth_control:
        missing.extend(n for n in ("MAXPITCH", "MAXELEVATOR") if r.param(n) is None)
    config = PidConfig(
        yaw=yaw,
        speed=speed,
        max_rudder=r.number("MAXRUDDER"),
        max_thrust=r.number("MAXTHRUST"),
        speed_factor=r.number("SPEED_FACTOR"),
        depth_control=depth_control,
        z_to_pitch=z_to_pitch,
        pitch=pitch,
        max_pitch=r.number("MAXPITCH"),
        max_elevator=r.number("MAXELEVATOR"),
        active_start=r.flag("ACTIVE_START"),
        tardy_helm=r.number("TARDY_HELM_THRESHOLD"),
        tardy_nav=r.number("TARDY_NAV_THRESHOLD"),
        sim_instability=r.number("SIM_INSTABILITY"),
        app_tick=r.app_tick(),
    )
    if missing:
        why = " (DEPTH_CONTROL is on; it defaults to true)" if depth_control and any(
            m.startswith(("Z_TO", "PITCH", "MAXPITCH", "MAXELEV")) for m in missing) else ""
        r.problem(None, "pMarinePID does not start: missing " + ", ".join(missing) + why, code=R101,
                  hint="add the missing gains and limits" + (", or set DEPTH_CONTROL = false" if why else ""))
        return None, r.problems
    return config, r.problems


def build_marine_pid(block: ProcessConfig, community: str, rng: random.Random, *,
                     origin: GeoOrigin | None = None) -> MarinePID | list[ConfigProblem]:
    config, problems = pid_config(block)
    if config is None:
        return problems
    app = MarinePID(block.app, config)
    app.config_problems = problems
    return app
