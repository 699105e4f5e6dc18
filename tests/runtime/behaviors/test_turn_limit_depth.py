"""BHV_MemoryTurnLimit (seed §8.10) and BHV_GoToDepth (seed §8.9)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors.goto_depth import GoToDepth
from ivpc.runtime.behaviors.memory_turn_limit import MemoryTurnLimit, circular_mean


@settings(max_examples=100, deadline=None)
@given(st.floats(0, 359.9), st.lists(st.floats(-40, 40), min_size=1, max_size=20))
def test_circular_mean_of_headings_spread_round_a_centre(centre, offsets) -> None:
    mean = circular_mean([(centre + o) % 360 for o in offsets])
    expected = (centre + sum(offsets) / len(offsets)) % 360
    gap = abs((mean - expected + 180) % 360 - 180)
    assert gap < 12.0  # circular and arithmetic means differ a little for spreads this small


def test_circular_mean_across_north() -> None:
    assert circular_mean([350.0, 10.0]) == pytest.approx(0.0, abs=1e-9)


def test_turn_limit_remembers_and_forgets(make, util) -> None:
    bhv, helm = make(MemoryTurnLimit, {"memory_time": "10", "turn_range": "30"})
    for _ in range(10):
        helm.nav(0, 0, heading=90, speed=2)
        f = helm.step(bhv).function
    assert util(f, course=90) > 99 and util(f, course=115) > 0
    assert util(f, course=125) == 0 and util(f, course=270) == 0  # no turning back
    for _ in range(5):  # turned to 180: the memory still holds 90 for a while
        helm.nav(0, 0, heading=180, speed=2)
        step = helm.step(bhv)
    assert 100 < step.last("MEM_HDG_AVG") < 180
    for _ in range(12):
        helm.nav(0, 0, heading=180, speed=2)
        step = helm.step(bhv)
    assert step.last("MEM_HDG_AVG") == pytest.approx(180.0)


def test_turn_limit_narrower_at_low_speed(make) -> None:
    bhv, _ = make(MemoryTurnLimit, {"memory_time": "10", "turn_range": "30"})
    assert bhv.peak_width(2.0) == 30 and bhv.peak_width(0.75) == pytest.approx(15) and bhv.peak_width(0.1) == 6


def test_turn_limit_unset_gives_no_function(make) -> None:
    bhv, helm = make(MemoryTurnLimit, {"memory_time": "10"})
    helm.nav(0, 0, heading=90)
    assert helm.step(bhv).function is None


def test_goto_depth_holds_each_level_then_completes(make, best) -> None:
    bhv, helm = make(GoToDepth, {"depth": "15,3:30,2", "capture_flag": "DEPTH_LEVELS_ACHIEVED"})
    summits, counters, completed = [], [], []
    for depth in (0, 10, 14.5, 14.8, 15, 15.1, 20, 29.5, 30, 30):
        helm.nav(0, 0, depth=depth)
        step = helm.step(bhv)
        summits.append(best(step.function)["depth"] if step.function else None)
        counters += step.values("GTD_DEPTH_LEVELS_ACHIEVED")
        completed.append(step.completed)
    # achieved 15 at t=2 (14.5 within 1 m), held 3 s -> 30 from t=5; achieved at t=7, held 2 s -> done at t=9
    assert summits[:5] == [15.0] * 5 and summits[5:9] == [30.0] * 4
    assert completed.index(True) == 9
    assert counters == [1.0, 2.0]


def test_goto_depth_passing_through_a_target_counts(make) -> None:
    bhv, helm = make(GoToDepth, {"depth": "20,0:40", "capture_delta": "1"})
    helm.nav(0, 0, depth=10)
    helm.step(bhv)
    helm.nav(0, 0, depth=25)  # jumped past 20 between iterations
    step = helm.step(bhv)
    assert bhv.index == 1 and step.function is not None


def test_goto_depth_repeat(make) -> None:
    bhv, helm = make(GoToDepth, {"depth": "5:10", "repeat": "1"})
    done = []
    for depth in (5, 10, 5, 10):
        helm.nav(0, 0, depth=depth)
        done.append(helm.step(bhv).completed)
    assert done == [False, False, False, True]
    assert bhv.set_param("repeat", "1.5") is None and bhv.repeat == 1  # atoi, as today's helm
    assert bhv.set_param("repeat", "-1") is not None
