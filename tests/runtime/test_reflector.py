"""The Reflector: uniform tiling, directed and smart refinement, auto-peak and the string form,
checked against the underlying function evaluated at every grid point."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.coupler import evaluate_on_grid
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.reflector import (
    GridSampler,
    IndexBox,
    Refinement,
    ReflectorSpec,
    UnderlyingFunction,
    fit_box_scalar,
    fit_pieces,
    parse_reflector_spec,
    reflect,
    reflect_from_text,
    subtract,
    tile,
    uniform_edges,
)
from ivpc.runtime.zaic import BuildError

COURSE = DomainVar("course", 0, 359, 360)
SPEED = DomainVar("speed", 0, 4, 21)
HELM = IvPDomain((COURSE, SPEED))


def built(result: IvPFunction | BuildError) -> IvPFunction:
    assert isinstance(result, IvPFunction), str(result)
    return result


def dense(domain: IvPDomain, fn: UnderlyingFunction) -> np.ndarray:
    """The underlying function at every grid point (the oracle)."""
    shape = tuple(v.points for v in domain.vars)
    idx = np.stack([a.ravel() for a in np.indices(shape)], axis=1).astype(float)
    native = idx * np.array([v.delta for v in domain.vars]) + np.array([v.low for v in domain.vars])
    return np.asarray(fn(native)).reshape(shape)


def linear(x: np.ndarray) -> np.ndarray:
    return 2.0 * x[:, 0] - 15.0 * x[:, 1] + 3.0


def bump(x: np.ndarray) -> np.ndarray:
    # A CPA-like preference: high around course 120 at speed 2, low elsewhere.
    return 100.0 * np.exp(-(((x[:, 0] - 120.0) / 40.0) ** 2) - ((x[:, 1] - 2.0) / 1.0) ** 2)


def test_upstream_smoke_linear_function_600_uniform_500_smart_gives_540_pieces() -> None:
    # upstream-runtime.md §8.3: OF_Reflector(AOF_Linear).create(600, 500) -> 540 pieces.
    f = built(reflect(HELM, linear, ReflectorSpec(uniform_amount=600, smart_amount=500)))
    assert f.pieces == 540
    assert f.extra["smart_splits"] == 0  # a linear function fits every piece exactly
    values, counts = evaluate_on_grid(f)
    assert (counts == 1).all()
    truth = dense(HELM, linear)
    expected = (truth - truth.min()) * (100 / (truth.max() - truth.min()))
    np.testing.assert_allclose(values, expected, atol=1e-9)


def test_avoid_collision_build_info_string() -> None:
    text = "uniform_grid  = discrete @ course:9,speed:6 # uniform_piece = discrete @ course:3,speed:3"
    f = built(reflect_from_text(HELM, bump, text))
    assert f.pieces == 120 * 7  # course 360/3, speed ceil(21/3)
    assert f.grid == (8, 5)  # gelbox upper index = cell size - 1
    lowest, highest = np.nanmin(evaluate_on_grid(f)[0]), np.nanmax(evaluate_on_grid(f)[0])
    assert lowest == pytest.approx(0, abs=1e-9) and highest == pytest.approx(100)


def test_uniform_pieces_listed_in_reverse_generation_order() -> None:
    lo, hi = tile(IndexBox((0, 0), (9, 4)), (5, 3))
    # Generation: course fastest -> (0,0) (5,0) (0,3) (5,3); upstream prepends, so reversed.
    assert lo.tolist() == [[5, 3], [0, 3], [5, 0], [0, 0]]
    assert hi.tolist() == [[9, 4], [4, 4], [9, 2], [4, 2]]


def test_subtract_leaves_exactly_the_outside() -> None:
    parts = subtract((0, 0), (9, 9), IndexBox((3, 4), (5, 6)))
    covered = np.zeros((10, 10), dtype=int)
    for lo, hi in parts:
        covered[lo[0] : hi[0] + 1, lo[1] : hi[1] + 1] += 1
    inside = np.zeros((10, 10), dtype=bool)
    inside[3:6, 4:7] = True
    assert (covered[~inside] == 1).all() and (covered[inside] == 0).all()


@pytest.mark.parametrize(
    "text",
    [
        "uniform_piece = discrete @ depth:3",
        "uniform_piece = discrete @ course:x",
        "smart_amount = lots",
        "colour = blue",
        "refine_piece = discrete @ course:1",
        "refine_region = discrete @ course:0:10",
        "strict_range = maybe",
        "uniform_amount",
    ],
)
def test_bad_build_info_is_an_error_value(text: str) -> None:
    assert isinstance(parse_reflector_spec(HELM, text), BuildError)


@pytest.mark.parametrize(
    "spec",
    [
        ReflectorSpec(uniform_amount=0),
        ReflectorSpec(uniform_piece=(3,)),
        ReflectorSpec(uniform_piece=(0, 3)),
        ReflectorSpec(refinements=(Refinement(IndexBox((0, 0), (400, 3)), (1, 1)),)),
        ReflectorSpec(smart_thresh=-1),
    ],
)
def test_bad_spec_is_an_error_value(spec: ReflectorSpec) -> None:
    assert isinstance(reflect(HELM, bump, spec), BuildError)


def test_underlying_function_misbehaving_is_an_error_value() -> None:
    nan = reflect(HELM, lambda x: np.where(x[:, 0] > 100, np.nan, 1.0), ReflectorSpec(uniform_amount=50))
    short = reflect(HELM, lambda x: np.zeros(3), ReflectorSpec(uniform_amount=50))
    assert isinstance(nan, BuildError) and "non-finite" in str(nan)
    assert isinstance(short, BuildError) and "values for" in str(short)


def test_native_refine_region_is_snapped_to_the_grid() -> None:
    spec = parse_reflector_spec(
        HELM, "uniform_amount = 20 # refine_region = native @ course:90:120,speed:1.0:2.0 # refine_piece = discrete @ course:1,speed:1"
    )
    assert isinstance(spec, ReflectorSpec)
    assert spec.refinements[0].region == IndexBox((90, 5), (120, 10))
    f = built(reflect(HELM, bump, spec))
    inside = np.all((f.lo >= [90, 5]) & (f.hi <= [120, 10]), axis=1)
    assert int(inside.sum()) == 31 * 6 and (f.lo[inside] == f.hi[inside]).all()


# --- properties -----------------------------------------------------------------------------


@st.composite
def small_domains(draw: st.DrawFn) -> IvPDomain:
    dims = draw(st.integers(1, 3))
    names = ["a", "b", "c"][:dims]
    out = []
    for name in names:
        points = draw(st.integers(1, 40 if dims < 3 else 12))
        low = draw(st.floats(-10, 10))
        delta = draw(st.sampled_from([0.1, 0.5, 1.0, 3.0]))
        out.append(DomainVar(name, low, low + delta * (points - 1) if points > 1 else low, points))
    return IvPDomain(tuple(out))


def smooth(coeffs: list[float]) -> UnderlyingFunction:
    def fn(x: np.ndarray) -> np.ndarray:
        total = np.full(x.shape[0], coeffs[0])
        for d in range(x.shape[1]):
            total = total + coeffs[1 + d] * np.sin(x[:, d] * coeffs[4 + d]) + 0.01 * coeffs[1 + d] * x[:, d] ** 2
        return total

    return fn


coeff_lists = st.lists(st.floats(-20, 20), min_size=7, max_size=7)


@settings(max_examples=60, deadline=None)
@given(domain=small_domains(), data=st.data())
def test_uniform_and_directed_pieces_partition_the_domain(domain: IvPDomain, data: st.DataObject) -> None:
    points = tuple(v.points for v in domain.vars)
    if data.draw(st.booleans()):
        spec = ReflectorSpec(uniform_piece=tuple(data.draw(st.integers(1, p + 2)) for p in points))
        expected = math.prod(math.ceil(p / e) for p, e in zip(points, spec.uniform_piece or (), strict=True))
    else:
        amount = data.draw(st.integers(1, 500))
        spec = ReflectorSpec(uniform_amount=amount)
        expected = math.prod(math.ceil(p / e) for p, e in zip(points, uniform_edges(points, amount), strict=True))
        assert expected <= amount
    base = built(reflect(domain, smooth([1, 2, 3, 4, 0.3, 0.2, 0.1]), spec))
    assert base.pieces == expected
    assert (evaluate_on_grid(base)[1] == 1).all()
    lo = tuple(data.draw(st.integers(0, p - 1)) for p in points)
    hi = tuple(data.draw(st.integers(a, p - 1)) for a, p in zip(lo, points, strict=True))
    piece = tuple(data.draw(st.integers(1, 4)) for _ in points)
    refined = built(reflect(domain, smooth([1, 2, 3, 4, 0.3, 0.2, 0.1]),
                            ReflectorSpec(uniform_piece=spec.uniform_piece, uniform_amount=spec.uniform_amount,
                                          refinements=(Refinement(IndexBox(lo, hi), piece),))))
    assert (evaluate_on_grid(refined)[1] == 1).all()
    inside = np.all((refined.lo >= lo) & (refined.hi <= hi), axis=1)
    assert ((refined.hi[inside] - refined.lo[inside] + 1) <= piece).all()
    # Every grid point of the region lies in a piece inside the region.
    covered_inside = sum(int(np.prod(refined.hi[k] - refined.lo[k] + 1)) for k in np.flatnonzero(inside))
    assert covered_inside == math.prod(b - a + 1 for a, b in zip(lo, hi, strict=True))


@settings(max_examples=60, deadline=None)
@given(domain=small_domains(), coeffs=coeff_lists, amount=st.integers(1, 60), budget=st.integers(0, 300),
       thresh=st.floats(0, 5))
def test_smart_refinement_pieces_are_within_the_stated_fit_error(
    domain: IvPDomain, coeffs: list[float], amount: int, budget: int, thresh: float
) -> None:
    fn = smooth(coeffs)
    spec = ReflectorSpec(uniform_amount=amount, smart_amount=budget, smart_thresh=thresh,
                         error_mode="exhaustive", normalize=False)
    f = built(reflect(domain, fn, spec))
    values, counts = evaluate_on_grid(f)
    assert (counts == 1).all()
    truth = dense(domain, fn)
    stated = f.extra["max_fit_error"]
    assert isinstance(stated, float)
    assert np.abs(values - truth).max() <= stated + 1e-9
    per_piece = np.asarray(f.extra["fit_errors"])
    assert per_piece.shape == (f.pieces,)
    splits = f.extra["smart_splits"]
    assert isinstance(splits, int) and splits <= budget
    assert f.pieces == built(reflect(domain, fn, ReflectorSpec(uniform_amount=amount))).pieces + splits
    if splits < budget:
        # Refinement stopped early only because every piece fits within the threshold.
        assert stated <= thresh + 1e-9 * max(1.0, float(np.abs(truth).max()))


@settings(max_examples=60, deadline=None)
@given(domain=small_domains(), coeffs=coeff_lists, amount=st.integers(1, 80), budget=st.integers(0, 80))
def test_strict_range_keeps_pieces_within_the_underlying_range(
    domain: IvPDomain, coeffs: list[float], amount: int, budget: int
) -> None:
    fn = smooth(coeffs)
    f = built(reflect(domain, fn, ReflectorSpec(uniform_amount=amount, smart_amount=budget, normalize=False)))
    truth = dense(domain, fn)
    values = evaluate_on_grid(f)[0]
    slack = 1e-9 * max(1.0, float(np.abs(truth).max()))
    assert values.min() >= truth.min() - slack and values.max() <= truth.max() + slack


@settings(max_examples=40, deadline=None)
@given(domain=small_domains(), c=st.lists(st.floats(-50, 50), min_size=4, max_size=4), amount=st.integers(1, 100))
def test_linear_functions_are_reproduced_exactly(domain: IvPDomain, c: list[float], amount: int) -> None:
    def fn(x: np.ndarray) -> np.ndarray:
        return np.asarray(c[0] + x @ np.asarray(c[1 : 1 + x.shape[1]]), dtype=np.float64)

    f = built(reflect(domain, fn, ReflectorSpec(uniform_amount=amount, normalize=False)))
    truth = dense(domain, fn)
    np.testing.assert_allclose(evaluate_on_grid(f)[0], truth, atol=1e-9 * max(1.0, float(np.abs(truth).max())))


def test_auto_peak_puts_the_maximum_on_a_single_point() -> None:
    f = built(reflect(HELM, bump, ReflectorSpec(uniform_amount=50, auto_peak=True)))
    cuts = f.extra["auto_peak_cuts"]
    assert isinstance(cuts, int) and cuts > 0
    slopes = f.coef[:, :-1]
    top = np.where(slopes < 0, slopes * f.lo, slopes * f.hi).sum(axis=1) + f.coef[:, -1]
    best = int(np.argmax(top))
    assert (f.lo[best] == f.hi[best]).all()
    # The peak point is where the underlying function is (nearly) at its maximum.
    truth = dense(HELM, bump)
    assert truth[tuple(f.lo[best])] >= 0.9 * truth.max()
    assert (evaluate_on_grid(f)[1] == 1).all()


@settings(max_examples=60, deadline=None)
@given(domain=small_domains(), coeffs=coeff_lists, data=st.data(), strict=st.booleans())
def test_scalar_refit_matches_the_vectorised_fit(
    domain: IvPDomain, coeffs: list[float], data: st.DataObject, strict: bool
) -> None:
    # Refinement refits single boxes in plain Python; it must agree with the batch fit.
    fn = smooth(coeffs)
    sampler = GridSampler(domain, fn)
    assert sampler.densify() and sampler.dense is not None
    points = [v.points for v in domain.vars]
    lo = [data.draw(st.integers(0, p - 1)) for p in points]
    hi = [data.draw(st.integers(a, p - 1)) for a, p in zip(lo, points, strict=True)]
    batch = fit_pieces(np.asarray([lo]), np.asarray([hi]), sampler, strict_range=strict, error_mode="samples")
    coef, error = fit_box_scalar(lo, hi, sampler.dense, strict_range=strict)
    scale = max(1.0, float(np.abs(sampler.dense).max()))
    np.testing.assert_allclose(coef, batch.coef[0], rtol=1e-9, atol=1e-9 * scale)
    assert error == pytest.approx(float(batch.error[0]), rel=1e-9, abs=1e-9 * scale)


def test_plateau_and_basin_regions_become_single_constant_pieces() -> None:
    plateau, basin = IndexBox((100, 5), (140, 15)), IndexBox((300, 0), (359, 3))
    spec = ReflectorSpec(uniform_piece=(10, 4), plateaus=(plateau,), basins=(basin,),
                         known_max=100.0, known_min=0.0, normalize=False)
    f = built(reflect(HELM, bump, spec))
    assert (evaluate_on_grid(f)[1] == 1).all()
    assert f.lo[-2].tolist() == [100, 5] and f.hi[-2].tolist() == [140, 15]
    assert f.coef[-2].tolist() == [0.0, 0.0, 100.0] and f.coef[-1].tolist() == [0.0, 0.0, 0.0]
    parsed = parse_reflector_spec(HELM, "uniform_piece = discrete @ course:10,speed:4 # "
                                  "plateau_region = discrete @ course:100:140,speed:5:15")
    assert isinstance(parsed, ReflectorSpec) and parsed.plateaus == (plateau,)
    overlapping = ReflectorSpec(plateaus=(plateau,), basins=(IndexBox((120, 0), (130, 20)),))
    assert isinstance(reflect(HELM, bump, overlapping), BuildError)


@settings(max_examples=40, deadline=None)
@given(domain=small_domains(), data=st.data(), amount=st.integers(1, 200), mode=st.sampled_from(["samples", "exhaustive"]))
def test_plateau_regions_keep_the_partition_and_the_stated_error(
    domain: IvPDomain, data: st.DataObject, amount: int, mode: str
) -> None:
    points = [v.points for v in domain.vars]
    lo = tuple(data.draw(st.integers(0, p - 1)) for p in points)
    hi = tuple(data.draw(st.integers(a, p - 1)) for a, p in zip(lo, points, strict=True))
    fn = smooth([1, 2, 3, 4, 0.3, 0.2, 0.1])
    known = data.draw(st.none() | st.floats(-10, 10))
    spec = ReflectorSpec(uniform_amount=amount, plateaus=(IndexBox(lo, hi),), known_max=known,
                         smart_amount=data.draw(st.integers(0, 50)), normalize=False,
                         error_mode="exhaustive" if mode == "exhaustive" else "samples")
    f = built(reflect(domain, fn, spec))
    values, counts = evaluate_on_grid(f)
    assert (counts == 1).all()
    if mode == "exhaustive":
        stated = f.extra["max_fit_error"]
        assert isinstance(stated, float)
        assert np.abs(values - dense(domain, fn)).max() <= stated + 1e-9


def test_reflector_output_solves_to_its_best_grid_point() -> None:
    solver = pytest.importorskip("ivpc.runtime.solver", reason="the C solver extension is not built")
    f = built(reflect_from_text(HELM, bump, "uniform_piece = discrete @ course:3,speed:3 # "
                                "uniform_grid = discrete @ course:9,speed:6 # smart_amount = 200"))
    f.pwt = 100
    result = solver.solve(HELM, [f])
    values = evaluate_on_grid(f)[0] * 100
    assert result.found and result.value == pytest.approx(float(values.max()))
    assert values[result.index] == pytest.approx(float(values.max()))


@settings(max_examples=60, deadline=None)
@given(
    course_points=st.integers(min_value=3, max_value=60),
    speed_points=st.integers(min_value=1, max_value=12),
    piece=st.tuples(st.integers(min_value=1, max_value=5), st.integers(min_value=1, max_value=5)),
    seed=st.integers(min_value=0, max_value=2**31),
    smart=st.integers(min_value=0, max_value=5),
)
def test_a_function_constant_along_a_variable_is_fitted_the_same_once_per_stripe(
        course_points: int, speed_points: int, piece: tuple[int, int], seed: int, smart: int) -> None:
    """`constant_in`: the fit of pieces sharing their course ranges is computed once; the result
    must be exactly the function the full fit builds (AvoidObstacleV24's speed-free utility)."""
    domain = IvPDomain((DomainVar("course", 0, course_points - 1, course_points),
                        DomainVar("speed", 0, 4, speed_points)))
    table = np.random.default_rng(seed).uniform(0, 100, size=course_points)

    def fn(x: np.ndarray) -> np.ndarray:
        return np.asarray(table[np.rint(x[:, 0]).astype(int)], dtype=np.float64)

    spec = ReflectorSpec(uniform_piece=piece, smart_amount=smart, smart_thresh=1.0)
    full = built(reflect(domain, fn, spec))
    fast = built(reflect(domain, fn, ReflectorSpec(uniform_piece=piece, smart_amount=smart, smart_thresh=1.0,
                                                   constant_in=("speed",))))
    assert np.array_equal(full.lo, fast.lo) and np.array_equal(full.hi, fast.hi)
    assert np.array_equal(full.coef, fast.coef)
    assert np.array_equal(full.extra["fit_errors"], fast.extra["fit_errors"])
