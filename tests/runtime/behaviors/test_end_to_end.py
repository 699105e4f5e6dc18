"""The real behaviors through the helm engine (ivpc.runtime.helm), against scripted mail."""

from __future__ import annotations

from collections.abc import Sequence

import pytest

from ivpc.diagnostics import Severity
from ivpc.runtime.behaviors import BEHAVIORS
from ivpc.runtime.helm_script import HelmRun, helm_from_bhv_text, parse_script, run_helm

ENGAGE = [{"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"}]


def nav(t: float, x: float, y: float, heading: float = 0.0, speed: float = 0.0) -> dict[str, object]:
    return {"t": t, "nav": {"x": x, "y": y, "heading": heading, "speed": speed}}


def run(text: str, posts: Sequence[dict[str, object]], until: float) -> HelmRun:
    helm, diags = helm_from_bhv_text(text)
    assert not [d for d in diags if d.severity is Severity.ERROR], diags
    script, problems = parse_script(ENGAGE + list(posts))
    assert script is not None, problems
    return run_helm(helm, script, until)


def helm_values(result: HelmRun, var: str) -> list[str | float]:
    return [m.value for m in result.messages if m.var == var and m.source == "pHelmIvP"]


def test_every_seed_behavior_is_registered() -> None:
    assert set(BEHAVIORS) >= {
        "BHV_Waypoint", "BHV_OpRegion", "BHV_Loiter", "BHV_PeriodicSpeed", "BHV_PeriodicSurface",
        "BHV_ConstantDepth", "BHV_ConstantHeading", "BHV_ConstantSpeed", "BHV_GoToDepth", "BHV_MemoryTurnLimit",
        "BHV_StationKeep", "BHV_Timer", "BHV_BearingLine", "BHV_AvoidCollision", "BHV_CutRange", "BHV_Shadow",
        "BHV_Trail",
    }


WAYPT = """
Behavior = BHV_Waypoint
{
  name = waypt_survey
  pwt = 100
  speed = 2.0
  capture_radius = 5
  points = 0,100:100,100
  updates = WPT_UPDATES
  cycleflag = LAP = done
  endflag = RETURN = true
}
"""


def test_waypoint_decides_toward_its_first_point() -> None:
    result = run(WAYPT, [nav(0, 0, 0)], 3.0)
    assert helm_values(result, "DESIRED_HEADING")[-1] == pytest.approx(0.0)
    assert helm_values(result, "DESIRED_SPEED")[-1] == pytest.approx(2.0)
    assert helm_values(result, "WPT_INDEX")[-1] == 0.0


def test_waypoint_completes_with_cycle_and_end_flags() -> None:
    result = run(WAYPT, [nav(0, 0, 0), nav(2, 0, 98), nav(4, 99, 100)], 6.0)
    assert helm_values(result, "LAP") == ["done"]
    assert helm_values(result, "RETURN") == ["true"]
    assert any("death" in str(v) and "waypt_survey" in str(v) for v in helm_values(result, "IVPHELM_LIFE_EVENT"))


def test_bad_update_is_ignored_with_a_warning_and_a_good_one_applies() -> None:
    posts = [nav(0, 0, 0), {"t": 2, "var": "WPT_UPDATES", "value": "speed = fast"},
             {"t": 4, "var": "WPT_UPDATES", "value": "speed = 1.4"}]
    result = run(WAYPT, posts, 6.0)
    warnings = [str(v) for v in helm_values(result, "BHV_WARNING")]
    assert any("waypt_survey" in w and "speed" in w for w in warnings)
    times_speeds = [(m.time, m.value) for m in result.messages if m.var == "DESIRED_SPEED"]
    assert all(v == pytest.approx(2.0) for t, v in times_speeds if t < 4)
    assert times_speeds[-1][1] == pytest.approx(1.4)


def test_avoid_collision_turns_away_from_a_head_on_contact() -> None:
    text = WAYPT + """
Behavior = BHV_AvoidCollision
{
  name = avd_henry
  pwt = 300
  contact = henry
  pwt_inner_dist = 50
  pwt_outer_dist = 200
  time_on_leg = 60
}
"""
    contact = [{"t": 0, "var": f"HENRY_NAV_{k}", "value": v} for k, v in
               (("X", 0.0), ("Y", 60.0), ("HEADING", 180.0), ("SPEED", 2.0), ("UTC", 0.0))]
    result = run(text, [nav(0, 0, 0, 2.0)] + contact, 2.0)
    heading = float(helm_values(result, "DESIRED_HEADING")[-1])
    assert 30 <= heading <= 330  # not straight ahead into the contact any more
    # the contact, last reported at t=0, is extrapolated: 2 s at 2 m/s closer
    assert helm_values(result, "RANGE_AVD")[-1] == pytest.approx(56.0, abs=0.5)


def test_station_keep_and_loiter_run_in_the_engine_domain_order() -> None:
    text = """
Behavior = BHV_StationKeep
{
  name = station
  station_pt = 0,-50
}
"""
    result = run(text, [nav(0, 0, 90)], 2.0)
    assert helm_values(result, "DESIRED_HEADING")[-1] == pytest.approx(180.0)
    assert helm_values(result, "DESIRED_SPEED")[-1] == pytest.approx(2.6, abs=0.11)
    loiter = """
Behavior = BHV_Loiter
{
  name = loiter
  polygon = 0,0:0,100:100,100:100,0
  speed = 1.2
}
"""
    result = run(loiter, [nav(0, 50, -150)], 2.0)
    assert helm_values(result, "LOITER_MODE")[-1] == "acquiring_external"
    assert helm_values(result, "DESIRED_SPEED")[-1] == pytest.approx(1.2)


def test_perpetual_waypoint_goes_round_again_posting_endflags_each_time() -> None:
    text = WAYPT.replace("  updates = WPT_UPDATES\n", "  perpetual = true\n")
    posts = [nav(0, 0, 0), nav(2, 0, 98), nav(4, 99, 100), nav(6, 0, 98), nav(8, 99, 100)]
    result = run(text, posts, 10.0)
    assert helm_values(result, "RETURN") == ["true", "true"]
    assert helm_values(result, "LAP") == ["done", "done"]
    assert not any("death" in str(v) for v in helm_values(result, "IVPHELM_LIFE_EVENT"))


def test_spawned_avoid_collision_acts_then_completes_when_the_contact_is_far() -> None:
    text = WAYPT + """
Behavior = BHV_AvoidCollision
{
  name = avd_
  pwt = 200
  templating = spawn
  updates = CONTACT_INFO
  contact = to-be-set
  pwt_inner_dist = 20
  pwt_outer_dist = 50
  completed_dist = 75
  endflag = CONTACT_RESOLVED = $[CONTACT]
}
"""
    # henry reports every half second: 30 m ahead until t=4, then 400 m away
    contact = [{"t": t / 2, "var": f"HENRY_NAV_{k}", "value": v} for t in range(12) for k, v in
               (("X", 0.0), ("Y", 30.0 if t < 8 else 400.0), ("HEADING", 180.0), ("SPEED", 0.0), ("UTC", t / 2))]
    spawn = [{"t": 1, "var": "CONTACT_INFO", "value": "name=avd_henry # contact=henry"}]
    result = run(text, [nav(0, 0, 0, 2.0)] + contact + spawn, 6.0)
    events = [str(v) for v in helm_values(result, "IVPHELM_LIFE_EVENT")]
    assert any("spawn" in e and "avd_henry" in e for e in events)
    assert any("death" in e and "avd_henry" in e for e in events)
    assert helm_values(result, "CONTACT_RESOLVED") == ["henry"]
    # While henry is 30 m ahead the avoidance outweighs the waypoint: turn away or stop short.
    early = [(m.time, m.var, float(m.value)) for m in result.messages
             if m.var in ("DESIRED_HEADING", "DESIRED_SPEED") and 1.5 <= m.time < 4]
    headings = [v for _, var, v in early if var == "DESIRED_HEADING"]
    speeds = [v for _, var, v in early if var == "DESIRED_SPEED"]
    assert headings and all(20 <= h <= 340 or s < 1.0 for h, s in zip(headings, speeds, strict=True))
    assert helm_values(result, "DESIRED_SPEED")[-1] == pytest.approx(2.0)  # back on the survey
