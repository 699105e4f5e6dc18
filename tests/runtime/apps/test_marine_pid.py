"""pMarinePID: closed-loop convergence with the simulator, limits, engagement and the tardy cut-off."""

from __future__ import annotations

import math

import pytest
from app_helpers import build, problems_of

from ivpc.runtime.apps.marine_pid import Gains, MarinePID, ScalarPID, angle180
from ivpc.runtime.moosdb import Message, MoosApp, Scheduler

GAINS = """AppTick = 20
DEPTH_CONTROL = false
ACTIVE_START = true
YAW_PID_KP = 1.2
YAW_PID_KD = 0.0
YAW_PID_KI = 0.3
YAW_PID_INTEGRAL_LIMIT = 0.07
SPEED_PID_KP = 1.0
SPEED_PID_KD = 0.0
SPEED_PID_KI = 0.0
SPEED_PID_INTEGRAL_LIMIT = 0.07
MAXRUDDER = 100
MAXTHRUST = 100
"""

DELTA_DEPTH = """
Z_TO_PITCH_PID_KP = 0.12
Z_TO_PITCH_PID_KD = 0.0
Z_TO_PITCH_PID_KI = 0.004
Z_TO_PITCH_PID_INTEGRAL_LIMIT = 0.05
PITCH_PID_KP = 0.5
PITCH_PID_KD = 1.0
PITCH_PID_KI = 0.0
PITCH_PID_INTEGRAL_LIMIT = 0.0
MAXPITCH = 15
MAXELEVATOR = 13
"""


class FakeHelm(MoosApp):
    """Posts DESIRED_* every tick until `stop_at`."""

    def __init__(self, desired: dict[str, float], stop_at: float = float("inf")) -> None:
        super().__init__("helm", 4.0)
        self.desired = desired
        self.stop_at = stop_at

    def iterate(self) -> None:
        if self.now() < self.stop_at:
            for var, value in self.desired.items():
                self.notify(var, value)


def loop(pid_body: str, desired: dict[str, float], sim_body: str = "START_HEADING = 90", *,
         stop_at: float = float("inf")) -> tuple[Scheduler, list[Message]]:
    sched = Scheduler()
    sched.add(FakeHelm(desired, stop_at))
    sched.add(build("pMarinePID", pid_body))
    sched.add(build("uSimMarine", "AppTick = 10\nPREFIX = NAV\n" + sim_body))
    posts: list[Message] = []
    sched.db.observers.append(lambda m: posts.append(m) if m.source == "pMarinePID" else None)
    return sched, posts


def value(sched: Scheduler, var: str) -> float:
    v = sched.db.value(var)
    assert isinstance(v, float), var
    return v


def test_heading_converges_turning_the_short_way() -> None:
    sched, posts = loop(GAINS + "SPEED_FACTOR = 20", {"DESIRED_HEADING": 0.0, "DESIRED_SPEED": 2.0})
    sched.run_until(3.0)
    rudders = [m.value for m in posts if m.var == "DESIRED_RUDDER"]
    # From 90 to 0 is a port turn: negative rudder.
    assert min(rudders) < -50.0 and max(rudders) <= 0.0
    sched.run_until(40.0)
    assert abs(angle180(value(sched, "NAV_HEADING"))) < 1.0
    assert value(sched, "DESIRED_THRUST") == pytest.approx(40.0)


def test_starboard_turn_has_positive_rudder() -> None:
    sched, posts = loop(GAINS + "SPEED_FACTOR = 20", {"DESIRED_HEADING": 135.0, "DESIRED_SPEED": 2.0})
    sched.run_until(1.0)
    assert all(isinstance(m.value, float) and m.value >= 0 for m in posts if m.var == "DESIRED_RUDDER")
    sched.run_until(40.0)
    assert value(sched, "NAV_HEADING") == pytest.approx(135.0, abs=1.0)


def test_speed_converges_in_closed_loop_without_speed_factor() -> None:
    sched, _ = loop(GAINS, {"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 2.0})
    sched.run_until(60.0)
    assert value(sched, "NAV_SPEED") == pytest.approx(2.0, abs=0.05)
    # The default thrust map (speed = thrust/20) needs 40 % thrust for 2 m/s.
    assert value(sched, "DESIRED_THRUST") == pytest.approx(40.0, abs=1.0)


def test_depth_converges_with_delta_gains() -> None:
    body = GAINS.replace("DEPTH_CONTROL = false", "DEPTH_CONTROL = true") + DELTA_DEPTH + "SPEED_FACTOR = 20"
    sched, posts = loop(body, {"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 2.0, "DESIRED_DEPTH": 10.0})
    sched.run_until(5.0)
    elevators = [m.value for m in posts if m.var == "DESIRED_ELEVATOR"]
    # Too shallow: the desired pitch saturates at -MAXPITCH (15 deg) and the pitch loop (kp 0.5)
    # asks for 7.5 deg of dive elevator, inside MAXELEVATOR (13).
    assert max(elevators) == pytest.approx(7.5)
    sched.run_until(20.0)
    # Nose down at about MAXPITCH (15 deg) while far too shallow.
    assert math.degrees(value(sched, "NAV_PITCH")) == pytest.approx(-15.0, abs=1.0)
    sched.run_until(300.0)
    assert value(sched, "NAV_DEPTH") == pytest.approx(10.0, abs=0.01)
    # Holding depth, the pitch is what cancels the buoyancy: -sin(pitch) * 2 m/s = 0.025 m/s.
    assert value(sched, "NAV_PITCH") == pytest.approx(-math.asin(0.025 / 2.0), abs=1e-4)


def test_delta_loiter_speed_reaches_fifteen_metres() -> None:
    """Delta D1: at its loiter speed 1.2 m/s the vehicle settles at the ConstantDepth 15 m."""
    body = GAINS.replace("DEPTH_CONTROL = false", "DEPTH_CONTROL = true") + DELTA_DEPTH + "SPEED_FACTOR = 20"
    sched, _ = loop(body, {"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 1.2, "DESIRED_DEPTH": 15.0})
    sched.run_until(120.0)
    assert value(sched, "NAV_DEPTH") == pytest.approx(15.0, abs=0.2)
    sched.run_until(300.0)
    assert value(sched, "NAV_DEPTH") == pytest.approx(15.0, abs=0.01)


def test_rudder_and_thrust_limits() -> None:
    body = GAINS.replace("MAXRUDDER = 100", "MAXRUDDER = 30").replace("MAXTHRUST = 100", "MAXTHRUST = 50")
    sched, posts = loop(body + "SPEED_FACTOR = 20", {"DESIRED_HEADING": 270.0, "DESIRED_SPEED": 3.0})
    sched.run_until(10.0)
    rudders = [abs(float(m.value)) for m in posts if m.var == "DESIRED_RUDDER"]
    thrusts = [float(m.value) for m in posts if m.var == "DESIRED_THRUST"]
    assert max(rudders) == pytest.approx(30.0)
    assert max(thrusts) == 50.0  # 3 m/s x 20 = 60, limited


def test_zero_desired_speed_gives_zero_thrust_and_rudder() -> None:
    sched, _ = loop(GAINS + "SPEED_FACTOR = 20", {"DESIRED_HEADING": 0.0, "DESIRED_SPEED": 0.0})
    sched.run_until(3.0)
    assert value(sched, "DESIRED_THRUST") == 0.0 and value(sched, "DESIRED_RUDDER") == 0.0


def test_tardy_helm_cuts_thrust_after_two_seconds() -> None:
    sched, posts = loop(GAINS + "SPEED_FACTOR = 20", {"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 2.0}, stop_at=5.0)
    sched.run_until(12.0)
    thrust = [(m.time, float(m.value)) for m in posts if m.var == "DESIRED_THRUST"]
    # Last helm post at t=4.75; the PID keeps control while it is at most 2 s old (t <= 6.75).
    assert all(v == 40.0 for t, v in thrust if 1.0 <= t <= 6.75)
    after = [(t, v) for t, v in thrust if t > 6.75]
    assert after == [(6.8, 0.0)]  # zero posted once, then nothing
    sched.run_until(16.0)
    assert value(sched, "NAV_SPEED") == 0.0  # the vehicle coasts to a stop


def test_tardy_nav_cuts_thrust_too() -> None:
    sched = Scheduler()
    sched.add(FakeHelm({"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 2.0}))
    pid = build("pMarinePID", GAINS + "SPEED_FACTOR = 20")
    sched.add(pid)

    class OneNav(MoosApp):
        def iterate(self) -> None:
            if self.now() == 0.0:
                self.notify("NAV_HEADING", 90.0)
                self.notify("NAV_SPEED", 0.0)

    sched.add(OneNav("nav", 10.0))
    sched.run_until(1.0)
    assert value(sched, "DESIRED_THRUST") == 40.0
    sched.run_until(3.0)
    assert value(sched, "DESIRED_THRUST") == 0.0


def test_without_active_start_control_waits_for_manual_override_false() -> None:
    body = GAINS.replace("ACTIVE_START = true", "") + "SPEED_FACTOR = 20"
    sched, posts = loop(body, {"DESIRED_HEADING": 90.0, "DESIRED_SPEED": 2.0})
    sched.run_until(5.0)
    assert [(m.var, m.value) for m in posts] == [("DESIRED_RUDDER", 0.0), ("DESIRED_THRUST", 0.0)]
    sched.db.publish(Message("MOOS_MANUAL_OVERIDE", "false", "viewer", 5.0))
    sched.run_until(6.0)
    assert value(sched, "DESIRED_THRUST") == 40.0
    sched.db.publish(Message("MOOS_MANUAL_OVERIDE", "true", "viewer", 6.0))
    sched.run_until(7.0)
    assert value(sched, "DESIRED_THRUST") == 0.0


def test_missing_gains_stop_the_app() -> None:
    problems = problems_of("pMarinePID", "DEPTH_CONTROL = false\nYAW_PID_KP = 0.5\nMAXRUDDER = 100")
    assert len(problems) == 1 and problems[0].code.code == "R101"
    assert "YAW_PID_KD" in problems[0].message and "MAXTHRUST" in problems[0].message
    # DEPTH_CONTROL defaults to true, as in today's controller: the depth gains are then needed.
    depth = problems_of("pMarinePID", GAINS.replace("DEPTH_CONTROL = false", ""))
    assert depth and "Z_TO_PITCH_PID_KP" in depth[-1].message and "DEPTH_CONTROL" in depth[-1].message


def test_a_bad_gain_is_reported_and_the_app_still_builds() -> None:
    app = build("pMarinePID", GAINS.replace("YAW_PID_KP = 1.2", "YAW_PID_KP = one"))
    assert isinstance(app, MarinePID)
    assert [p.code.code for p in app.config_problems] == ["R100"]
    assert app.config.yaw.kp == 0.0


def test_scalar_pid_integral_limit_derivative_and_repeat_time() -> None:
    pid = ScalarPID(Gains(kp=1.0, kd=0.0, ki=1.0, integral_limit=0.5), output_limit=100.0)
    assert pid.run(2.0, 0.0) == 2.0  # first call: no dt, no integral
    assert pid.run(2.0, 1.0) == 2.5  # integral 2, limited to 0.5
    assert pid.run(5.0, 1.0) == 2.5  # same time: previous output
    d = ScalarPID(Gains(kp=0.0, kd=1.0), output_limit=100.0)
    d.run(0.0, 0.0)
    assert d.run(1.0, 1.0) == 1.0
    assert d.run(1.0, 2.0) == 0.5  # mean of the rates 1 and 0
    for t in range(3, 20):
        d.run(1.0, float(t))
    assert d.run(11.0, 20.0) == pytest.approx(10.0 / 9.0)  # only the last 9 rates count
    capped = ScalarPID(Gains(kp=10.0), output_limit=30.0)
    assert capped.run(-50.0, 0.0) == -30.0
