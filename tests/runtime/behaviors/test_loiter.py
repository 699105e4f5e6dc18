"""BHV_Loiter (seed §8.3): direction, acquisition and recovery, centre moves, LOITER_* outputs."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors._common import bearing, project
from ivpc.runtime.behaviors.loiter import Loiter

SQUARE = "0,0:0,100:100,100:100,0"  # clockwise as given (north-up): (0,0) -> (0,100) -> (100,100)


def _fly(bhv, helm, steps, speed=2.0, start=(0.0, -150.0)):
    """Fly toward the behavior's target each iteration (perfect tracking), return visited indices."""
    x, y = start
    heading = 0.0
    indices, modes = [], []
    for _ in range(steps):
        helm.nav(x, y, heading=heading, speed=speed)
        step = helm.step(bhv)
        indices.append(int(step.last("LOITER_INDEX")))
        modes.append(step.last("LOITER_MODE"))
        target = bhv.engine.current
        heading = bearing(x, y, *target)
        x, y = project(x, y, heading, min(speed * 2.0, math.dist((x, y), target)))
    return indices, modes


def _order(indices):
    seen = []
    for i in indices:
        if not seen or seen[-1] != i:
            seen.append(i)
    return seen


def test_clockwise_visits_vertices_clockwise(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "speed": "2", "capture_radius": "3", "slip_radius": "6"})
    indices, _ = _fly(bhv, helm, 600, start=(50, 50))
    order = _order(indices)
    steps = {(b - a) % 4 for a, b in zip(order[2:], order[3:], strict=False)}
    assert steps == {1}  # as given the square is clockwise: index increases


def test_counter_clockwise_reverses(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "clockwise": "false", "capture_radius": "3"})
    indices, _ = _fly(bhv, helm, 600, start=(50, 50))
    order = _order(indices)
    steps = {(b - a) % 4 for a, b in zip(order[2:], order[3:], strict=False)}
    assert steps == {3}


def test_acquiring_from_outside_targets_the_tangent_vertex(make) -> None:
    # From due south, clockwise travel keeps the polygon on the right: enter at (0,0) heading for (0,100).
    bhv, helm = make(Loiter, {"polygon": SQUARE, "speed": "2"})
    helm.nav(50, -150, heading=0, speed=2)
    step = helm.step(bhv)
    assert step.last("LOITER_MODE") == "acquiring_external"
    assert step.last("LOITER_ACQUIRE") == 1.0
    assert step.last("LOITER_INDEX") == 0.0
    ccw, helm2 = make(Loiter, {"polygon": SQUARE, "clockwise": "false"})
    helm2.nav(50, -150, heading=0, speed=2)
    assert helm2.step(ccw).last("LOITER_INDEX") == 3.0  # (100,0): polygon on the left


def test_acquire_mode_ends_at_first_arrival_then_stable(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "speed": "2", "capture_radius": "3"})
    _, modes = _fly(bhv, helm, 200)
    assert modes[0] == "acquiring_external"
    assert "stable" in modes
    first_stable = modes.index("stable")
    assert all(m.startswith("acquiring") for m in modes[:first_stable])
    assert all(m == "stable" for m in modes[first_stable:])


def test_acquiring_internal_from_the_centre(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "acquire_dist": "10"})
    helm.nav(50, 50, heading=45)
    step = helm.step(bhv)
    assert step.last("LOITER_MODE") == "acquiring_internal"
    assert step.last("LOITER_INDEX") == 2.0  # (100,100) is dead ahead at heading 45
    assert step.last("LOITER_DIST_TO_POLY") == 0.0


def test_leaving_the_stable_zone_starts_recovery(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "acquire_dist": "10"})
    helm.nav(0, 50)
    assert helm.step(bhv).last("LOITER_MODE") == "stable"
    helm.nav(-40, 50, speed=2)
    step = helm.step(bhv)
    assert step.last("LOITER_MODE") == "recovering_external"
    assert step.last("LOITER_DIST_TO_POLY") == pytest.approx(40.0)
    assert step.last("LOITER_ETA_TO_POLY") == pytest.approx(20.0)


def test_best_direction_follows_the_current_heading(make) -> None:
    # Heading east along the south edge from the west: clockwise would need a U-turn.
    bhv, helm = make(Loiter, {"polygon": SQUARE, "clockwise": "best"})
    helm.nav(-20, -5, heading=90)
    helm.step(bhv)
    assert bhv.clockwise is False
    bhv2, helm2 = make(Loiter, {"polygon": SQUARE, "clockwise": "best"})
    helm2.nav(-5, -20, heading=0)  # heading north along the west edge: clockwise
    helm2.step(bhv2)
    assert bhv2.clockwise is True


def test_center_assign_moves_the_polygon_keeping_its_shape(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE})
    assert bhv.set_param("center_assign", "x=100, y=-80") is None
    assert bhv.center() == pytest.approx((100, -80))
    assert bhv.set_param("ycenter_assign", "0") is None
    assert bhv.center() == pytest.approx((100, 0))
    xs = sorted({v[0] for v in bhv.vertices})
    assert xs == pytest.approx([50, 150])


def test_center_activate_recentres_at_each_run_entry(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "center_activate": "true"})
    helm.nav(300, 300)
    helm.step(bhv)
    assert bhv.center() == pytest.approx((300, 300))
    helm.nav(0, 0)
    helm.step(bhv)  # still running: no move
    assert bhv.center() == pytest.approx((300, 300))
    helm.step(bhv, runnable=False)
    helm.step(bhv)
    assert bhv.center() == pytest.approx((0, 0))


def test_present_position_center_assign(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "center_assign": "present_position"})
    helm.nav(-500, 20)
    helm.step(bhv)
    assert bhv.center() == pytest.approx((-500, 20))


def test_concave_polygon_rejected(make) -> None:
    bhv, _ = make(Loiter)
    problem = bhv.set_param("polygon", "0,0:50,20:100,0:100,100:0,100")
    assert problem is not None and problem.startswith("`polygon`: ") and "convex" in problem


def test_post_suffix_and_report(make) -> None:
    bhv, helm = make(Loiter, {"polygon": SQUARE, "post_suffix": "foo"})
    helm.nav(50, 50)
    step = helm.step(bhv)
    assert step.last("LOITER_INDEX_FOO") is not None
    assert str(step.last("LOITER_REPORT_FOO")).startswith("index=")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(3, 12), st.floats(10, 200), st.floats(0, 359), st.floats(1.2, 5.0), st.booleans())
def test_approach_from_outside_never_cuts_through_the_polygon(make, points, radius, side, away, clockwise) -> None:
    # Tiny capture and slip radii: the vehicle may start within the default 3 m of the entry vertex,
    # which would count it as reached at once and make the next vertex the target.
    bhv, helm = make(Loiter, {"polygon": f"format=radial, x=0, y=0, radius={radius}, pts={points}",
                              "clockwise": "true" if clockwise else "false", "acquire_dist": "1",
                              "capture_radius": "0.01", "slip_radius": "0.01"})
    start = project(0.0, 0.0, side, radius * away)
    helm.nav(*start, heading=0)
    helm.step(bhv)
    target = bhv.engine.current
    poly = bhv.polygon()
    for k in range(1, 20):  # the straight run to the entry vertex stays outside (tangent entry)
        px = start[0] + (target[0] - start[0]) * k / 20
        py = start[1] + (target[1] - start[1]) * k / 20
        assert not poly.contains(px, py) or poly.dist_to_boundary(px, py) < 1e-6 * radius
    # and the next vertex continues in the chosen direction round the centre
    after = bhv.engine.points[(bhv.engine.index + 1) % len(bhv.engine.points)]
    turn = (bearing(0, 0, *after) - bearing(0, 0, *target)) % 360
    assert (0 < turn < 180) == clockwise
