"""uSimMarine: speed, acceleration limits, turning, depth and drift, driven in simulated time."""

from __future__ import annotations

import math

import pytest
from app_helpers import build, problems_of
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.apps.sim_marine import SimMarine, ThrustMap
from ivpc.runtime.moosdb import MoosApp, Scheduler


class Actuator(MoosApp):
    """Posts fixed actuator values every tick (stands in for pMarinePID)."""

    def __init__(self, values: dict[str, float | str], tick: float = 10.0) -> None:
        super().__init__("actuator", tick)
        self.values = values

    def iterate(self) -> None:
        for var, value in self.values.items():
            self.notify(var, value)


def run_sim(body: str, actuators: dict[str, float | str], seconds: float, app: str = "uSimMarine") -> Scheduler:
    sched = Scheduler()
    sched.add(Actuator(actuators))
    sim = build(app, body)
    sched.add(sim)
    sched.run_until(seconds)
    return sched


def nav(sched: Scheduler, name: str) -> float:
    value = sched.db.value(f"NAV_{name}")
    assert isinstance(value, float), name
    return value


BASE = "AppTick = 10\nSTART_X = 0\nSTART_Y = 0\nSTART_HEADING = 90\nPREFIX = NAV"


def test_start_pose_is_published_before_any_thrust() -> None:
    sched = run_sim("AppTick = 10\nSTART_X = 12\nSTART_Y = -5\nSTART_HEADING = 180\nSTART_DEPTH = 3\nPREFIX = NAV", {}, 0.0)
    assert (nav(sched, "X"), nav(sched, "Y"), nav(sched, "HEADING"), nav(sched, "DEPTH")) == (12.0, -5.0, 180.0, 3.0)
    assert nav(sched, "SPEED") == 0.0


def test_default_prefix_is_usm() -> None:
    sched = run_sim("AppTick = 10", {}, 0.0)
    assert sched.db.value("USM_X") == 0.0 and sched.db.value("NAV_X") is None


def test_full_thrust_reaches_five_metres_per_second_and_moves_along_heading() -> None:
    sched = run_sim(BASE, {"DESIRED_THRUST": 100.0, "DESIRED_RUDDER": 0.0}, 30.0)
    assert nav(sched, "SPEED") == pytest.approx(5.0, abs=0.01)
    assert nav(sched, "HEADING") == pytest.approx(90.0)
    assert abs(nav(sched, "Y")) < 1e-9
    # Heading 90 is east: ~30 s at up to 5 m/s, less the half-step lag of the speed.
    assert 140.0 < nav(sched, "X") < 150.0


def test_acceleration_limit_makes_speed_ramp_linearly() -> None:
    sched = run_sim(BASE + "\nMAX_ACCELERATION = 0.5", {"DESIRED_THRUST": 100.0}, 4.0)
    # Target 5 m/s, limited to 0.5 m/s^2 above the stored speed; the stored speed is the mean of
    # the old and the new one (today's half-step lag), so it ramps at half the limit: 1.0 after 4 s.
    assert nav(sched, "SPEED") == pytest.approx(1.0, abs=1e-9)
    sched.run_until(8.0)
    assert nav(sched, "SPEED") == pytest.approx(2.0, abs=1e-9)


def test_deceleration_default_is_half_a_metre_per_second_squared() -> None:
    sched = Scheduler()
    act = Actuator({"DESIRED_THRUST": 100.0})
    sched.add(act)
    sim = build("uSimMarine", BASE)
    sched.add(sim)
    sched.run_until(40.0)
    assert nav(sched, "SPEED") == pytest.approx(5.0, abs=0.01)
    act.values = {"DESIRED_THRUST": 0.0}
    sched.run_until(44.0)
    # Coasting down, limited to 0.5 m/s^2 below the stored speed: like acceleration, the stored
    # (mean) speed falls at half the limit, 0.25 m/s per second.
    assert nav(sched, "SPEED") == pytest.approx(4.0, abs=0.01)
    sched.run_until(61.0)
    assert nav(sched, "SPEED") == 0.0


def test_deceleration_parameter_and_manual_alias() -> None:
    fast = run_sim(BASE + "\nMAX_DECELERATION = 0", {"DESIRED_THRUST": 0.0}, 1.0)
    assert nav(fast, "SPEED") == 0.0
    sim = build("uSimMarine", BASE + "\nDECELERATION = 0.1")
    assert isinstance(sim, SimMarine) and sim.config.max_deceleration == 0.1


def test_turn_rate_from_rudder() -> None:
    # Speed ~5, thrust 50 (no thrust scaling), rudder 50, turn rate 70: 35 deg/s... with the
    # turning penalty the speed drops, but the heading rate does not depend on speed here.
    sched = run_sim(BASE + "\nSTART_SPEED = 2\nTHRUST_MAP = 0:0,50:2,100:4", {"DESIRED_THRUST": 50.0, "DESIRED_RUDDER": 10.0}, 2.0)
    # dh/dt = rudder * turn_rate/100 * thrust/50 = 10 * 0.7 * 1 = 7 deg/s, clockwise.
    assert nav(sched, "HEADING") == pytest.approx(90.0 + 14.0, abs=1e-6)


def test_negative_rudder_turns_port_and_thrust_scales_the_rate() -> None:
    sched = run_sim(BASE + "\nSTART_SPEED = 2", {"DESIRED_THRUST": 100.0, "DESIRED_RUDDER": -10.0}, 1.0)
    assert nav(sched, "HEADING") == pytest.approx(90.0 - 14.0, abs=1e-6)


def test_no_turn_when_stopped() -> None:
    sched = run_sim(BASE, {"DESIRED_THRUST": 0.0, "DESIRED_RUDDER": 100.0}, 3.0)
    assert nav(sched, "HEADING") == 90.0


def test_depth_rises_with_buoyancy_when_stopped_and_stays_at_or_below_surface() -> None:
    sched = run_sim(BASE + "\nSTART_DEPTH = 10", {"DESIRED_THRUST": 0.0}, 20.0)
    assert nav(sched, "DEPTH") == pytest.approx(10.0 - 0.025 * 20.0)
    shallow = run_sim(BASE + "\nSTART_DEPTH = 0.1\nBUOYANCY_RATE = 0.05", {}, 20.0)
    assert nav(shallow, "DEPTH") == 0.0


def test_elevator_builds_up_the_dive_rate_through_the_pitch() -> None:
    sched = run_sim(BASE + "\nSTART_SPEED = 2\nTHRUST_MAP = 0:0,40:2,100:2",
                    {"DESIRED_THRUST": 40.0, "DESIRED_ELEVATOR": 10.0}, 2.0)
    # At 2 m/s (= MAX_DEPTH_RATE_SPEED) 10 % elevator adds 0.05 m/s of vertical rate per step on
    # top of the rate the pitch carries over: after n steps of 0.1 s the rate is 0.05 n, so the
    # depth is 0.1 * (0.05 n(n+1)/2 - 0.025 n) and the pitch -asin(0.05 n / 2).
    n = 20
    assert nav(sched, "DEPTH") == pytest.approx(0.1 * (0.05 * n * (n + 1) / 2 - 0.025 * n))
    assert nav(sched, "PITCH") == pytest.approx(-math.asin(0.05 * n / 2.0))


def test_slow_speed_reduces_the_elevator_rate() -> None:
    sched = run_sim(BASE + "\nSTART_SPEED = 0.5\nTHRUST_MAP = 0:0,10:0.5,100:0.5",
                    {"DESIRED_THRUST": 10.0, "DESIRED_ELEVATOR": 10.0}, 1.0)
    # sqrt(0.5 / 2) = 0.5 of the 0.5 m/s maximum: 0.025 m/s per step.
    n = 10
    assert nav(sched, "DEPTH") == pytest.approx(0.1 * (0.025 * n * (n + 1) / 2 - 0.025 * n))


def test_rise_elevator_brings_the_vehicle_up_nose_up() -> None:
    sched = run_sim(BASE + "\nSTART_DEPTH = 3\nSTART_SPEED = 2\nTHRUST_MAP = 0:0,40:2,100:2",
                    {"DESIRED_THRUST": 40.0, "DESIRED_ELEVATOR": -20.0}, 5.0)
    assert nav(sched, "DEPTH") == 0.0
    assert nav(sched, "PITCH") > 0.0  # nose up


def test_drift_moves_a_stopped_vehicle_and_shows_over_ground() -> None:
    sched = run_sim(BASE, {}, 0.0)
    sched = Scheduler()
    sched.add(Actuator({"USM_FORCE_VECTOR": "0,0.5"}, tick=1.0))
    sched.add(build("uSimMarine", BASE))
    sched.run_until(10.0)
    # North at 0.5 m/s for 10 s; the first post reaches the sim at t=0.
    assert nav(sched, "Y") == pytest.approx(5.0)
    assert nav(sched, "X") == pytest.approx(0.0, abs=1e-9)
    assert nav(sched, "SPEED") == 0.0
    assert nav(sched, "SPEED_OVER_GROUND") == pytest.approx(0.5)
    assert nav(sched, "HEADING_OVER_GROUND") == pytest.approx(0.0)
    summary = sched.db.value("USM_FSUMMARY")
    assert summary == "ang=0.00,mag=0.50,xmag=0.000,ymag=0.500"


def test_drift_vector_add_accumulates_and_config_force() -> None:
    sched = Scheduler()
    sched.add(Actuator({"USM_FORCE_VECTOR_ADD": "90,0.1"}, tick=1.0))
    sched.add(build("uSimMarine", BASE + "\nFORCE_Y = -1"))
    sched.run_until(2.0)
    # Posts at t=0,1,2 reach the sim before it integrates the step that ends then: force x is
    # 0.1 on (0,0.9], 0.2 on (0.9,1.9], 0.3 on (1.9,2]; y is -1 throughout.
    assert nav(sched, "X") == pytest.approx(0.1 * 0.9 + 0.2 * 1.0 + 0.3 * 0.1)
    assert nav(sched, "Y") == pytest.approx(-2.0)


def test_dual_state_publishes_ground_truth_with_forces() -> None:
    sched = Scheduler()
    sched.add(build("uSimMarine", BASE + "\nDUAL_STATE = true\nFORCE_X = 1"))
    sched.run_until(3.0)
    assert sched.db.value("NAV_X") == 0.0
    assert sched.db.value("NAV_GT_X") == pytest.approx(3.0)


def test_pause_freezes_the_model() -> None:
    sched = Scheduler()
    act = Actuator({"DESIRED_THRUST": 100.0})
    sched.add(act)
    sched.add(build("uSimMarine", BASE + "\nSIM_PAUSE = true"))
    sched.run_until(5.0)
    assert nav(sched, "X") == 0.0
    act.values = {"DESIRED_THRUST": 100.0, "USM_SIM_PAUSED": "false"}
    sched.run_until(10.0)
    assert nav(sched, "X") > 5.0


def test_start_pos_forms_and_reset() -> None:
    sched = run_sim("AppTick = 10\nPREFIX = NAV\nSTART_POS = 0, -20, 180, 0", {}, 0.0)
    assert (nav(sched, "Y"), nav(sched, "HEADING")) == (-20.0, 180.0)
    sched = run_sim("AppTick = 10\nPREFIX = NAV\nSTART_POS = x=5, y=6, heading=45, speed=1, depth=2", {}, 0.0)
    assert (nav(sched, "X"), nav(sched, "HEADING"), nav(sched, "DEPTH")) == (5.0, 45.0, 2.0)
    sched = Scheduler()
    sched.add(Actuator({"USM_RESET": "x=100,y=100"}, tick=1.0))
    sched.add(build("uSimMarine", "AppTick = 10\nPREFIX = NAV"))
    sched.run_until(0.5)
    assert (nav(sched, "X"), nav(sched, "Y")) == (100.0, 100.0)
    assert sched.db.value("USM_RESET_COUNT") == 1.0


def test_lat_lon_published_with_an_origin() -> None:
    from ivpc.geometry import GeoOrigin

    sched = Scheduler()
    sched.add(build("uSimMarine", "PREFIX = NAV\nSTART_Y = 1000", origin=GeoOrigin(43.8253, -70.3304)))
    sched.run_until(0.0)
    lat = sched.db.value("NAV_LAT")
    assert isinstance(lat, float) and lat == pytest.approx(43.8253 + 1000 / 111195.0, abs=1e-6)
    assert sched.db.value("NAV_LONG") == pytest.approx(-70.3304)


def test_thrust_map_interpolation_reflection_and_plateau() -> None:
    tmap = ThrustMap(((20.0, 1.0), (40.0, 2.0), (60.0, 2.5)))
    assert tmap.speed(10.0) == pytest.approx(0.5)
    assert tmap.speed(50.0) == pytest.approx(2.25)
    assert tmap.speed(90.0) == 2.5
    assert tmap.speed(-30.0) == 0.0
    assert ThrustMap(tmap.points, reflect=True).speed(-30.0) == pytest.approx(-1.5)
    assert ThrustMap(((-50.0, -1.0),)).speed(-25.0) == pytest.approx(-0.5)
    assert ThrustMap().speed(60.0) == 3.0
    assert ThrustMap().speed(150.0) == 5.0


def test_v22_posts_every_second_iteration_and_scales_turns_by_speed() -> None:
    sched = Scheduler()
    sched.add(Actuator({"DESIRED_THRUST": 50.0, "DESIRED_RUDDER": 10.0}))
    sim = build("uSimMarineV22", BASE + "\nSTART_SPEED = 2\nTHRUST_MAP = 0:0,50:2,100:4\nTURN_SPD_LOSS = 0")
    writes: list[float] = []
    sched.db.observers.append(lambda m: writes.append(m.time) if m.var == "NAV_X" else None)
    sched.add(sim)
    sched.run_until(2.0)
    assert writes == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0])
    # 7 deg/s scaled by speed/5 = 0.4: 2.8 deg/s for 2 s.
    assert nav(sched, "HEADING") == pytest.approx(90.0 + 5.6, abs=1e-6)


def test_bad_values_are_reported_and_defaults_kept() -> None:
    problems = problems_of("uSimMarine", "START_HEADING = south\nTHRUST_MAP = 0:0,20\nMAX_DECELERATION = fast")
    messages = " | ".join(p.message for p in problems)
    assert len(problems) == 3, messages
    assert "south" in messages and "THRUST_MAP" in messages and "fast" in messages
    assert all(p.code.code == "R100" for p in problems)
    first = problems[0]
    assert first.param is not None and first.diagnostic().span is not None
    assert first.diagnostic().span.line == 3  # type: ignore[union-attr]


@settings(max_examples=40, deadline=None)
@given(heading=st.floats(0, 359.9), thrust=st.floats(1, 100), tick=st.sampled_from([4.0, 10.0, 20.0]),
       steps=st.integers(1, 60))
def test_straight_run_matches_the_closed_form(heading: float, thrust: float, tick: float, steps: int) -> None:
    """No rudder, no limits: the stored speed halves its gap to the target each step, and the
    vehicle moves along its heading by the sum of the step speeds."""
    sched = Scheduler()
    sched.add(Actuator({"DESIRED_THRUST": thrust}, tick=tick))
    sched.add(build("uSimMarine", f"AppTick = {tick}\nPREFIX = NAV\nSTART_HEADING = {heading!r}"))
    sched.run_until(steps / tick)
    target, dt = thrust / 20.0, 1.0 / tick
    speed = distance = 0.0
    for _ in range(steps):
        new = (target + speed) / 2.0
        distance += new * dt  # the step moves at the mean speed, which is the new stored speed
        speed = new
    assert nav(sched, "SPEED") == pytest.approx(round(speed, 2), abs=1e-9)
    dx, dy = nav(sched, "X"), nav(sched, "Y")
    assert math.hypot(dx, dy) == pytest.approx(distance, rel=1e-9, abs=1e-9)
    assert dx == pytest.approx(distance * math.sin(math.radians(heading)), abs=1e-6)
    assert dy == pytest.approx(distance * math.cos(math.radians(heading)), abs=1e-6)


@settings(max_examples=40, deadline=None)
@given(points=st.lists(st.tuples(st.floats(1, 100), st.floats(0, 10)), min_size=1, max_size=6),
       a=st.floats(-100, 100), b=st.floats(-100, 100))
def test_thrust_map_is_monotone_for_ascending_speeds(points: list[tuple[float, float]], a: float, b: float) -> None:
    ordered = sorted(points)
    speeds = sorted(s for _, s in ordered)
    tmap = ThrustMap(tuple((t, s) for (t, _), s in zip(ordered, speeds, strict=True)), reflect=True)
    low, high = min(a, b), max(a, b)
    assert tmap.speed(low) <= tmap.speed(high) + 1e-12
    assert tmap.speed(-high) == pytest.approx(-tmap.speed(high))


def test_repeated_parameter_first_line_wins_as_in_todays_app() -> None:
    sim = build("uSimMarine", "START_X = 5\nSTART_X = 7\nSTART_POS = x=9\nPREFIX = NAV\nPREFIX = OTHER")
    assert isinstance(sim, SimMarine)
    assert sim.config.start.x == 5.0 and sim.config.prefix == "NAV"
