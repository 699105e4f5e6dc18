"""BHV_MaxDepth, BHV_MaxSpeed and BHV_MinAltitudeX: the ZAIC_LEQ limits of today's helm, with the
slack variables, the summit warning and the altitude-derived depth limit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ivpc.cli import main
from ivpc.runtime.behaviors.limits import SUMMIT_WARNING, MaxDepth, MaxSpeed, MinAltitudeX


def test_max_depth_prefers_depths_at_or_above_the_limit(make, util) -> None:
    bhv, helm = make(MaxDepth, {"max_depth": "30", "basewidth": "10", "depth_slack_var": "DEPTH_SLACK"})
    helm.nav(0, 0, depth=12)
    step = helm.step(bhv)
    assert step.function is not None and step.function.pwt == 100
    assert util(step.function, depth=0) == pytest.approx(100, abs=0.01)
    assert util(step.function, depth=30) == pytest.approx(100, abs=0.01)
    assert util(step.function, depth=35) == pytest.approx(50, abs=1)  # half way down the base
    assert util(step.function, depth=45) == pytest.approx(0, abs=0.01)
    assert step.values("DEPTH_SLACK") == [18.0]


def test_max_depth_beyond_the_domain_warns_like_the_zaic(make, util) -> None:
    bhv, helm = make(MaxDepth, {"max_depth": "150"})
    helm.nav(0, 0, depth=5)
    step = helm.step(bhv)
    assert SUMMIT_WARNING in step.warnings
    assert step.function is not None and util(step.function, depth=100) == pytest.approx(100, abs=0.01)


def test_max_speed_caps_with_the_default_basewidth(make, util, best) -> None:
    bhv, helm = make(MaxSpeed, {"max_speed": "-1"})  # clipped to 0 by today's helm
    helm.nav(0, 0, speed=1)
    function = helm.step(bhv).function
    assert function is not None and best(function)["speed"] == 0.0
    capped, helm2 = make(MaxSpeed, {"max_speed": "2", "speed_slack_var": "SPD_SLACK"})
    helm2.nav(0, 0, speed=1.5)
    step = helm2.step(capped)
    assert step.function is not None
    assert util(step.function, speed=2.0) == pytest.approx(100, abs=0.01)
    assert util(step.function, speed=2.4) == pytest.approx(0, abs=0.01)  # the 0.5 default base, on a 0.2 grid
    assert util(step.function, speed=3.0) == pytest.approx(0, abs=0.01)
    assert step.values("SPD_SLACK") == [0.5]


def test_min_altitude_limits_the_depth_from_the_water_depth(make, util) -> None:
    bhv, helm = make(MinAltitudeX, {"min_altitude": "10"})
    helm.nav(0, 0, depth=20)
    helm.set(NAV_ALTITUDE=30.0)  # water depth 50: deepest allowed 40
    function = helm.step(bhv).function
    assert function is not None
    assert util(function, depth=40) == pytest.approx(100, abs=0.01) and util(function, depth=41) == pytest.approx(0, abs=0.01)
    helm.set(NAV_ALTITUDE=0.0)  # no bottom lock: no function
    assert helm.step(bhv).function is None


def test_min_altitude_without_altitude_is_an_error_whatever_the_setting(make) -> None:
    for critical in ("true", "false"):
        bhv, helm = make(MinAltitudeX, {"min_altitude": "10", "missing_altitude_critical": critical})
        helm.nav(0, 0, depth=20)
        step = helm.step(bhv)
        assert step.errors == ["No ownship NAV_ALTITUDE info in the helm info_buffer"]
        assert step.values("MIN_ALT_STATUS") == ["Missing NAV_ALTITUDE info"]


# A helm of three objectives and the three limits, run by `ivpc helm` on scripted navigation. The
# real pHelmIvP 24.8 (oracle-helm-check: the same file, domain course:0:359:360, speed:0:5:26,
# depth:0:100:101, ownship at depth 0 over 100 m of water) decided DESIRED_SPEED 2, DESIRED_DEPTH 25
# and DESIRED_HEADING 90, and posted DEP_SLACK = 30 once. The shoal after 4 s follows today's
# onRunState (a limit below the surface is clipped to 0, and its status warning is never posted).
LIMITED = """initialize DEPLOY = true
Behavior = BHV_ConstantHeading
{
  name = hdg
  heading = 90
  duration = no-time-limit
}
Behavior = BHV_ConstantSpeed
{
  name = spd
  speed = 3
  basewidth = 2
  duration = no-time-limit
}
Behavior = BHV_ConstantDepth
{
  name = dep
  depth = 50
  duration = no-time-limit
}
Behavior = BHV_MaxSpeed
{
  name = maxspd
  max_speed = 2
  speed_slack_var = SPD_SLACK
}
Behavior = BHV_MaxDepth
{
  name = maxdep
  max_depth = 30
  depth_slack_var = DEP_SLACK
}
Behavior = BHV_MinAltitudeX
{
  name = minalt
  min_altitude = 75
}
"""


def _helm_posts(tmp_path: Path, bhv: str, script: list[dict[str, object]], until: float,
                capsys: pytest.CaptureFixture[str]) -> list[dict[str, object]]:
    (tmp_path / "limits.bhv").write_text(bhv)
    (tmp_path / "script.json").write_text(json.dumps(script))
    code = main(["helm", str(tmp_path / "limits.bhv"), "--script", str(tmp_path / "script.json"), "--until",
                 str(until), "--domain", "course:0:359:360", "--domain", "speed:0:5:26",
                 "--domain", "depth:0:100:101", "--no-ipf"])
    assert code == 0
    return [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.strip()]


def _last(posts: list[dict[str, object]], var: str, before: float) -> object:
    return [p["value"] for p in posts if p["var"] == var and float(str(p["t"])) <= before][-1]


def test_the_limits_cap_speed_and_depth_in_a_helm_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script: list[dict[str, object]] = [
        {"t": 0, "nav": {"x": 0, "y": 0, "heading": 0, "speed": 0, "depth": 0}},
        {"t": 0, "var": "NAV_ALTITUDE", "value": 100},
        {"t": 0, "var": "MOOS_MANUAL_OVERIDE", "value": "false"},
        # Deeper, over a shoaling bottom: 20 m down with 40 m below: water depth 60, deepest 60 - 75 < 0.
        {"t": 4, "nav": {"x": 0, "y": 0, "heading": 90, "speed": 1.5, "depth": 20}},
        {"t": 4, "var": "NAV_ALTITUDE", "value": 40},
    ]
    posts = _helm_posts(tmp_path, LIMITED, script, 7, capsys)
    assert _last(posts, "DESIRED_SPEED", 3.9) == 2.0  # 3 without BHV_MaxSpeed
    assert _last(posts, "DESIRED_HEADING", 3.9) == 90.0
    assert _last(posts, "DESIRED_DEPTH", 3.9) == 25.0  # MinAltitudeX (100 - 75) under MaxDepth's 30
    assert [p["value"] for p in posts if p["var"] == "DEP_SLACK" and float(str(p["t"])) < 3.9] == [30.0]
    assert _last(posts, "SPD_SLACK", 3.9) == 2.0  # max_speed - NAV_SPEED
    assert _last(posts, "SPD_SLACK", 7) == 0.5 and _last(posts, "DEP_SLACK", 7) == 10.0
    assert _last(posts, "DESIRED_DEPTH", 7) == 0.0  # no depth leaves 75 m below the keel: the surface
    assert not [p for p in posts if p["var"] in ("BHV_ERROR", "BHV_WARNING")]
