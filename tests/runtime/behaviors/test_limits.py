"""BHV_MaxDepth, BHV_MaxSpeed and BHV_MinAltitudeX: the ZAIC_LEQ limits of today's helm, with the
slack variables, the summit warning and the altitude-derived depth limit."""

from __future__ import annotations

import pytest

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
