"""BHV_PeriodicSurface and BHV_PeriodicSpeed state machines (seed §8.4, §8.5)."""

from __future__ import annotations

import pytest

from ivpc.runtime.behaviors.periodic_speed import PeriodicSpeed
from ivpc.runtime.behaviors.periodic_surface import (
    ASCENDING,
    ASCENDING_BLOCKED,
    AT_SURFACE,
    WAITING,
    PeriodicSurface,
)


def test_surface_waits_for_the_period_then_ascends(make, best) -> None:
    bhv, helm = make(PeriodicSurface, {"period": "10", "ascent_speed": "1.0", "ascent_grade": "fullspeed"})
    helm.nav(0, 0, depth=20, speed=2)
    states, pending = [], []
    for _ in range(12):
        step = helm.step(bhv)
        states.append(bhv.state)
        pending.append(step.last("PENDING_SURFACE"))
        if bhv.state == WAITING:
            assert step.function is None
    assert states[:10] == [WAITING] * 10 and states[10] == ASCENDING
    assert pending[0] == 10.0 and pending[5] == 5.0
    step = helm.step(bhv)
    decision = best(step.function)
    assert decision["depth"] == 0.0 and decision["speed"] == pytest.approx(1.0)


def test_countdown_runs_while_idle_and_blocks_the_ascent(make) -> None:
    bhv, helm = make(PeriodicSurface, {"period": "5"})
    helm.nav(0, 0, depth=20)
    for _ in range(6):
        helm.step(bhv, runnable=False)
    assert bhv.state == ASCENDING_BLOCKED
    step = helm.step(bhv)
    assert bhv.state == ASCENDING and step.function is not None
    helm.step(bhv, runnable=False)
    assert bhv.state == ASCENDING_BLOCKED


def test_mark_at_surface_restarts_the_period(make) -> None:
    bhv, helm = make(PeriodicSurface, {"period": "5", "max_time_at_surface": "100"})
    helm.set(GPS_UPDATE_RECEIVED="t0")
    helm.nav(0, 0, depth=20)
    for _ in range(6):
        helm.step(bhv)
    assert bhv.state == ASCENDING
    helm.nav(0, 0, depth=0.2)
    helm.step(bhv)
    assert bhv.state == AT_SURFACE
    helm.step(bhv)
    assert helm.step(bhv).last("TIME_AT_SURFACE") == 2.0
    helm.set(GPS_UPDATE_RECEIVED="t1")  # a new value: the mark
    step = helm.step(bhv)
    assert bhv.state == WAITING and step.last("PENDING_SURFACE") == 5.0 and step.function is None


def test_max_time_at_surface_gives_up_waiting(make) -> None:
    bhv, helm = make(PeriodicSurface, {"period": "3", "max_time_at_surface": "4"})
    helm.nav(0, 0, depth=0.1)
    seen = []
    for _ in range(12):
        helm.step(bhv)
        seen.append(bhv.state)
    surface_run = [i for i, s in enumerate(seen) if s == AT_SURFACE]
    assert len(surface_run) >= 4
    assert seen[surface_run[0] + 4] == WAITING


@pytest.mark.parametrize(("grade", "expected"), [("linear", 0.5), ("quadratic", 0.25), ("fullspeed", 1.0)])
def test_ascent_speed_grades(make, grade, expected) -> None:
    bhv, _ = make(PeriodicSurface, {"ascent_speed": "1", "zero_speed_depth": "2", "ascent_grade": grade})
    bhv.ascent_start_depth = 22.0
    assert bhv.ascent_speed_now(12.0) == pytest.approx(expected)
    assert bhv.ascent_speed_now(1.0) == 0.0


def test_periodic_speed_lazy_then_busy(make, best) -> None:
    bhv, helm = make(PeriodicSpeed, {"period_busy": "3", "period_lazy": "5", "period_speed": "0.5",
                                     "peakwidth": "0.3", "basewidth": "0.5"})
    active = []
    for _ in range(16):
        step = helm.step(bhv)
        active.append(step.function is not None)
        if step.function is not None:
            assert best(step.function)["speed"] == pytest.approx(0.4, abs=0.11)
    assert active == [False] * 5 + [True] * 3 + [False] * 5 + [True] * 3
    assert step.last("PS_BUSY_COUNT") == 2.0


def test_periodic_speed_resets_on_running(make) -> None:
    bhv, helm = make(PeriodicSpeed, {"period_busy": "3", "period_lazy": "5", "initially_busy": "true"})
    assert helm.step(bhv).function is not None
    for _ in range(4):
        helm.step(bhv, runnable=False)
    assert helm.step(bhv).function is not None  # re-entry: busy again, timers full
    assert helm.posts[-3:][0] == ("PS_PENDING_LAZY", 3.0)


def test_periodic_speed_without_reset_keeps_time_while_idle(make) -> None:
    bhv, helm = make(PeriodicSpeed, {"period_busy": "2", "period_lazy": "4", "reset_upon_running": "false"})
    for _ in range(4):
        helm.step(bhv, runnable=False)
    step = helm.step(bhv)  # t = 4: the lazy period is over
    assert step.function is not None
    assert step.last("PS_PENDING_BUSY") == 0.0 and step.last("PS_PENDING_LAZY") == 2.0
