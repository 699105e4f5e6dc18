"""BHV_Waypoint driven with scripted navigation (seed §8.1)."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors.waypoint import Waypoint

PTS = "0,100:100,100:100,0"


def test_steers_at_the_first_waypoint_at_the_configured_speed(make, best) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "speed": "2"})
    helm.nav(0, 0, heading=90)
    step = helm.step(bhv)
    assert step.function is not None
    decision = best(step.function)
    assert decision["course"] == 0.0
    assert decision["speed"] == pytest.approx(2.0)
    assert step.last("WPT_INDEX") == 0.0


def test_capture_hit_advances_and_counts(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "speed": "2", "capture_radius": "5", "slip_radius": "0"})
    helm.nav(0, 96)
    step = helm.step(bhv)
    assert step.last("WPT_INDEX") == 1.0
    assert "hits=1/1" in str(step.last("WPT_STAT"))


def test_outside_capture_radius_no_arrival_without_slip(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "capture_radius": "5", "slip_radius": "0"})
    for y in (90, 93, 94, 93, 90):  # passes 6 m abeam: never inside 5 m
        helm.nav(6, y)
        step = helm.step(bhv)
        assert step.last("WPT_INDEX") == 0.0


def test_slip_hit_when_range_starts_growing_inside_slip_radius(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "capture_radius": "5", "slip_radius": "10"})
    indices = []
    for y in (90, 95, 100, 105):  # closest 6 m at y=100, then opening
        helm.nav(6, y)
        indices.append(helm.step(bhv).last("WPT_INDEX"))
    assert indices == [0.0, 0.0, 0.0, 1.0]
    assert [v for n, v in helm.posts if n == "WPT_STAT"][-1].count("hits=0/1") == 1


def test_slip_radius_not_above_capture_has_no_effect(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "capture_radius": "8", "slip_radius": "8"})
    for y in (90, 95, 100, 105):  # closest approach 9 m, opening after
        helm.nav(9, y)
        assert helm.step(bhv).last("WPT_INDEX") == 0.0


def _visit_all(bhv, helm, points, laps):
    steps = []
    for _ in range(laps):
        for x, y in points:
            helm.nav(x, y)
            steps.append(helm.step(bhv))
    return steps


POINTS = [(0.0, 100.0), (100.0, 100.0), (100.0, 0.0)]


def test_no_repeat_completes_after_one_pass_with_cycleflag(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "cycleflag": "LAP=done"})
    steps = _visit_all(bhv, helm, POINTS, 1)
    assert [s.completed for s in steps] == [False, False, True]
    assert steps[-1].flags == ["wptflag", "cycleflag"]
    assert steps[-1].last("CYCLE_INDEX") == 1.0
    assert steps[-1].function is None


def test_repeat_n_covers_the_list_n_plus_one_times(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "repeat": "2", "cycleflag": "LAP=done"})
    steps = _visit_all(bhv, helm, POINTS, 3)
    completed_at = [i for i, s in enumerate(steps) if s.completed]
    assert completed_at == [8]
    assert sum(s.flags.count("cycleflag") for s in steps) == 3
    assert [s.last("CYCLE_INDEX") for s in steps if s.last("CYCLE_INDEX") is not None] == [1.0, 2.0, 3.0]


def test_repeat_forever_never_completes(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "repeat": "forever"})
    steps = _visit_all(bhv, helm, POINTS, 5)
    assert not any(s.completed for s in steps)


def test_perpetual_restart_resets_cycle_counter(make) -> None:
    # The engine keeps a perpetual behavior alive; the behavior itself starts over at point 0.
    bhv, helm = make(Waypoint, {"points": PTS})
    first = _visit_all(bhv, helm, POINTS, 1)
    assert first[-1].completed
    helm.nav(50, 50)
    again = helm.step(bhv)
    assert again.last("WPT_INDEX") == 0.0
    assert "cycles=0" in str(again.last("WPT_STAT"))


def test_reverse_order_starts_from_the_last_point(make, best) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "order": "reverse", "speed": "1"})
    helm.nav(0, 0)
    step = helm.step(bhv)
    assert best(step.function)["course"] == 90.0  # toward (100, 0)


def test_lead_follows_the_track_line(make, best) -> None:
    # Leg (0,100) -> (100,100); vehicle 20 m below the line at x=20: lead 10 aims at (30,100).
    bhv, helm = make(Waypoint, {"points": "0,100:100,100", "lead": "10", "capture_radius": "3"})
    helm.nav(0, 100)
    helm.step(bhv)  # captures point 0
    helm.nav(20, 80)
    step = helm.step(bhv)
    expected = math.degrees(math.atan2(10, 20))
    assert best(step.function)["course"] == pytest.approx(expected, abs=1.0)
    # without lead it aims at the waypoint itself
    plain, helm2 = make(Waypoint, {"points": "0,100:100,100", "capture_radius": "3"})
    helm2.nav(0, 100)
    helm2.step(plain)
    helm2.nav(20, 80)
    direct = math.degrees(math.atan2(80, 20))
    assert best(helm2.step(plain).function)["course"] == pytest.approx(direct, abs=1.0)


def test_post_suffix_renames_status_variables(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "post_suffix": "local"})
    helm.nav(0, 0)
    step = helm.step(bhv)
    names = {n for n, _ in step.posts}
    assert {"WPT_STAT_LOCAL", "WPT_INDEX_LOCAL"} <= names
    assert "WPT_STAT" not in names


def test_bad_values_give_the_checker_message(make) -> None:
    bhv, _ = make(Waypoint, {"points": PTS})
    assert bhv.set_param("speed", "fast") == "`speed`: `fast` is not a number"
    assert bhv.set_param("repeat", "-2") is not None
    assert bhv.set_param("order", "backwards") is not None
    assert bhv.set_param("points", "1,2:3") is not None
    assert bhv.set_param("nonsense", "1") == "`nonsense` is not a parameter of BHV_Waypoint"
    # a bad update leaves the old value in place
    assert bhv.speed == 0.0


def test_eta_from_distance_and_speed(make) -> None:
    bhv, helm = make(Waypoint, {"points": "0,30", "speed": "2"})
    helm.nav(0, 0)
    status = str(helm.step(bhv).last("WPT_STAT"))
    assert "dist=30" in status and "eta=15" in status


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.integers(-200, 200), st.integers(-200, 200)), min_size=1, max_size=6, unique=True),
       st.integers(0, 3))
def test_visiting_every_point_in_turn_completes_after_repeat_plus_one_passes(make, points, repeat) -> None:
    spec = ":".join(f"{x},{y}" for x, y in points)
    bhv, helm = make(Waypoint, {"points": spec, "repeat": str(repeat), "cycleflag": "LAP=1"})
    steps = _visit_all(bhv, helm, [(float(x), float(y)) for x, y in points], repeat + 1)
    assert [i for i, s in enumerate(steps) if s.completed] == [len(steps) - 1]
    assert sum(s.flags.count("cycleflag") for s in steps) == repeat + 1


def test_capture_line_arrives_when_crossing_past_the_point(make) -> None:
    # Leg (0,0) -> (0,100): passing 20 m abeam never enters the radii, but crosses the line y=100.
    bhv, helm = make(Waypoint, {"points": "0,0:0,100:100,100", "capture_radius": "3", "slip_radius": "0",
                                "capture_line": "true"})
    helm.nav(0, 0)
    assert helm.step(bhv).last("WPT_INDEX") == 1.0
    helm.nav(20, 99)
    assert helm.step(bhv).last("WPT_INDEX") == 1.0
    helm.nav(20, 101)
    assert helm.step(bhv).last("WPT_INDEX") == 2.0


def test_unmodelled_parameter_is_accepted_and_reported_once(make) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "greedy_tour": "true"})
    helm.nav(0, 0)
    first = helm.step(bhv)
    assert first.warnings == ["BHV_Waypoint parameter(s) not modelled by the ivpc runtime, ignored: greedy_tour"]
    assert helm.step(bhv).warnings == []


def test_alternative_speed_and_status_variable_names(make, best) -> None:
    bhv, helm = make(Waypoint, {"points": PTS, "speed": "2", "speed_alt": "1", "use_alt_speed": "true",
                                "wpt_index_var": "MY_INDEX"})
    helm.nav(0, 0)
    step = helm.step(bhv)
    assert best(step.function)["speed"] == pytest.approx(1.0)
    assert step.last("MY_INDEX") == 0.0 and step.last("WPT_INDEX") is None


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.floats(-300, 300), st.floats(-300, 300), st.floats(0, 359), st.floats(0.2, 3.8))
def test_preferred_course_is_the_bearing_to_the_waypoint_whatever_the_heading(make, best, x, y, heading, speed) -> None:
    bhv, helm = make(Waypoint, {"points": "500,500", "speed": f"{speed:.3f}"})
    helm.nav(x, y, heading=heading)
    decision = best(helm.step(bhv).function)
    wanted = math.degrees(math.atan2(500 - x, 500 - y)) % 360
    assert min(abs(decision["course"] - wanted), 360 - abs(decision["course"] - wanted)) <= 1.0
    assert decision["speed"] == pytest.approx(speed, abs=0.11)
