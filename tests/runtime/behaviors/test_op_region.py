"""BHV_OpRegion (seed §8.2): containment with entry/exit timers, time/depth/altitude limits."""

from __future__ import annotations

import pytest

from ivpc.runtime.behaviors.op_region import OpRegion

BOX = "0,-50:0,-150:150,-150:150,-50"


def _run(bhv, helm, track, dt=0.25):
    """track: list of (x, y); returns the iteration index of the first BHV_ERROR (or None)."""
    for i, (x, y) in enumerate(track):
        helm.nav(x, y, heading=90, speed=2)
        step = helm.step(bhv, dt=dt)
        assert step.function is None
        if step.errors:
            return i
    return None


def test_breach_after_exit_time_outside(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX, "trigger_entry_time": "0", "trigger_exit_time": "1.0"})
    track = [(10, -100)] * 4 + [(-5, -100)] * 10
    assert _run(bhv, helm, track) == 4 + 4  # outside at i=4 (t=1.0); 1.0 s later at i=8
    assert "containment" in helm.errors[0]


def test_gps_outlier_shorter_than_exit_time_is_ignored(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX, "trigger_entry_time": "0", "trigger_exit_time": "1.0"})
    track = ([(10, -100)] * 3 + [(-5, -100)] * 2) * 5  # 0.5 s outside at a time
    assert _run(bhv, helm, track) is None


def test_zero_exit_time_fails_on_first_reading_outside(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX, "trigger_entry_time": "0", "trigger_exit_time": "0"})
    assert _run(bhv, helm, [(10, -100), (-1, -100)]) == 1


def test_launch_from_outside_waits_for_entry_time(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX, "trigger_entry_time": "2", "trigger_exit_time": "0"})
    outside_dock = [(-20, -100)] * 8
    inside_short = [(10, -100)] * 4  # 1 s inside: not armed yet
    assert _run(bhv, helm, outside_dock + inside_short + [(-20, -100)] * 2) is None
    inside_long = [(10, -100)] * 10  # 2.5 s: armed
    assert _run(bhv, helm, inside_long + [(-20, -100)]) == 10


def test_soft_breach_posts_manual_override(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX, "trigger_entry_time": "0", "trigger_exit_time": "0",
                                "soft_poly_breach": "true", "breached_poly_flag": "BREACH=poly"})
    helm.nav(-5, -100)
    step = helm.step(bhv)
    assert step.errors == [] and step.warnings
    assert step.last("MOOS_MANUAL_OVERRIDE") == "true"
    assert step.flags == ["breached_poly_flag"]


def test_max_time_depth_altitude(make) -> None:
    bhv, helm = make(OpRegion, {"max_time": "10", "max_depth": "50", "min_altitude": "10"})
    helm.nav(0, 0, depth=20)
    helm.set(NAV_ALTITUDE=30.0)
    step = helm.step(bhv, dt=4)
    assert step.errors == [] and step.last("OPREG_TIME_REMAINING") == 10.0
    helm.nav(0, 0, depth=51)
    assert any("Depth" in e for e in helm.step(bhv, dt=4).errors)
    helm.nav(0, 0, depth=20)
    helm.set(NAV_ALTITUDE=9.0)
    assert any("Altitude" in e for e in helm.step(bhv, dt=4).errors)
    helm.set(NAV_ALTITUDE=30.0)
    assert any("Time" in e for e in helm.step(bhv).errors)  # t = 12 > 10


def test_perimeter_distances(make) -> None:
    bhv, helm = make(OpRegion, {"polygon": BOX})
    helm.nav(100, -70, heading=90, speed=2)  # 20 m from the north edge, 50 m from the east edge ahead
    step = helm.step(bhv)
    assert step.last("OPREG_ABSOLUTE_PERIM_DIST") == pytest.approx(20.0)
    assert step.last("OPREG_ABSOLUTE_PERIM_ETA") == pytest.approx(10.0)
    assert step.last("OPREG_TRAJECTORY_PERIM_DIST") == pytest.approx(50.0)
    assert step.last("OPREG_TRAJECTORY_PERIM_ETA") == pytest.approx(25.0)


def test_concave_region_rejected(make) -> None:
    bhv, _ = make(OpRegion)
    assert "convex" in (bhv.set_param("polygon", "0,0:50,20:100,0:100,100:0,100") or "")
