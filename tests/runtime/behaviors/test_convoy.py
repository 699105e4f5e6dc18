"""BHV_Convoy with a scripted leader: the marks it follows, its speed by range, the safety ranges."""

from __future__ import annotations

import math

import pytest

from ivpc.runtime.behaviors.convoy import Convoy
from ivpc.schemas.bhv.convoy import CRUISE_WARNING, SAFETY_WARNING

from .conftest import best_point

LEADER = {"contact": "lead"}


def _follow(make, leader_y: float, speed: float = 1.0, steps: int = 3, **params):
    """The leader heads north at `speed` from (0, leader_y); ownship sits at the origin heading north."""
    bhv, helm = make(Convoy, {**LEADER, **params})
    step = None
    for k in range(steps):
        helm.nav(0, 0, heading=0, speed=1)
        helm.contact("lead", 0, leader_y + speed * k, heading=0, speed=speed)
        step = helm.step(bhv)
    assert step is not None
    return bhv, helm, step


@pytest.mark.parametrize(("range_", "factor"), [
    (10.0, 0.0),     # inside rng_estop (15): stop
    (25.0, 0.5),     # inside rng_tgating (30): spd_slower x the leader's speed
    (50.0, 1.0),     # between tailgating and lagging: the leader's speed
    (90.0, 1.5),     # beyond rng_lagging (70): spd_faster x the leader's speed
])
def test_speed_is_set_by_the_range_to_the_leader(make, range_, factor) -> None:
    bhv, _, step = _follow(make, range_, speed=1.0, steps=1)
    assert bhv.set_speed == pytest.approx(factor * 1.0)
    assert step.function is not None
    assert best_point(step.function)["speed"] == pytest.approx(factor * 1.0, abs=0.2)


def test_cruise_speed_replaces_the_leaders_outside_the_stop_range(make) -> None:
    bhv, _, _ = _follow(make, 90.0, speed=1.0, steps=1, cruise_speed="1.8")
    assert bhv.set_speed == pytest.approx(1.8)
    bhv, _, _ = _follow(make, 10.0, speed=1.0, steps=1, cruise_speed="1.8")
    assert bhv.set_speed == 0.0


def test_it_steers_for_the_oldest_mark_of_the_leaders_track(make) -> None:
    """The leader moves east along y=40 from x=0; marks every 10 m; ownship heads for the oldest."""
    bhv, helm = make(Convoy, LEADER)
    for k in range(25):
        helm.nav(0, 0, heading=0, speed=1)
        helm.contact("lead", 1.0 * k, 40, heading=90, speed=1)
        step = helm.step(bhv)
    assert step.last("QLEN") == 3.0  # marks at x=0, 11, 22 (one more each time the leader is > 10 m on)
    assert (step.last("WPTX"), step.last("WPTY")) == (0.0, 40.0)
    assert step.function is not None
    assert best_point(step.function)["course"] == pytest.approx(0.0, abs=2)  # north, toward (0, 40)
    assert step.last("TLEN") == pytest.approx(22.0)
    labels = [v for var, v in helm.posts if var == "VIEW_POINT"]
    assert len(labels) == 3 and all(isinstance(v, str) and "_lead_" in v for v in labels)


def test_the_trail_is_cut_at_max_mark_range_and_reached_marks_drop(make) -> None:
    bhv, helm = make(Convoy, {**LEADER, "max_mark_range": "30"})
    for k in range(60):
        helm.nav(0, 0, heading=0, speed=1)
        helm.contact("lead", 1.0 * k, 40, heading=90, speed=1)
        step = helm.step(bhv)
    assert step.last("TLEN") <= 30.0 + 1e-9
    oldest = step.last("WPTX")
    assert isinstance(oldest, float) and oldest > 0.0  # the first marks were dropped
    # ownship comes within `radius` (5) of the oldest mark: it is reached and the next one taken
    helm.nav(oldest, 41, heading=90, speed=1)
    helm.contact("lead", 60.0, 40, heading=90, speed=1)
    step = helm.step(bhv)
    assert step.last("WPTX") != oldest
    assert any("active=false" in v for var, v in step.posts if var == "VIEW_POINT" and isinstance(v, str))


def test_safety_ranges_are_spread_and_cruise_speed_capped(make) -> None:
    bhv, helm = make(Convoy, {**LEADER, "rng_estop": "2", "rng_tgating": "4", "rng_lagging": "6",
                              "cruise_speed": "3", "spd_max": "2"})
    assert (bhv.rng_estop, bhv.rng_tgating, bhv.rng_lagging) == (5.0, 15.0, 25.0)
    assert bhv.cruise_speed == 2.0
    helm.nav(0, 0)
    step = helm.step(bhv, runnable=False)
    assert SAFETY_WARNING in step.warnings and CRUISE_WARNING in step.warnings
    bhv, _ = make(Convoy, {**LEADER, "rng_safety": "false", "rng_estop": "2", "rng_tgating": "4",
                           "rng_lagging": "6"})
    assert (bhv.rng_estop, bhv.rng_tgating, bhv.rng_lagging) == (2.0, 4.0, 6.0)


def test_closed_loop_follows_without_running_into_the_leader(make) -> None:
    """Ownship starts 60 m behind a leader going north at 1 m/s and follows it for 2 minutes."""
    bhv, helm = make(Convoy, LEADER)
    ox, oy, oh = 0.0, 0.0, 0.0
    ranges = []
    for t in range(120):
        helm.nav(ox, oy, heading=oh, speed=1)
        helm.contact("lead", 0, 60.0 + t, heading=0, speed=1)
        step = helm.step(bhv)
        if step.function is not None:
            decision = best_point(step.function)
            oh, speed = decision["course"], decision["speed"]
            ox += speed * math.sin(math.radians(oh))
            oy += speed * math.cos(math.radians(oh))
        ranges.append(math.dist((ox, oy), (0, 60.0 + t)))
    assert min(ranges) > 15.0 - 2  # never inside the stop range (give or take a step)
    assert 25.0 <= ranges[-1] <= 75.0  # settles between tailgating and lagging
    assert abs(ox) < 3.0  # along the leader's track
