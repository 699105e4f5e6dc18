"""BHV_CutRange, BHV_Shadow, BHV_Trail (seed §9.3-§9.5) with scripted contacts."""

from __future__ import annotations

import math

import pytest

from ivpc.runtime.behaviors.cut_range import CutRange
from ivpc.runtime.behaviors.shadow import Shadow
from ivpc.runtime.behaviors.trail import Trail


def _run(make, cls, params, contact, own=(0.0, 0.0, 0.0, 2.0)):
    bhv, helm = make(cls, {"contact": "zulu", **params})
    x, y, h, v = own
    helm.nav(x, y, heading=h, speed=v)
    helm.contact("zulu", *contact)
    return bhv, helm.step(bhv)


def test_cut_range_impatient_heads_straight_at_the_contact(make, best) -> None:
    # contact 100 m east, crossing north at 2 m/s; patience 0: straight at it, full speed
    _, step = _run(make, CutRange, {"patience": "0"}, (100, 0, 0, 2))
    decision = best(step.function)
    assert decision["course"] == pytest.approx(90, abs=3)
    assert decision["speed"] == 4.0


def test_cut_range_patient_leads_the_contact(make, best) -> None:
    _, step = _run(make, CutRange, {"patience": "100", "time_on_leg": "60"}, (100, 0, 0, 2))
    decision = best(step.function)
    assert 20 <= decision["course"] <= 80  # aims ahead of the crossing contact, not at it


def test_cut_range_priority_interval(make) -> None:
    weights = []
    for distance in (20.0, 62.5, 150.0):
        _, step = _run(make, CutRange, {"pwt_inner_dist": "25", "pwt_outer_dist": "100"}, (distance, 0, 0, 0))
        weights.append(None if step.function is None else step.function.pwt)
    assert weights == [None, pytest.approx(50.0), pytest.approx(100.0)]


def test_cut_range_gives_up_beyond_give_up_range(make) -> None:
    bhv, helm = make(CutRange, {"contact": "zulu", "giveup_range": "400"})
    helm.nav(0, 0)
    helm.contact("zulu", 300, 0)
    first = helm.step(bhv)
    assert first.function is not None and first.flags == ["pursueflag"]
    helm.contact("zulu", 500, 0)
    step = helm.step(bhv)
    assert step.function is None
    assert step.flags == ["giveupflag"]


def test_cut_range_default_never_gives_up(make) -> None:
    _, step = _run(make, CutRange, {}, (5000, 0, 0, 0))
    assert step.function is not None  # today's helm never acts with give_up_range 0 (documented fix)


def test_shadow_matches_heading_and_speed(make, best) -> None:
    _, step = _run(make, Shadow, {}, (30, 30, 135, 1.6))
    decision = best(step.function)
    assert decision["course"] == 135.0
    assert decision["speed"] == pytest.approx(1.6)


def test_shadow_pwt_outer_dist(make) -> None:
    _, step = _run(make, Shadow, {"pwt_outer_dist": "100"}, (300, 0, 90, 1.0))
    assert step.function is None


def test_manual_names_todays_helm_refuses(make) -> None:
    bhv, _ = make(Shadow)
    assert bhv.set_param("max_range", "100") == "`max_range` is not a parameter of BHV_Shadow"
    cut, _ = make(CutRange)
    assert cut.set_param("dist_priority_interval", "25,100") is not None
    assert cut.set_param("give_up_range", "400") is not None


def _trail(make, own, contact=(0, 0, 0, 2.0), **params):
    return _run(make, Trail, {"trail_range": "50", "trail_angle": "180", "radius": "10", "nm_radius": "30",
                              **params}, contact, own=own)


def test_trail_point_behind_and_abeam(make) -> None:
    bhv, _ = _trail(make, (0, -50, 0, 2))
    from ivpc.runtime.behaviors.cpa import Track

    assert bhv.trail_point(Track(0, 0, 0, 2)) == pytest.approx((0, -50))
    assert bhv.set_param("trail_angle", "90") is None
    assert bhv.trail_point(Track(0, 0, 0, 2)) == pytest.approx((50, 0))  # starboard of a northbound contact
    assert bhv.set_param("trail_angle_type", "absolute") is None
    assert bhv.trail_point(Track(0, 0, 270, 2)) == pytest.approx((50, 0))


def test_trail_within_radius_shadows(make, best) -> None:
    _, step = _trail(make, (3, -52, 0, 2), contact=(0, 0, 0, 2.0))
    decision = best(step.function)
    assert decision["course"] == 0.0 and decision["speed"] == pytest.approx(2.0)


def test_trail_in_nm_zone_slows_when_ahead_and_speeds_up_when_behind(make, best) -> None:
    _, ahead = _trail(make, (0, -30, 0, 2), contact=(0, 0, 0, 2.0))  # 20 m ahead of the trail point
    _, behind = _trail(make, (0, -70, 0, 2), contact=(0, 0, 0, 2.0))  # 20 m behind it
    assert best(ahead.function)["speed"] < 2.0 < best(behind.function)["speed"]


def test_trail_far_away_closes_on_the_trail_point(make, best) -> None:
    _, step = _trail(make, (-200, -50, 0, 2), contact=(0, 0, 0, 1.0))
    decision = best(step.function)
    assert 45 <= decision["course"] <= 100 and decision["speed"] >= 3.0
    assert step.last("TRAIL_DISTANCE") == pytest.approx(200.0)
    assert math.isfinite(step.function.pwt)
