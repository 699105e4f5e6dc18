"""ZAIC builders: the upstream golden cases (upstream-runtime.md §8.4 G1-G8) piece for piece,
parameter errors as values, and properties of the utility shapes and of the extracted pieces."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.zaic import (
    BuildError,
    PeakComponent,
    Quirks,
    extract_pieces,
    nearest_index,
    zaic_hdg,
    zaic_hdg_values,
    zaic_heq,
    zaic_leq,
    zaic_peak,
    zaic_peak_values,
    zaic_spd,
    zaic_vector,
)

COURSE = DomainVar("course", 0, 359, 360)
SPEED = DomainVar("speed", 0, 4, 21)
HELM = IvPDomain((COURSE, SPEED))

Piece = tuple[int, int, float, float]


def built(result: IvPFunction | BuildError) -> IvPFunction:
    assert isinstance(result, IvPFunction), str(result)
    return result


def assert_pieces(f: IvPFunction, expected: list[Piece], places: float = 1e-6) -> None:
    got = [(int(f.lo[k, 0]), int(f.hi[k, 0]), float(f.coef[k, 0]), float(f.coef[k, 1])) for k in range(f.pieces)]
    assert [(g[0], g[1]) for g in got] == [(e[0], e[1]) for e in expected], got
    for g, e in zip(got, expected, strict=True):
        assert g[2] == pytest.approx(e[2], abs=places), (g, e)
        assert g[3] == pytest.approx(e[3], abs=places), (g, e)


def piece_values(f: IvPFunction) -> np.ndarray:
    """Value of the first piece covering each index (NaN where none does), as the solver sees it."""
    n = f.domain.vars[0].points
    out = np.full(n, np.nan)
    for k in range(f.pieces - 1, -1, -1):
        idx = np.arange(f.lo[k, 0], f.hi[k, 0] + 1)
        out[idx] = f.coef[k, 0] * idx + f.coef[k, 1]
    return out


def coverage(f: IvPFunction) -> np.ndarray:
    counts = np.zeros(f.domain.vars[0].points, dtype=int)
    for k in range(f.pieces):
        counts[f.lo[k, 0] : f.hi[k, 0] + 1] += 1
    return counts


# --- golden cases G1-G8 ---------------------------------------------------------------------


def test_g1_constant_heading_default_peak() -> None:
    f = built(zaic_peak(HELM, "course", [PeakComponent(90, 10, 170, 25)], wrap=True))
    assert f.domain.names == ("course",)
    assert_pieces(
        f,
        [(0, 80, 0.441176, 39.705882), (81, 90, 2.5, -125), (91, 100, -2.5, 325),
         (101, 270, -0.441176, 119.117647), (271, 359, 0.441176, -119.117647)],
    )


def test_g2_waypoint_course_two_summits_summed() -> None:
    f = built(
        zaic_peak(
            HELM, "course",
            [PeakComponent(45.3, 0, 180, 50, 0, 100), PeakComponent(180, 30, 180, 5, 0, 20)],
            wrap=True, combine="sum",
        )
    )
    assert_pieces(
        f,
        [(0, 45, 0.638889, 77.333333), (46, 150, -0.472222, 127.666667), (151, 180, -0.388889, 115.166667),
         (181, 210, -0.722222, 175.166667), (211, 225, -0.638889, 157.666667), (226, 359, 0.472222, -92.666667)],
    )
    values = piece_values(f)
    assert values.min() == pytest.approx(13.916667, abs=1e-6)
    assert values.max() == pytest.approx(106.083333, abs=1e-6)


def test_g3_waypoint_speed_peak() -> None:
    speed41 = IvPDomain((DomainVar("speed", 0, 4, 41),))
    f = built(zaic_peak(speed41, "speed", [PeakComponent(1.2, 0.6, 1.6, 20)]))
    assert_pieces(
        f, [(0, 6, 5, 50), (7, 12, 3.333333, 60), (13, 18, -3.333333, 140), (19, 34, -5, 170), (35, 40, 0, 0)]
    )


def test_g4_zaic_spd() -> None:
    f = built(zaic_spd(HELM, "speed", 2.0, 0.1, 2.4, 70, 20))
    assert_pieces(f, [(0, 1, 70, 0), (2, 10, 3.333333, 66.666667), (11, 12, -40, 500), (13, 20, -2.5, 50)])


def test_g5_zaic_heq_leaves_top_index_uncovered_upstream() -> None:
    f = built(zaic_heq(HELM, "speed", 4, 1))
    assert_pieces(f, [(15, 19, 20, -300), (0, 14, 1e-5, 0)], places=1e-12)
    assert coverage(f)[20] == 0
    assert any("top index 20" in str(n) for n in f.extra["notes"])  # type: ignore[attr-defined]


def test_g6_zaic_leq_with_summit_delta() -> None:
    f = built(zaic_leq(HELM, "speed", 1, 1, 10))
    assert_pieces(f, [(0, 4, 1e-5, 100), (5, 5, 0, 110), (6, 10, -20, 200), (11, 20, -1e-5, 0)], places=1e-12)


def test_g7_zaic_hdg() -> None:
    f = built(zaic_hdg(HELM, "course", 90, 30, 60, 50, 40, 0, 0, 100))
    assert_pieces(
        f,
        [(0, 60, 0.333333, 30), (61, 90, 1.666667, -50), (91, 150, -1, 190),
         (151, 270, -0.333333, 90), (271, 359, 0.333333, -90)],
    )


def test_g8_summit_insist_picks_the_nearest_grid_point() -> None:
    # 6*0.2 = 1.2000000000000002 is marginally closer to 1.3 than 7*0.2 is.
    f = built(zaic_peak(HELM, "speed", [PeakComponent(1.3)]))
    assert_pieces(f, [(0, 5, 0, 0), (6, 7, -100, 700), (8, 20, 0, 0)])


# --- parameter errors are values ------------------------------------------------------------


@pytest.mark.parametrize(
    "result",
    [
        lambda: zaic_peak(HELM, "depth", [PeakComponent(5)]),
        lambda: zaic_peak(HELM, "course", []),
        lambda: zaic_peak(HELM, "course", [PeakComponent(90, minutil=50, maxutil=50)]),
        lambda: zaic_peak(HELM, "course", [PeakComponent(math.nan)]),
        lambda: zaic_heq(HELM, "speed", 2, -1),
        lambda: zaic_leq(HELM, "speed", 2, 1, minutil=100, maxutil=0),
        lambda: zaic_spd(HELM, "speed", math.inf),
        lambda: zaic_hdg(HELM, "speed", 90, 30, 30),
        lambda: zaic_hdg(HELM, "course", 90, 30, 30, lminutil=100, hminutil=100, maxutil=100),
    ],
)
def test_bad_parameters_give_build_error_not_exception(result: object) -> None:
    out = result()  # type: ignore[operator]
    assert isinstance(out, BuildError)
    assert out.messages and all(m for m in out.messages)


def test_negative_widths_are_clipped_and_reported() -> None:
    f = built(zaic_peak(HELM, "course", [PeakComponent(90, -5, 170, 25)], wrap=True))
    notes = f.extra["notes"]
    assert isinstance(notes, list) and any("peakwidth" in n for n in notes)
    # pw clipped to 0 => summitdelta ignored, the summit is worth maxutil.
    assert piece_values(f)[90] == pytest.approx(100)


# --- quirk choices --------------------------------------------------------------------------


def test_heq_fixed_covers_the_top_index() -> None:
    f = built(zaic_heq(HELM, "speed", 4, 1, quirks=Quirks.FIXED))
    assert (coverage(f) == 1).all()
    assert piece_values(f)[20] == pytest.approx(100, abs=1e-3)


def test_hleq_fixed_accounts_for_domain_low() -> None:
    depth = IvPDomain((DomainVar("depth", 10, 30, 21),))
    upstream = built(zaic_leq(depth, "depth", 20, 4))
    fixed = built(zaic_leq(depth, "depth", 20, 4, quirks=Quirks.FIXED))
    # depth 20 is index 10; 24 is index 14. Upstream reads the summit as index 20.
    assert piece_values(fixed)[10] == pytest.approx(100, abs=1e-3)
    assert piece_values(fixed)[15] == pytest.approx(0, abs=1e-3)
    assert piece_values(upstream)[15] == pytest.approx(100, abs=1e-3)


def test_spd_adjacent_vertices_overlap_upstream_but_not_fixed() -> None:
    # med 2.0 -> index 10, hgh 2.2 -> index 11: adjacent vertices before the last pair.
    upstream = built(zaic_spd(HELM, "speed", 2.0, 1.0, 2.2, 70, 20))
    fixed = built(zaic_spd(HELM, "speed", 2.0, 1.0, 2.2, 70, 20, quirks=Quirks.FIXED))
    assert coverage(upstream)[10] == 2
    assert (coverage(fixed) == 1).all()
    np.testing.assert_allclose(piece_values(upstream), piece_values(fixed))


def test_last_point_break_order() -> None:
    # A summit at the last index makes the last point break off its run.
    upstream = built(zaic_peak(HELM, "speed", [PeakComponent(4.0)]))
    fixed = built(zaic_peak(HELM, "speed", [PeakComponent(4.0)], quirks=Quirks.FIXED))
    assert [int(v) for v in upstream.lo[:, 0]] == [20, 0]
    assert [int(v) for v in fixed.lo[:, 0]] == [0, 20]
    np.testing.assert_allclose(piece_values(upstream), piece_values(fixed))


def test_one_point_domain() -> None:
    single = IvPDomain((DomainVar("depth", 5, 5, 1),))
    assert built(zaic_peak(single, "depth", [PeakComponent(5, 1, 1)])).pieces == 0
    fixed = built(zaic_peak(single, "depth", [PeakComponent(5, 1, 1)], quirks=Quirks.FIXED))
    assert fixed.pieces == 1 and piece_values(fixed)[0] == pytest.approx(100)


# --- properties -----------------------------------------------------------------------------

finite = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def domains(draw: st.DrawFn) -> DomainVar:
    low = draw(st.floats(-50, 50))
    points = draw(st.integers(2, 400))
    delta = draw(st.sampled_from([0.05, 0.1, 0.2, 0.25, 1.0, 2.5]))
    return DomainVar("x", low, low + delta * (points - 1), points)


@st.composite
def components(draw: st.DrawFn, var: DomainVar) -> PeakComponent:
    width = var.high - var.low
    mn = draw(st.floats(-100, 100))
    mx = mn + draw(st.floats(0.5, 200))
    return PeakComponent(
        summit=draw(st.floats(var.low - width / 2, var.high + width / 2)),
        peakwidth=draw(st.floats(0, width)),
        basewidth=draw(st.floats(0, width)),
        summitdelta=draw(st.floats(0, 300)),
        minutil=mn,
        maxutil=mx,
    )


@settings(max_examples=200, deadline=None)
@given(data=st.data())
def test_peak_values_within_utility_range_and_pieces_partition(data: st.DataObject) -> None:
    var = data.draw(domains())
    comps = data.draw(st.lists(components(var), min_size=1, max_size=3))
    wrap = data.draw(st.booleans())
    combine: Literal["max", "sum"] = "sum" if data.draw(st.booleans()) else "max"
    values = zaic_peak_values(var, comps, wrap=wrap, combine=combine)
    assert not isinstance(values, BuildError)
    if combine == "max":
        low, high = min(c.minutil for c in comps), max(c.maxutil for c in comps)
    else:
        low, high = sum(c.minutil for c in comps), sum(c.maxutil for c in comps)
    slack = 1e-9 * max(1.0, abs(low), abs(high))
    assert values.min() >= low - slack and values.max() <= high + slack
    for quirks in Quirks:
        f = built(zaic_peak(IvPDomain((var,)), "x", comps, wrap=wrap, combine=combine, quirks=quirks))
        assert (coverage(f) == 1).all()
        # Chords stay within a few extraction tolerances of the exact point values.
        assert np.abs(piece_values(f) - values).max() <= 0.0031 * max(1.0, len(comps))


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_peak_utility_never_increases_away_from_the_summit(data: st.DataObject) -> None:
    var = data.draw(domains())
    c = data.draw(components(var))
    values = zaic_peak_values(var, [c], summit_insist=False)
    assert not isinstance(values, BuildError)
    x = np.arange(var.points) * var.delta + var.low
    order = np.argsort(np.abs(x - c.summit), kind="stable")
    assert (np.diff(values[order]) <= 1e-9 * max(1.0, abs(c.maxutil))).all()


@settings(max_examples=100, deadline=None)
@given(
    summit=st.integers(0, 359), shift=st.integers(-400, 400),
    pw=st.integers(0, 90), bw=st.integers(0, 180), sd=st.floats(0, 100),
)
def test_wrapped_course_peak_rotates_with_its_summit(summit: int, shift: int, pw: int, bw: int, sd: float) -> None:
    a = zaic_peak_values(COURSE, [PeakComponent(summit, pw, bw, sd)], wrap=True)
    b = zaic_peak_values(COURSE, [PeakComponent((summit + shift) % 360, pw, bw, sd)], wrap=True)
    assert not isinstance(a, BuildError) and not isinstance(b, BuildError)
    np.testing.assert_allclose(np.roll(a, shift % 360), b, atol=1e-9)


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_summit_insist_makes_a_flat_function_prefer_the_nearest_point(data: st.DataObject) -> None:
    var = data.draw(domains())
    summit = data.draw(st.floats(var.low - 10, var.high + 10))
    values = zaic_peak_values(var, [PeakComponent(summit)])
    assert not isinstance(values, BuildError)
    best = int(np.argmax(values))
    assert values[best] == 100 and np.count_nonzero(values == 100) == 1
    x = np.arange(var.points) * var.delta + var.low
    assert abs(x[best] - summit) <= np.abs(x - summit).min() + 1e-12


@settings(max_examples=300, deadline=None)
@given(
    data=st.data(), high_side=st.booleans(), quirks=st.sampled_from(list(Quirks)),
    sd=st.sampled_from([0.0, 5.0, 30.0]), mn=st.floats(-50, 50), span=st.floats(1, 200),
)
def test_heq_leq_cover_the_domain_and_stay_in_range(
    data: st.DataObject, high_side: bool, quirks: Quirks, sd: float, mn: float, span: float
) -> None:
    var = data.draw(domains())
    if quirks is Quirks.UPSTREAM:
        var = DomainVar("x", 0, var.high - var.low, var.points)  # upstream is only right for low 0
    summit = data.draw(st.floats(var.low - 5, var.high + 5))
    basewidth = data.draw(st.floats(0, var.high - var.low))
    build = zaic_heq if high_side else zaic_leq
    f = built(build(IvPDomain((var,)), "x", summit, basewidth, sd, mn, mn + span, quirks=quirks))
    counts = coverage(f)
    if high_side and quirks is Quirks.UPSTREAM and counts[-1] == 0:
        assert (counts[:-1] == 1).all()  # the documented top-index gap, and nothing else
        counts = counts[:-1]
    assert (counts == 1).all()
    values = piece_values(f)[: counts.size]
    tie = 1e-5 * var.points + 1e-9
    # Upstream's ramp length comes from the rounded basewidth, so it may overshoot one step.
    undershoot = 0.0 if quirks is Quirks.FIXED else span
    assert values.min() >= mn - undershoot - tie and values.max() <= mn + span + sd + tie
    if quirks is Quirks.FIXED and sd == 0:
        # Utility never falls toward the preferred side (tie-breaking slopes aside).
        steps = np.diff(values)
        assert ((steps >= -tie) if high_side else (steps <= tie)).all()
        assert values.max() == pytest.approx(mn + span, abs=tie)


@settings(max_examples=200, deadline=None)
@given(
    data=st.data(), quirks=st.sampled_from(list(Quirks)),
    utils=st.lists(st.floats(-20, 150), min_size=4, max_size=4), top=st.floats(0, 120),
)
def test_spd_peaks_at_the_medium_speed_within_its_utility_range(
    data: st.DataObject, quirks: Quirks, utils: list[float], top: float
) -> None:
    var = data.draw(domains())
    med, low, high = (data.draw(st.floats(var.low - 1, var.high + 1)) for _ in range(3))
    f = built(zaic_spd(IvPDomain((var,)), "x", med, low, high, utils[0], utils[1], utils[2], utils[3], top, quirks=quirks))
    counts = coverage(f)
    assert (counts >= 1).all()
    if quirks is Quirks.FIXED:
        assert (counts == 1).all()
    values = piece_values(f)
    assert values.min() >= -1e-9 and values.max() <= top + 1e-9
    med_index = min(max(int((min(max(med, var.low), var.high) - var.low) / var.delta + 0.5), 0), var.points - 1)
    assert values[med_index] == pytest.approx(top)


@settings(max_examples=150, deadline=None)
@given(
    summit=st.floats(0, 359.99), ldelta=st.floats(0, 180), hdelta=st.floats(0, 180),
    lutil=st.floats(0, 100), hutil=st.floats(0, 100), lmin=st.floats(0, 40), hmin=st.floats(0, 40),
)
def test_hdg_pieces_track_point_values_within_range(
    summit: float, ldelta: float, hdelta: float, lutil: float, hutil: float, lmin: float, hmin: float
) -> None:
    f = built(zaic_hdg(HELM, "course", summit, ldelta, hdelta, lutil, hutil, lmin, hmin, 100))
    assert (coverage(f) == 1).all()
    values = zaic_hdg_values(
        COURSE, summit, ldelta, hdelta, min(max(lutil, lmin), 100), min(max(hutil, hmin), 100), lmin, hmin, 100
    )
    assert values.min() >= min(lmin, hmin) - 1e-9 and values.max() <= 100 + 1e-9
    assert np.abs(piece_values(f) - values).max() <= 0.0031


def naive_extraction(values: list[float]) -> list[tuple[int, int, float, float]]:
    """§3.1 read literally, one point at a time (the oracle for the vectorised extraction)."""
    n = len(values)
    pieces: list[tuple[int, int, float, float]] = []

    def chord(first: int, last: int) -> None:
        slope = 0.0 if last == first else (values[last] - values[first]) / (last - first)
        pieces.append((first, last, slope, values[first] - slope * first))

    if n < 2:
        return pieces
    first = 0
    trend: float | None = None
    for i in range(1, n):
        if trend is None:
            trend = values[i] - values[first]
            if i == n - 1:
                chord(first, i)
            continue
        step = values[i] - values[i - 1]
        off = abs(values[first] + trend * (i - first) - values[i]) > 0.001
        against = (trend > 0 and step < 0) or (trend < 0 and step > 0)
        if off or against:
            if i == n - 1:
                chord(i, i)
                chord(first, i - 1)
            else:
                chord(first, i - 1)
                first, trend = i, None
        elif i == n - 1:
            chord(first, i)
    return pieces


@st.composite
def wobbly_values(draw: st.DrawFn) -> list[float]:
    """Piecewise-linear runs plus optional noise at and around the tolerance."""
    values: list[float] = [draw(st.floats(-100, 100))]
    n = draw(st.integers(1, 120))
    while len(values) < n:
        slope = draw(st.sampled_from([0.0, 1.0, -1.0, 0.25, -2.5, 1e-5, -1e-5])) + draw(
            st.sampled_from([0.0, 0.0, 1e-12, -1e-9, 3e-4, -0.0011])
        )
        for _ in range(draw(st.integers(1, 30))):
            noise = draw(st.sampled_from([0.0, 0.0, 0.0, 1e-13, -1e-13, 0.0009, -0.0012]))
            values.append(values[-1] + slope + noise)
    return values[:n]


@settings(max_examples=250, deadline=None)
@given(values=wobbly_values())
def test_vectorised_extraction_equals_the_point_by_point_rule(values: list[float]) -> None:
    got = extract_pieces(np.asarray(values, dtype=np.float64))
    pieces = list(zip(got.lo.tolist(), got.hi.tolist(), got.slope.tolist(), got.intercept.tolist(), strict=True))
    assert pieces == naive_extraction(values)


def test_leq_ramp_longer_than_the_domain_keeps_its_slope() -> None:
    # basewidth 100 m/s is 500 grid steps: the ramp leaves the domain at a gentle slope.
    f = built(zaic_leq(HELM, "speed", 1, 100))
    assert f.coef[-1, 0] == pytest.approx(-100 / 500)


def test_zaic_vector_joins_snapped_points_and_extends_the_ends() -> None:
    f = built(zaic_vector(HELM, "speed", [1.0, 2.0, 2.05, 3.0], [20, 100, 60, 40]))
    # 1.0 -> 5, 2.0 and 2.05 -> 10 (averaged to 80), 3.0 -> 15; ends extended flat.
    assert_pieces(f, [(0, 5, 0, 20), (6, 10, 12, -40), (11, 15, -8, 160), (16, 20, 0, 40)])
    assert (coverage(f) == 1).all()
    # Exact halves snap down, as IvPDomain::getDiscreteVal does.
    assert nearest_index(SPEED, 0.3) == 1 and nearest_index(SPEED, 0.31) == 2
    assert isinstance(zaic_vector(HELM, "speed", [1.0], []), BuildError)


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_zaic_vector_passes_through_its_points(data: st.DataObject) -> None:
    var = data.draw(domains())
    xs = data.draw(st.lists(st.floats(var.low, var.high), min_size=1, max_size=12, unique=True))
    us = data.draw(st.lists(st.floats(-100, 100), min_size=len(xs), max_size=len(xs)))
    f = built(zaic_vector(IvPDomain((var,)), "x", xs, us))
    assert (coverage(f) == 1).all()
    values = piece_values(f)
    by_index: dict[int, list[float]] = {}
    for x, u in zip(xs, us, strict=True):
        by_index.setdefault(nearest_index(var, x), []).append(u)
    for index, group in by_index.items():
        assert values[index] == pytest.approx(sum(group) / len(group), abs=1e-6)
    assert values.min() >= min(us) - 1e-6 and values.max() <= max(us) + 1e-6


@pytest.mark.parametrize(
    "build",
    [
        lambda q: zaic_peak(HELM, "course", [PeakComponent(90, 10, 170, 25)], wrap=True, quirks=q),
        lambda q: zaic_spd(HELM, "speed", 2.0, 0.1, 2.4, 70, 20, quirks=q),
        lambda q: zaic_leq(HELM, "speed", 1, 1, 10, quirks=q),
        lambda q: zaic_hdg(HELM, "course", 90, 30, 60, 50, 40, 0, 0, 100, quirks=q),
        lambda q: zaic_peak(HELM, "speed", [PeakComponent(1.3)], quirks=q),
    ],
)
def test_fixed_mode_changes_nothing_where_no_quirk_fires(build: object) -> None:
    upstream, fixed = built(build(Quirks.UPSTREAM)), built(build(Quirks.FIXED))  # type: ignore[operator]
    assert upstream.extra["notes"] == [] and fixed.extra["notes"] == []
    np.testing.assert_array_equal(upstream.lo, fixed.lo)
    np.testing.assert_array_equal(upstream.hi, fixed.hi)
    np.testing.assert_array_equal(upstream.coef, fixed.coef)
