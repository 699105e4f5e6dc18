"""BHV_StationKeep (seed §8.11): speeds by range, centre activation, passive mode, on-demand use."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors.station_keep import StationKeep


def _decision(make, best, distance, **params):
    config = {"station_pt": "0,0", **params}
    bhv, helm = make(StationKeep, config)
    helm.nav(0, -distance)  # due south of the station: course 0 toward it
    step = helm.step(bhv)
    assert step.function is not None
    return best(step.function)


@pytest.mark.parametrize(("distance", "speed"), [(2.0, 0.0), (4.0, 0.0), (9.5, 0.6), (30.0, 2.5)])
def test_speed_by_range(make, best, distance, speed) -> None:
    # inner 4, outer 15, outer_speed 1.2, transit 2.5 (speed grid 0.2): 9.5 m -> 1.2*5.5/11 = 0.6
    decision = _decision(make, best, distance)
    assert decision["speed"] == pytest.approx(speed, abs=0.11)
    if distance > 4:
        assert decision["course"] == 0.0


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.floats(0.0, 60.0))
def test_desired_speed_law(make, distance) -> None:
    bhv, _ = make(StationKeep, {"station_pt": "0,0", "inner_radius": "5", "outer_radius": "25",
                                "outer_speed": "2", "transit_speed": "3"})
    speed = bhv.desired_speed(distance)
    if distance <= 5:
        assert speed == 0.0
    elif distance < 25:
        assert speed == pytest.approx(2 * (distance - 5) / 20)
    else:
        assert speed == 3.0


def test_no_station_point_warns_and_gives_no_function(make) -> None:
    bhv, helm = make(StationKeep)
    helm.nav(0, 0)
    step = helm.step(bhv)
    assert step.function is None
    assert step.warnings == ["STATION POINT NOT SET"]


def test_center_activate_uses_position_at_each_run_entry(make, best) -> None:
    bhv, helm = make(StationKeep, {"center_activate": "true"})
    helm.nav(50, 50)
    step = helm.step(bhv)
    assert best(step.function)["speed"] == 0.0
    helm.nav(50, 80)  # drifted 30 m north: transit back south
    step = helm.step(bhv)
    assert best(step.function)["course"] == 180.0
    helm.step(bhv, runnable=False)
    helm.nav(100, 100)
    step = helm.step(bhv)  # re-entry: new station where the vehicle is
    assert best(step.function)["speed"] == 0.0


def test_on_demand_station_updates(make, best) -> None:
    bhv, helm = make(StationKeep, {"station_pt": "100,200", "center_activate": "false"})
    helm.nav(100, 150)
    assert best(helm.step(bhv).function)["course"] == 0.0
    # "STATION_PT=45,-150 # CENTER_ACTIVATE=false": a new point
    assert bhv.set_param("station_pt", "45,-150") is None and bhv.set_param("center_activate", "false") is None
    helm.nav(45, -100)
    assert best(helm.step(bhv).function)["course"] == 180.0
    # "CENTER_ACTIVATE=true": station at the current position from the next run entry
    assert bhv.set_param("center_activate", "true") is None
    helm.step(bhv, runnable=False)
    helm.nav(0, 0)
    assert best(helm.step(bhv).function)["speed"] == 0.0


def test_inner_larger_than_outer_uses_inner_for_both(make) -> None:
    bhv, helm = make(StationKeep, {"station_pt": "0,0", "inner_radius": "20", "outer_radius": "10"})
    helm.nav(0, -15)
    helm.step(bhv)
    assert bhv.outer_radius == 20.0
    assert bhv.desired_speed(15) == 0.0 and bhv.desired_speed(21) == 2.5


def test_passive_mode_hibernates_inside_inner_and_wakes_beyond_radius(make, best) -> None:
    bhv, helm = make(StationKeep, {"station_pt": "0,0", "hibernation_radius": "30"})
    helm.nav(0, -20)
    step = helm.step(bhv)
    assert step.last("PSKEEP_MODE") == "SEEKING_STATION"
    helm.nav(0, -3)
    step = helm.step(bhv)
    assert step.last("PSKEEP_MODE") == "HIBERNATING"
    assert best(step.function)["speed"] == 0.0
    helm.nav(0, -25)  # drifting, still within the hibernation radius
    assert helm.step(bhv).last("PSKEEP_MODE") == "HIBERNATING"
    helm.nav(0, -31)
    step = helm.step(bhv)
    assert step.last("PSKEEP_MODE") == "SEEKING_STATION"
    assert best(step.function)["speed"] == pytest.approx(2.5, abs=0.11)


def test_passive_mode_hibernates_when_progress_stalls(make) -> None:
    bhv, helm = make(StationKeep, {"station_pt": "0,0", "hibernation_radius": "100"})
    modes = []
    # closing for 12 s (initial progress), then stuck at 20 m (stale progress after 10 s)
    for t in range(40):
        helm.nav(0, -max(80 - 5 * t, 20))
        modes.append(helm.step(bhv).last("PSKEEP_MODE"))
    first_hibernating = modes.index("HIBERNATING")
    assert 22 <= first_hibernating <= 24  # stuck from t=12; 10 s later it is stale


def test_passive_mode_not_put_to_sleep_before_initial_progress(make) -> None:
    bhv, helm = make(StationKeep, {"station_pt": "0,0", "hibernation_radius": "500"})
    modes = []
    for t in range(30):  # pointing away at first: range opening for 15 s, then closing
        distance = 50 + 2 * t if t < 15 else 80 - 2 * (t - 15)
        helm.nav(0, -distance)
        modes.append(helm.step(bhv).last("PSKEEP_MODE"))
    assert set(modes) == {"SEEKING_STATION"}
