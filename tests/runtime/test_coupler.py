"""The coupler: golden case G9 (upstream-runtime.md §8.4), the coupled function against a dense
oracle built from its inputs, normalization semantics and errors as values."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.coupler import (
    couple,
    couple_raw,
    evaluate_on_grid,
    expand_to_domain,
    normalize,
    value_range,
)
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.zaic import BuildError, PeakComponent, Quirks, zaic_peak

COURSE = DomainVar("course", 0, 359, 360)
SPEED = DomainVar("speed", 0, 4, 21)
HELM = IvPDomain((COURSE, SPEED))


def built(result: IvPFunction | BuildError) -> IvPFunction:
    assert isinstance(result, IvPFunction), str(result)
    return result


def waypoint_course(relang: float, heading: float) -> IvPFunction:
    return built(
        zaic_peak(
            HELM, "course",
            [PeakComponent(relang, 0, 180, 50, 0, 100), PeakComponent(heading, 30, 180, 5, 0, 20)],
            wrap=True, combine="sum",
        )
    )


def waypoint_speed(cruise: float) -> IvPFunction:
    return built(zaic_peak(HELM, "speed", [PeakComponent(cruise, cruise / 2, 1.6, 20)]))


def helm_value(f: IvPFunction, pwt: float) -> np.ndarray:
    """What the solver maximizes for one function: normalized if its range exceeds 100, times pwt
    (Problem::addOF, §2.1), spread over course x speed."""
    values, counts = evaluate_on_grid(f)
    assert (counts == 1).all()
    low, high = float(values.min()), float(values.max())
    if high - low > 100:
        values = (values - low) * (100 / (high - low))
    values = values * pwt
    return values if values.ndim == 2 else np.broadcast_to(values[None, :], (COURSE.points, SPEED.points))


def test_g9_coupled_waypoint_function_and_its_decision() -> None:
    coupled = built(couple(waypoint_course(45.3, 180), waypoint_speed(2.0)))
    assert coupled.domain.names == ("course", "speed")
    assert coupled.pieces == 24
    assert coupled.lo[0].tolist() == [0, 0] and coupled.hi[0].tolist() == [45, 5]
    np.testing.assert_allclose(coupled.coef[0], [0.346594, 7.142857, 34.403255], atol=1e-6)
    # Brute-force decision with a speed-only preference at 0.5 (bw 0.2), pwt 100 and 200.
    slow = built(zaic_peak(HELM, "speed", [PeakComponent(0.5, 0, 0.2)]))
    total = helm_value(coupled, 100) + helm_value(slow, 200)
    best = np.unravel_index(int(np.argmax(total)), total.shape)
    assert COURSE.value(int(best[0])) == 45 and SPEED.value(int(best[1])) == pytest.approx(0.6)
    assert float(total.max()) == pytest.approx(17142.857143, abs=1e-5)
    assert np.count_nonzero(np.isclose(total, total.max(), rtol=0, atol=1e-9)) == 1


def test_pair_order_is_first_function_outer() -> None:
    course = waypoint_course(45.3, 180)
    speed = waypoint_speed(2.0)
    coupled = built(couple_raw(course, speed))
    for k in range(coupled.pieces):
        i, j = divmod(k, speed.pieces)
        assert coupled.lo[k].tolist() == [int(course.lo[i, 0]), int(speed.lo[j, 0])]
        assert coupled.coef[k, -1] == pytest.approx(course.coef[i, -1] + speed.coef[j, -1])


def test_inputs_are_not_modified() -> None:
    course, speed = waypoint_course(10, 350), waypoint_speed(1.0)
    before = (course.coef.copy(), speed.coef.copy(), course.lo.copy())
    built(couple(course, speed, 70, 30))
    np.testing.assert_array_equal(course.coef, before[0])
    np.testing.assert_array_equal(speed.coef, before[1])
    np.testing.assert_array_equal(course.lo, before[2])


@pytest.mark.parametrize("weights", [(0, 50), (50, -1), (float("nan"), 50), (50, float("inf"))])
def test_bad_weights_are_errors(weights: tuple[float, float]) -> None:
    out = couple(waypoint_course(0, 0), waypoint_speed(1.0), *weights)
    assert isinstance(out, BuildError) and "weight" in str(out)


def test_shared_variable_is_an_error() -> None:
    out = couple(waypoint_course(0, 0), waypoint_course(90, 0))
    assert isinstance(out, BuildError) and "course" in str(out)


def test_constant_input_keeps_raw_utility_upstream_and_is_filled_when_fixed() -> None:
    flat = IvPFunction(
        domain=IvPDomain((SPEED,)), lo=np.array([[0]], dtype=np.int32), hi=np.array([[20]], dtype=np.int32),
        coef=np.array([[0.0, 7.0]]),
    )
    assert value_range(normalize(flat, 0, 50)) == (7.0, 7.0)
    assert value_range(normalize(flat, 0, 50, quirks=Quirks.FIXED)) == (50.0, 50.0)
    # Either way the coupled course preference decides alone and spans [0, 100].
    for quirks in Quirks:
        coupled = built(couple(waypoint_course(45.3, 180), flat, quirks=quirks))
        values, _ = evaluate_on_grid(coupled)
        assert values.min() == pytest.approx(0, abs=1e-9) and values.max() == pytest.approx(100)
        assert int(np.argmax(values[:, 0])) == 45


@st.composite
def peak(draw: st.DrawFn, var: DomainVar) -> PeakComponent:
    width = var.high - var.low
    return PeakComponent(
        summit=draw(st.floats(var.low, var.high)),
        peakwidth=draw(st.floats(0, width / 2)),
        basewidth=draw(st.floats(0, width)),
        summitdelta=draw(st.floats(0, 60)),
        maxutil=draw(st.floats(1, 300)),
    )


@settings(max_examples=60, deadline=None)
@given(
    data=st.data(), w1=st.floats(0.5, 200), w2=st.floats(0.5, 200), renormalize=st.booleans(),
)
def test_coupled_function_equals_weighted_sum_of_normalized_inputs(
    data: st.DataObject, w1: float, w2: float, renormalize: bool
) -> None:
    course = built(zaic_peak(HELM, "course", data.draw(st.lists(peak(COURSE), min_size=1, max_size=2)), wrap=True))
    speed = built(zaic_peak(HELM, "speed", [data.draw(peak(SPEED))]))
    coupled = built(couple(course, speed, w1, w2, normalize_result=renormalize))
    values, counts = evaluate_on_grid(coupled)
    assert (counts == 1).all()  # the product of two partitions is a partition
    assert coupled.pieces == course.pieces * speed.pieces

    def scaled(f: IvPFunction, weight: float) -> np.ndarray:
        dense, _ = evaluate_on_grid(f)
        low, high = float(dense.min()), float(dense.max())
        return (dense - low) * (weight / (high - low)) if high > low else dense

    expected = scaled(course, w1)[:, None] + scaled(speed, w2)[None, :]
    if renormalize:
        expected = (expected - expected.min()) * (100 / (expected.max() - expected.min()))
        assert values.min() == pytest.approx(0, abs=1e-9) and values.max() == pytest.approx(100)
    np.testing.assert_allclose(values, expected, atol=1e-7 * max(1.0, float(np.abs(expected).max())))


def test_g9_with_the_c_solver() -> None:
    solver = pytest.importorskip("ivpc.runtime.solver", reason="the C solver extension is not built")
    coupled = built(couple(waypoint_course(45.3, 180), waypoint_speed(2.0)))
    coupled.pwt = 100
    slow = built(expand_to_domain(built(zaic_peak(HELM, "speed", [PeakComponent(0.5, 0, 0.2)])), HELM))
    slow.pwt = 200
    result = solver.solve(HELM, [coupled, slow])
    assert result.found
    assert result.point[0] == 45 and result.point[1] == pytest.approx(0.6)
    assert result.value == pytest.approx(17142.857143, abs=1e-5)


def test_expand_to_domain_keeps_values_along_the_new_variable() -> None:
    speed = waypoint_speed(1.5)
    wide = built(expand_to_domain(speed, HELM))
    assert wide.domain == HELM
    values, counts = evaluate_on_grid(wide)
    assert (counts == 1).all()
    np.testing.assert_allclose(values, np.broadcast_to(evaluate_on_grid(speed)[0][None, :], values.shape))
    assert isinstance(expand_to_domain(speed, IvPDomain((COURSE,))), BuildError)
