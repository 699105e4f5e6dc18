"""BHV_OpRegionV24 and BHV_OpRegionRecover: halt breaches, the limits, and steering back into a
region after leaving it (today's lib_behaviors-marine), driven by scripted navigation."""

from __future__ import annotations

from pathlib import Path

import pytest

from ivpc.runtime.behaviors.op_region_recover import OpRegionRecover
from ivpc.runtime.behaviors.op_region_v24 import OpRegionV24
from ivpc.runtime.runner import Poke, RunOptions, run_missions

from .test_avoid_obstacle import WORLD

CORE = "pts={0,0:100,0:100,-100:0,-100}"
SQUARE40 = "pts={-20,20:20,20:20,-20:-20,-20}"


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


def test_a_halt_breach_against_the_real_helm(tmp_path: Path) -> None:
    """Heading north at 2 m/s out of a 40 m square with halt_dist 5, in oracle-helm-check's world.
    The real pHelmIvP 24.8 crossed y = 25 12.85 s after the override, posted BHV_ERROR "opr:
    OpRegion HaltPoly Failure" and IVPHELM_ALLSTOP = BehaviorError 0.64 s later (13.49 s), the error
    every iteration after, and its breached_poly_flag HALTED = true once (the helm's duplication
    filter) with DESIRED_SPEED 0 from then on."""
    (tmp_path / "test.bhv").write_text(
        "initialize DEPLOY = true\n"
        "Behavior = BHV_ConstantHeading\n{\n  name = hdg\n  heading = 0\n  duration = no-time-limit\n}\n"
        "Behavior = BHV_ConstantSpeed\n{\n  name = spd\n  speed = 2\n  duration = no-time-limit\n}\n"
        f"Behavior = BHV_OpRegionV24\n{{\n  name = opr\n  core_poly = {SQUARE40}\n  halt_dist = 5\n"
        "  breached_poly_flag = HALTED = true\n}\n")
    (tmp_path / "test.moos").write_text(WORLD)
    options = RunOptions(duration=20.0, pokes=(Poke(0.0, "MOOS_MANUAL_OVERRIDE", "false"),))
    result, diags = run_missions([str(tmp_path / "test.moos")], options)
    assert result is not None, [d.message for d in diags]
    record = result.community("alpha")
    crossed = next(row[0] for row in record.trajectory if row[2] > 25)
    errors = [m.time for m in record.messages if m.var == "BHV_ERROR" and m.value == "opr: OpRegion HaltPoly Failure"]
    assert errors and errors[0] - crossed == pytest.approx(0.64, abs=0.4)
    assert errors[0] == pytest.approx(13.49, abs=1.5)
    assert len(errors) >= 0.9 * (20.0 - errors[0]) * 4  # every iteration (4 Hz) after
    assert [m.time for m in record.messages if m.var == "HALTED"] == [errors[0]]
    assert [m.value for m in record.messages if m.var == "IVPHELM_ALLSTOP"][-1] == "BehaviorError"
    speeds = [m.value for m in record.messages if m.var == "DESIRED_SPEED" and m.time >= errors[0]]
    assert speeds and set(speeds) == {0.0}
