"""BHV_Timer (seed §8.12) and BHV_BearingLine (Echo mission, seed §7.7.3)."""

from __future__ import annotations

import pytest

from ivpc.runtime.behaviors.bearing_line import BearingLine
from ivpc.runtime.behaviors.timer import Timer


def test_timer_accumulates_idle_and_running_seconds(make) -> None:
    bhv, helm = make(Timer)
    for runnable in (False, False, True, True, True, False):
        step = helm.step(bhv, runnable=runnable, dt=2.0)
        assert step.function is None
    assert step.last("TIMER_RUNNING") == pytest.approx(6.0)
    assert step.last("TIMER_IDLE") == pytest.approx(4.0)


def test_timer_suffix(make) -> None:
    """Today's BHV_Timer appends the suffix as written, with a `_` in front when it has none."""
    bhv, helm = make(Timer, {"status_suffix": "alpha"})
    names = {n for n, _ in helm.step(bhv).posts}
    assert names == {"TIMER_IDLE_alpha", "TIMER_RUNNING_alpha"}


def test_bearing_line_points_toward_point_with_pct_length(make) -> None:
    bhv, helm = make(BearingLine, {"bearing_point": "100,-100", "line_pct": "50", "show_pt": "true"})
    helm.nav(0, 0)
    step = helm.step(bhv)
    assert step.function is None
    seg = str(step.last("VIEW_SEGLIST"))
    assert seg.startswith("0,0:50,-50:")
    assert "x=100,y=-100" in str(step.last("VIEW_POINT"))


def test_bearing_line_update_changes_length(make) -> None:
    bhv, helm = make(BearingLine, {"bearing_point": "-5,-158"})
    assert bhv.set_param("line_pct", "25") is None
    helm.nav(0, 0)
    assert str(helm.step(bhv).last("VIEW_SEGLIST")).startswith("0,0:-1.25,-39.5:")
    assert bhv.set_param("line_pct", "140") is None and bhv.line_pct == 100.0  # vclip(0, 100), as today's helm


def test_bearing_line_erased_when_idle(make) -> None:
    bhv, helm = make(BearingLine, {"bearing_point": "10,10"})
    helm.nav(0, 0)
    helm.step(bhv)
    assert "active,false" in str(helm.step(bhv, runnable=False).last("VIEW_SEGLIST"))
