"""BHV_ConstantSpeed / ConstantHeading / ConstantDepth (seed §8.6-§8.8)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors.constant import ConstantDepth, ConstantHeading, ConstantSpeed


def test_constant_speed_peaks_at_the_speed(make, best) -> None:
    bhv, helm = make(ConstantSpeed, {"speed": "1.8", "peakwidth": "0.3", "basewidth": "1.0", "summitdelta": "22"})
    f = helm.step(bhv).function
    assert f is not None and f.domain.names == ("speed",)
    assert best(f)["speed"] == pytest.approx(1.8)


def test_constant_depth_defaults_shape(make, util) -> None:
    bhv, helm = make(ConstantDepth, {"depth": "50"})
    f = helm.step(bhv).function
    assert util(f, depth=50) == pytest.approx(100)
    # peakwidth 3, summitdelta 50: 3 m away the utility has dropped by the summit delta
    assert util(f, depth=53) == pytest.approx(50)
    assert util(f, depth=47) == pytest.approx(50)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.floats(-179.0, 180.0))
def test_constant_heading_wraps_and_snaps(make, best, heading) -> None:
    bhv, helm = make(ConstantHeading, {"heading": f"{heading:.6f}"})  # plain decimals: no exponent
    f = helm.step(bhv).function
    expected = round(heading % 360.0) % 360
    got = best(f)["course"]
    assert min(abs(got - expected), 360 - abs(got - expected)) <= 1.0


def test_heading_near_north_prefers_both_sides_of_zero(make, util) -> None:
    bhv, helm = make(ConstantHeading, {"heading": "-5"})
    f = helm.step(bhv).function
    assert util(f, course=355) == pytest.approx(100)
    assert util(f, course=5) > util(f, course=30)  # distance measured the short way round


def test_constant_behaviors_default_to_zero_duration() -> None:
    # The engine owns duration; today's helm defaults it to 0 for these three (they complete at once).
    assert ConstantSpeed.DEFAULT_DURATION == 0.0 and ConstantDepth.DEFAULT_DURATION == 0.0


def test_out_of_range_zaic_values_are_clipped_as_todays_helm_does(make) -> None:
    """vclip(summitdelta, 0, 100) and vclip_min(peakwidth, 0): accepted, clipped (shared/helm-accept)."""
    bhv, _ = make(ConstantSpeed)
    assert bhv.set_param("summitdelta", "150") is None and bhv.summitdelta == 100.0
    assert bhv.set_param("peakwidth", "-1") is None and bhv.peakwidth == 0.0
    assert bhv.set_param("speed", "-2") is None and bhv.summit == 0.0
    assert bhv.set_param("summitdelta", "abc") == "`summitdelta`: `abc` is not a number"


def test_mismatch_variable_reports_the_gap(make) -> None:
    bhv, helm = make(ConstantHeading, {"heading": "10", "heading_mismatch_var": "HDG_GAP"})
    helm.nav(0, 0, heading=350)
    assert helm.step(bhv).last("HDG_GAP") == pytest.approx(20.0)
