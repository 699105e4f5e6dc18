"""CPA math (seed §9.1) and BHV_AvoidCollision (seed §9.2): CPA-based utility, range-graded weight."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors._common import decayed_speed, decayed_travel
from ivpc.runtime.behaviors.avoid_collision import AvoidCollision, cpa_utility
from ivpc.runtime.behaviors.cpa import CPAProblem, Track, closing_speed

coord = st.floats(-500, 500)
heading = st.floats(0, 359.9)
speed = st.floats(0, 5)


@settings(max_examples=200, deadline=None)
@given(coord, coord, coord, coord, heading, speed, heading, speed, st.floats(1, 300))
def test_cpa_equals_brute_force_minimum_over_the_leg(ox, oy, cx, cy, ch, cv, h, v, leg) -> None:
    problem = CPAProblem(ox, oy, Track(cx, cy, ch, cv))
    times = np.linspace(0.0, leg, 4001)
    own = Track(ox, oy, h, v)
    ranges = [math.dist(own.at(t), problem.contact.at(t)) for t in times]
    got = float(problem.cpa(h, v, leg))
    assert got <= min(ranges) + 1e-6
    assert got >= min(ranges) - (v + cv) * leg / 4000 - 1e-6  # the brute force grid's resolution


def test_cpa_head_on_and_opening() -> None:
    problem = CPAProblem(0, 0, Track(0, 100, 180, 2))
    assert float(problem.cpa(0.0, 2.0, 60)) == pytest.approx(0.0, abs=1e-9)  # meet at t = 25 s
    assert float(problem.time_of_cpa(np.array([0.0]), np.array([2.0]), 60)[0]) == pytest.approx(25.0)
    assert float(problem.cpa(180.0, 3.0, 60)) == pytest.approx(100.0)  # opening: CPA is now
    assert float(problem.cpa(0.0, 2.0, 10)) == pytest.approx(60.0)  # the leg ends before the meeting
    assert closing_speed(Track(0, 0, 0, 2), Track(0, 100, 180, 2)) == pytest.approx(4.0)


def test_contact_extrapolation_with_decay() -> None:
    # decay 15,30 at 2 m/s: speed 0.67 at 25 s (the manual's Fig. 38), 0 from 30 s
    assert decayed_speed(2.0, 25.0, 15, 30) == pytest.approx(2 / 3)
    assert decayed_speed(2.0, 31.0, 15, 30) == 0.0
    assert decayed_travel(2.0, 10.0, 15, 30) == pytest.approx(20.0)
    assert decayed_travel(2.0, 40.0, 15, 30) == pytest.approx(30.0 + 15.0)  # 15 s full + ramp area
    assert decayed_travel(2.0, 40.0, 0, 0) == pytest.approx(80.0)  # no decay


def test_cpa_utility_shape() -> None:
    cpa = np.array([0.0, 9.9, 10.0, 42.5, 75.0, 80.0])
    assert list(cpa_utility(cpa, 10.0, 75.0)) == pytest.approx([0, 0, 25, 62.5, 100, 100])


AVD = {"contact": "henry", "pwt_inner_dist": "50", "pwt_outer_dist": "200", "pwt_grade": "linear",
       "completed_dist": "500", "min_util_cpa_dist": "10", "max_util_cpa_dist": "75", "time_on_leg": "60"}


def _step(make, contact_xy, contact_hdg=180.0, contact_spd=2.0, **params):
    bhv, helm = make(AvoidCollision, {**AVD, **params})
    helm.nav(0, 0, heading=0, speed=2)
    helm.contact("henry", *contact_xy, heading=contact_hdg, speed=contact_spd)
    return bhv, helm, helm.step(bhv)


def test_head_on_contact_penalises_holding_course(make, util, best) -> None:
    bhv, _, step = _step(make, (0, 100))
    f = step.function
    assert f is not None
    assert util(f, course=0, speed=2) < 30  # collision course
    assert util(f, course=90, speed=2) > 90  # turning away clears it
    decision = best(f)
    cpa = float(CPAProblem(0, 0, Track(0, 100, 180, 2)).cpa(decision["course"], decision["speed"], 60))
    assert cpa >= 75 - 5  # the preferred manoeuvre clears max_util_cpa_dist (piece fit tolerance)


def test_weight_grows_as_range_shrinks_linear_and_quadratic(make) -> None:
    weights = {}
    for grade in ("linear", "quadratic"):
        for distance in (60.0, 125.0, 190.0):
            _, _, step = _step(make, (0, distance), pwt_grade=grade)
            weights[grade, distance] = step.function.pwt
    assert weights["linear", 125.0] == pytest.approx(50.0)  # (200-125)/150 of 100
    assert weights["quadratic", 125.0] == pytest.approx(25.0)
    assert weights["linear", 60.0] > weights["linear", 125.0] > weights["linear", 190.0]
    assert weights["quadratic", 190.0] < weights["linear", 190.0]


def test_beyond_outer_distance_running_but_not_active(make) -> None:
    _, _, step = _step(make, (0, 250))
    assert step.function is None and not step.completed
    assert step.last("RANGE_AVD") == pytest.approx(250)


def test_inside_inner_distance_weight_not_capped_as_today(make) -> None:
    _, _, step = _step(make, (0, 20))
    assert step.function.pwt == pytest.approx(100 * (200 - 20) / 150)


def test_completes_beyond_completed_distance(make) -> None:
    _, _, step = _step(make, (0, 560))
    assert step.completed and step.function is None


def test_missing_contact_warns_or_errors(make) -> None:
    bhv, helm = make(AvoidCollision, AVD)
    helm.nav(0, 0)
    assert helm.step(bhv).warnings and bhv.set_param("on_no_contact_ok", "false") is None
    assert helm.step(bhv).errors


def test_contact_is_extrapolated_from_its_last_report(make) -> None:
    bhv, helm = make(AvoidCollision, {**AVD, "extrapolate": "true"})
    helm.contact("henry", 0, 300, heading=180, speed=5)
    helm.time += 30.0  # 30 s without a report: it is now 150 m closer
    helm.nav(0, 0)
    step = helm.step(bhv)
    assert step.last("RANGE_AVD") == pytest.approx(150.0)


def test_contact_macro_in_flags(make) -> None:
    bhv, _ = make(AvoidCollision, AVD)
    assert bhv.expand_macros("CONTACT_RESOLVED = $[CONTACT]") == "CONTACT_RESOLVED = henry"


def test_bad_parameters(make) -> None:
    bhv, _ = make(AvoidCollision)
    assert bhv.set_param("pwt_grade", "cubic") is not None
    assert bhv.set_param("decay", "30,15") is not None
    # Today's helm moves the other end of the pair instead of refusing (setMinPartOfPairOnString).
    assert bhv.set_param("pwt_inner_dist", "300") is None
    assert (bhv.pwt_inner_dist, bhv.pwt_outer_dist) == (300.0, 300.0)
    assert bhv.set_param("pwt_outer_dist", "100") is None
    assert (bhv.pwt_inner_dist, bhv.pwt_outer_dist) == (100.0, 100.0)
    assert bhv.check_params() is None


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.floats(0, 359), st.floats(30, 190))
def test_function_prefers_higher_cpa_candidates(make, util, bearing_deg, distance) -> None:
    cx, cy = distance * math.sin(math.radians(bearing_deg)), distance * math.cos(math.radians(bearing_deg))
    bhv, helm = make(AvoidCollision, AVD)
    helm.nav(0, 0)
    helm.contact("henry", cx, cy, heading=(bearing_deg + 180) % 360, speed=2)
    f = helm.step(bhv).function
    problem = CPAProblem(0, 0, Track(cx, cy, (bearing_deg + 180) % 360, 2))
    toward, away = bearing_deg, (bearing_deg + 180) % 360
    if float(problem.cpa(toward, 3.0, 60)) < float(problem.cpa(away, 3.0, 60)):
        assert util(f, course=round(toward) % 360, speed=3.0) <= util(f, course=round(away) % 360, speed=3.0)
