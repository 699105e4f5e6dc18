"""BHV_OpRegionV24 and BHV_OpRegionRecover: halt breaches, the limits, and steering back into a
region after leaving it (today's lib_behaviors-marine), driven by scripted navigation."""

from __future__ import annotations

import pytest

from ivpc.runtime.behaviors.op_region_recover import OpRegionRecover
from ivpc.runtime.behaviors.op_region_v24 import OpRegionV24

CORE = "pts={0,0:100,0:100,-100:0,-100}"


def test_the_halt_region_counts_after_entry_and_a_breach_is_an_error_with_its_flag(make) -> None:
    bhv, helm = make(OpRegionV24, {"core_poly": CORE, "halt_dist": "10", "trigger_exit_time": "1",
                                   "breached_poly_flag": "HALTED=true"})
    helm.nav(-30, -50, heading=90, speed=1)  # launched outside: no entry yet, no breach
    for _ in range(5):
        assert helm.step(bhv, dt=0.5).errors == []
    helm.nav(50, -50, heading=90, speed=1)  # inside for 1 s (trigger_entry_time): entry made
    for _ in range(3):
        helm.step(bhv, dt=0.5)
    helm.nav(-15, -50, heading=270, speed=1)  # 15 m outside the core: 5 m outside the halt region
    steps = [helm.step(bhv, dt=0.5) for _ in range(4)]
    errors = [s.errors for s in steps]
    assert errors[:2] == [[], []] and errors[2] == ["OpRegion HaltPoly Failure"]  # after 1 s outside
    assert steps[2].flags == ["breached_poly_flag"]


def test_depth_altitude_and_time_limits(make) -> None:
    bhv, helm = make(OpRegionV24, {"max_depth": "10", "min_altitude": "5", "max_time": "30",
                                   "breached_depth_flag": "DEEP=true"})
    helm.nav(0, 0, depth=11)
    helm.set(NAV_ALTITUDE=20.0)
    step = helm.step(bhv)
    assert step.errors == ["OpRegion Depth failure"] and step.flags == ["breached_depth_flag"]
    helm.nav(0, 0, depth=5)
    helm.set(NAV_ALTITUDE=4.0)
    assert helm.step(bhv).errors == ["OpRegion Altitude failure"]
    helm.set(NAV_ALTITUDE=6.0)
    helm.time = 31.0
    assert helm.step(bhv).errors == ["OpRegion timeout failure"]
    bhv.set_param("reset", "true")  # as an `updates` post does: the clock restarts now
    assert helm.step(bhv).errors == []


def test_leaving_the_save_region_makes_it_steer_back_in(make, best) -> None:
    bhv, helm = make(OpRegionV24, {"core_poly": CORE, "save_dist": "5", "halt_dist": "30", "recover_spd": "1.2",
                                   "save_flag": "SAVING=true", "savex_flag": "OUTSIDE=true"})
    helm.nav(50, -50, heading=0, speed=2)
    assert helm.step(bhv).function is None  # inside: nothing to do (entry made)
    helm.nav(50, 10, heading=0, speed=2)  # 10 m north of the core, 5 m out of the save region, heading away
    first = helm.step(bhv)
    assert first.function is not None and first.flags == ["save_flag", "savex_flag"]
    assert first.last("COMMITTED") in ("left", "right")
    point = best(first.function)
    assert 90 < point["course"] < 270  # back toward the region (south)
    second = helm.step(bhv)
    assert second.flags == ["savex_flag"]  # save_flag once per exit
    helm.nav(50, -50, heading=180, speed=2)
    assert helm.step(bhv).function is None


def test_the_recovery_coupling_cycles_with_the_helm_iteration(make, util) -> None:
    bhv, helm = make(OpRegionV24, {"core_poly": CORE, "save_dist": "0"})
    helm.nav(50, -50, heading=0, speed=1)
    helm.step(bhv)
    helm.nav(50, 5, heading=180, speed=1)  # just north of the region, heading for it
    functions = []
    for iteration in range(5):
        helm.iteration = iteration  # type: ignore[attr-defined]
        function = helm.step(bhv).function
        assert function is not None
        functions.append(function)
    # Iteration 0 couples course:speed 95:5, iteration 4 5:95 (recover_spd 0.8): the right course at
    # a wrong speed beats the wrong course at the right speed in the first, and not in the last.
    for function, course_first in ((functions[0], True), (functions[4], False)):
        right_course = util(function, course=180, speed=4.0)
        right_speed = util(function, course=0, speed=0.8)
        assert (right_course > right_speed) is course_first


def test_op_region_recover_steers_back_slowly_after_the_exit_time(make, best) -> None:
    bhv, helm = make(OpRegionRecover, {"polygon": CORE, "trigger_exit_time": "1"})
    helm.nav(50, -50, heading=0, speed=1)
    step = helm.step(bhv, dt=0.5)
    assert step.function is None and step.last("OPR_ABSOLUTE_PERIM_DIST") == 50
    helm.nav(50, 8, heading=0, speed=1)  # outside
    assert helm.step(bhv, dt=0.5).function is None  # within trigger_exit_time: still "in"
    helm.step(bhv, dt=0.5)
    step = helm.step(bhv, dt=0.5)
    assert step.function is not None
    point = best(step.function)
    assert 90 < point["course"] < 270 and point["speed"] == pytest.approx(0.3, abs=0.21)
    assert step.last("OPR_TURN") in ("left", "right")


def test_op_region_recover_reset_needs_exactly_true(make) -> None:
    bhv, helm = make(OpRegionRecover, {"polygon": CORE, "trigger_entry_time": "1", "reset_var": "RESET_OPR"})
    helm.nav(50, -50)
    for _ in range(3):
        helm.step(bhv)
    assert bhv.entry_made
    helm.set(RESET_OPR="TRUE")  # today's test compares with "true" exactly
    helm.step(bhv, runnable=False)
    assert bhv.entry_made
    helm.set(RESET_OPR="true")
    helm.step(bhv, runnable=False)
    assert not bhv.entry_made
