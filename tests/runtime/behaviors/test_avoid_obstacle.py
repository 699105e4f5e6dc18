"""BHV_AvoidObstacleV24: the heading utilities, the weight, the side lock, completion, the flags,
the failure modes, and spawning from pObstacleMgr alerts in the real engine; one scenario against
numbers measured on the real pHelmIvP 24.8 (oracle-helm-check, the same world)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ivpc.runtime.behaviors.avoid_obstacle import AvoidObstacleV24
from ivpc.runtime.helm import HelmConfig
from ivpc.runtime.helm_script import helm_from_bhv_text, parse_script, run_helm
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain
from ivpc.runtime.runner import Poke, RunOptions, run_missions

SQUARE = "pts={-5,20:5,20:5,30:-5,30},label=ob1"
BASE = {"poly": SQUARE, "min_util_cpa_dist": "3", "max_util_cpa_dist": "8", "allowable_ttc": "10",
        "pwt_inner_dist": "10", "pwt_outer_dist": "40", "completed_dist": "45", "holonomic_ok": "true"}


def ray_cpa(x: float, y: float, heading: float) -> float:
    """Closest approach of the ray from (x, y) to SQUARE, by brute force along the ray."""
    best = math.inf
    for k in range(4001):
        px = x + k * 0.02 * math.sin(math.radians(heading))
        py = y + k * 0.02 * math.cos(math.radians(heading))
        dx = max(-5 - px, 0.0, px - 5)
        dy = max(20 - py, 0.0, py - 30)
        best = min(best, math.hypot(dx, dy))
    return best


def test_heading_utilities_follow_the_closest_approach_of_each_ray(make, util) -> None:
    bhv, helm = make(AvoidObstacleV24, BASE)
    helm.nav(0, 0, heading=0, speed=2)
    step = helm.step(bhv)
    assert step.function is not None
    for heading in (0, 10, 20, 30, 40, 60, 90, 330, 300):
        cpa = ray_cpa(0, 0, heading)
        expected = 0.0 if cpa <= 3 else 100.0 if cpa >= 8 else 100 * (cpa - 3) / 5
        # Pieces of 3 courses x 3 speeds fit linearly: a few points off at the corners of the ramp.
        assert util(step.function, course=heading, speed=2.0) == pytest.approx(expected, abs=8), heading
    # speed plays no part
    assert util(step.function, course=45, speed=0.0) == pytest.approx(util(step.function, course=45, speed=4.0), abs=1)


def test_weight_is_the_range_share_and_no_discount_when_the_obstacle_straddles_north(make) -> None:
    bhv, helm = make(AvoidObstacleV24, BASE)
    helm.nav(0, 0.072817, heading=0, speed=0)  # range 19.927183: the real helm weighed this 66.90939
    function = helm.step(bhv).function
    assert function is not None and function.pwt == pytest.approx(66.90939, abs=1e-4)


def test_weight_is_discounted_by_the_bearing_off_the_heading(make) -> None:
    bhv, helm = make(AvoidObstacleV24, {**BASE, "poly": "pts={20,-5:30,-5:30,5:20,5},label=ob2"})
    helm.nav(0, 0, heading=0, speed=0)  # obstacle due east, span 76..104 degrees: theta = 76
    function = helm.step(bhv).function
    assert function is not None
    pct = (40 - 20) / 30
    assert function.pwt == pytest.approx(100 * pct * math.cos(math.radians(math.degrees(math.atan2(20, 5)))), abs=0.01)


def test_no_function_when_aft_beyond_outer_range_or_too_far_completes(make) -> None:
    bhv, helm = make(AvoidObstacleV24, BASE)
    helm.nav(0, 0, heading=180, speed=2)  # obstacle more than 20 degrees abaft the beam
    assert helm.step(bhv).function is None
    helm.nav(0, -15, heading=0, speed=2)  # range 35 < 40 but ahead: relevant
    assert helm.step(bhv).function is not None
    helm.nav(0, -25, heading=0, speed=2)  # range 45: beyond pwt_outer_dist, not yet completed
    step = helm.step(bhv)
    assert step.function is None and not step.completed
    helm.nav(0, -26, heading=0, speed=2)  # range 46 > completed_dist
    step = helm.step(bhv)
    assert step.completed and step.function is None


def test_the_obstacle_managers_resolution_completes_the_behavior_of_that_id(make) -> None:
    bhv, helm = make(AvoidObstacleV24, {**BASE, "id": "ob1"})
    helm.nav(0, 0, heading=0, speed=2)
    helm.set(OBM_RESOLVED="ob7")
    step = helm.step(bhv)
    assert not step.completed and step.values("NOTED_RESOLVED") == ["ob7"]
    helm.set(OBM_RESOLVED="ob1")
    assert helm.step(bhv).completed


def test_without_the_utility_range_the_helm_all_stops_once_relevant(make) -> None:
    bhv, helm = make(AvoidObstacleV24, {"poly": SQUARE, "holonomic_ok": "true"})
    helm.nav(0, 0, heading=180, speed=2)  # the obstacle astern: not relevant, nothing happens
    assert helm.step(bhv).errors == []
    helm.nav(0, 0, heading=0, speed=2)
    step = helm.step(bhv)
    assert step.warnings == ["Unable to init AOF_AvoidObstacleV24:min_util_cpa is not set"]
    assert step.errors == ["Allstop: Obstacle Breached"]
    quiet, helm2 = make(AvoidObstacleV24, {"poly": SQUARE, "holonomic_ok": "true", "allstop_on_breach": "false"})
    helm2.nav(0, 0, heading=0, speed=2)
    step = helm2.step(quiet)
    assert step.errors == [] and "Obstacle Breached" in step.warnings


def test_inside_the_obstacle_is_a_breach(make) -> None:
    bhv, helm = make(AvoidObstacleV24, BASE)
    helm.nav(0, 25, heading=0, speed=2)
    step = helm.step(bhv)
    assert step.errors == ["Allstop: Obstacle Breached"] and step.function is None


def test_close_and_relevant_the_passing_side_is_locked(make, util) -> None:
    bhv, helm = make(AvoidObstacleV24, BASE)
    helm.nav(-2, 8, heading=10, speed=2)  # range 12: relevance above 0.6; centre at relative bearing ~356
    function = helm.step(bhv).function
    assert function is not None and bhv.side_lock
    # With the obstacle's centre to port, headings that would put it to starboard (a turn to port,
    # round its west side) are ruled out, even where their ray clears the obstacle.
    assert util(function, course=270, speed=2.0) == pytest.approx(0.0, abs=1)
    assert util(function, course=90, speed=2.0) == pytest.approx(100.0, abs=1)
    helm.nav(0, -18, heading=0, speed=2)  # range 38: relevance 0.067, below 0.1: unlocked
    helm.step(bhv)
    assert bhv.side_lock == ""


def test_range_and_cpa_flags(make) -> None:
    bhv, helm = make(AvoidObstacleV24, {**BASE, "rng_flag": "<15 NEAR = $[RNG]", "cpa_flag": "PASSED = $[OID] at $[CPA]"})
    posted: list[tuple[str, object]] = []
    for y in (0, 3, 6, 9, 12, 15):  # closing in on the obstacle's south side (range 20 -> 5)
        helm.nav(12, y, heading=0, speed=2)
        posted += helm.step(bhv).posts
    for y in (20, 25, 35, 45):  # passing it to the east (range 7), then opening
        helm.nav(12, y, heading=0, speed=2)
        posted += helm.step(bhv).posts
    near = [v for var, v in posted if var == "NEAR"]
    assert near and all(isinstance(v, float) and v < 15 for v in near)  # a lone macro posts a number
    assert [v for var, v in posted if var == "PASSED"] == ["ob1 at 7"]


def test_distances_out_of_order_refuse_the_later_line_defaults_move(make) -> None:
    bhv, _ = make(AvoidObstacleV24)
    assert bhv.set_param("pwt_outer_dist", "20") is None
    assert bhv.set_param("pwt_inner_dist", "30") is not None  # both set: refused
    fresh, _ = make(AvoidObstacleV24)
    assert fresh.set_param("completed_dist", "20") is None  # the default outer (50) moves silently
    assert fresh.dist["pwt_outer_dist"] == 20 and fresh.dist["pwt_inner_dist"] == 10
    assert fresh.set_param("id", "a") is None and fresh.set_param("id", "b") is not None


def test_a_spawn_template_asks_the_obstacle_manager_for_alerts(make) -> None:
    bhv, helm = make(AvoidObstacleV24, {**BASE, "pwt_outer_dist": "25"}, name="avd_")
    bhv.templating, bhv.updates_var = "spawn", "OBSTACLE_ALERT"
    helm.nav(0, -100)
    step = helm.step(bhv, runnable=False)
    assert step.values("OBM_ALERT_REQUEST") == ["name=avd_,update_var=OBSTACLE_ALERT,alert_range=25"]


def test_the_holonomic_model_warning_unless_silenced(make) -> None:
    loud, helm = make(AvoidObstacleV24, {**BASE, "holonomic_ok": "false"})
    helm.nav(0, -100)
    assert "holo plat_model not best. Set holonomic_ok=true to silence" in helm.step(loud).warnings


ALERTED = """
Behavior = BHV_Waypoint
{
  name   = go
  speed  = 2
  points = 0,100
}
Behavior = BHV_AvoidObstacleV24
{
  name       = avd_
  pwt        = 500
  templating = spawn
  updates    = OBSTACLE_ALERT
  min_util_cpa_dist = 3
  max_util_cpa_dist = 8
  allowable_ttc     = 5
  pwt_outer_dist    = 30
  completed_dist    = 35
  holonomic_ok      = true
}
"""


def test_the_engine_spawns_one_behavior_per_alert_and_the_resolution_kills_it() -> None:
    domain = IvPDomain((DomainVar("course", 0.0, 359.0, 360), DomainVar("speed", 0.0, 4.0, 21)))
    helm, diags = helm_from_bhv_text(ALERTED, HelmConfig(domain=domain, start_engaged=True))
    assert not diags
    alert = "name=avd_ob_0#poly=pts={-5,20:5,20:5,30:-5,30},label=ob_0#id=ob_0"
    script, problems = parse_script({"until": 8, "posts": [
        {"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 2}},
        {"t": 2, "var": "OBSTACLE_ALERT", "value": alert},
        {"t": 5, "var": "OBM_RESOLVED", "value": "ob_0"},
    ]})
    assert script is not None and not problems
    run = run_helm(helm, script)
    assert run.values("OBM_ALERT_REQUEST") == ["name=avd_,update_var=OBSTACLE_ALERT,alert_range=30"]
    events = [str(v) for v in run.values("IVPHELM_LIFE_EVENT")]
    assert any("event=spawn,bname=avd_ob_0" in e for e in events)
    assert any("event=death,bname=avd_ob_0" in e for e in events)
    headings = [m.value for m in run.messages if m.var == "DESIRED_HEADING" and 2.5 < m.time < 5]
    assert headings and all(isinstance(h, float) and 20 < h < 340 for h in headings)  # turned off the straight line
    after = [m.value for m in run.messages if m.var == "DESIRED_HEADING" and m.time > 6]
    assert after and all(h == 0.0 for h in after)  # resolved: the waypoint alone, straight at (0,100)


# The real pHelmIvP 24.8 in oracle-helm-check's world (uSimMarineV22 at 0,0 heading 0, its
# pMarinePIDV22 gains), BASE plus a waypoint to (0,100) and `cpa_flag = CPA_OB=$[CPA],$[OID],$[SIDE]`:
# it posted CPA_OB = 6.605,ob1,star 14.69 s after DEPLOY, DESIRED_HEADING 320 at 2.5 s, 288 at 9.9 s,
# 359 at 14.9 s, back to 13-14 degrees after 25 s.
WORLD = """ServerHost = localhost
ServerPort = 9000
Community  = alpha
LatOrigin  = 43.825300
LongOrigin = -70.330400
ProcessConfig = ANTLER
{
  Run = MOOSDB @ NewConsole = false
  Run = uSimMarineV22 @ NewConsole = false
  Run = pMarinePIDV22 @ NewConsole = false
  Run = pHelmIvP @ NewConsole = false
}
ProcessConfig = pHelmIvP
{
  AppTick   = 4
  CommsTick = 4
  Behaviors = test.bhv
  Domain    = course:0:359:360
  Domain    = speed:0:5:26
}
ProcessConfig = uSimMarineV22
{
  AppTick   = 10
  CommsTick = 10
  start_pos  = x=0, y=0, heading=0, speed=0
  prefix     = NAV
  turn_rate  = 95
  thrust_map = 0:0, 20:1, 40:2, 60:3, 80:4, 100:5
}
ProcessConfig = pMarinePIDV22
{
  AppTick   = 10
  CommsTick = 10
  depth_control = false
  yaw_pid_kp = 0.9
  yaw_pid_kd = 0.3
  yaw_pid_ki = 0.3
  yaw_pid_integral_limit = 0.07
  speed_pid_kp = 1.0
  speed_pid_kd = 0.0
  speed_pid_ki = 0.0
  speed_pid_integral_limit = 0.07
  maxrudder = 100
  maxthrust = 100
  speed_factor = 20
}
"""


def test_one_obstacle_against_the_real_helm(tmp_path: Path) -> None:
    params = "\n".join(f"  {k} = {v}" for k, v in BASE.items())
    (tmp_path / "test.bhv").write_text(
        "Behavior = BHV_Waypoint\n{\n  name = wpt\n  speed = 2\n  points = 0,100\n}\n"
        f"Behavior = BHV_AvoidObstacleV24\n{{\n  name = tst\n{params}\n  cpa_flag = CPA_OB=$[CPA],$[OID],$[SIDE]\n}}\n")
    (tmp_path / "test.moos").write_text(WORLD)
    options = RunOptions(duration=32.0, pokes=(Poke(0.0, "DEPLOY", "true"), Poke(0.0, "MOOS_MANUAL_OVERRIDE", "false")))
    result, diags = run_missions([str(tmp_path / "test.moos")], options)
    assert result is not None, [d.message for d in diags]
    record = result.community("alpha")
    [(when, cpa)] = [(m.time, str(m.value)) for m in record.messages if m.var == "CPA_OB"]
    distance, label, side = cpa.split(",")
    assert (label, side) == ("ob1", "star")
    assert float(distance) == pytest.approx(6.605, abs=0.5) and when == pytest.approx(14.69, abs=1.0)
    heading = {round(m.time, 1): float(m.value) for m in record.messages if m.var == "DESIRED_HEADING"}

    def at(t: float) -> float:
        return next(v for k, v in sorted(heading.items()) if k >= t)

    assert at(2.5) == pytest.approx(320, abs=5) and at(9.9) == pytest.approx(288, abs=10)
    assert at(14.9) == pytest.approx(355, abs=12) and at(28.0) == pytest.approx(13, abs=4)
