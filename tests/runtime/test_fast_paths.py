"""The runtime's fast paths give the same output as the straightforward code they replace.

Each speed-up (vectorised BHV_IPF formatting, cached ZAIC functions, ...) is held equal to a
reference written the plain way, on random inputs: a difference would change run.alog bytes.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.coupler import couple
from ivpc.runtime.ipf import (
    decode_ipf,
    encode_ipf,
    format_coefficient,
    format_coefficients,
    format_compact,
    format_domain,
)
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.zaic import PeakComponent, peak_component_values, zaic_peak

FloatArray = npt.NDArray[np.float64]

COEFFICIENTS = st.one_of(
    st.floats(min_value=-1e300, max_value=1e300),  # beyond, the scalar format itself overflows
    st.floats(min_value=-1e-3, max_value=1e-3),
    st.integers(min_value=-10**6, max_value=10**6).map(float),
    st.integers(min_value=-10**9, max_value=10**9).map(lambda k: k / 10000),
    st.integers(min_value=-10**9, max_value=10**9).map(lambda k: k / 10000 + 0.00005),
)


def reference_encode(function: IvPFunction, context: str) -> str:
    """The encoder written piece by piece, number by number (the §2 layout)."""
    dim = function.domain.size
    grid = function.grid if function.grid is not None else tuple(v.points - 1 for v in function.domain.vars)
    fields = ["H", str(len(context.encode("utf-8"))), context, str(dim), str(function.pieces), str(function.degree),
              format_compact(function.pwt), "D", format_domain(function.domain, field_sep=";"), "G",
              *(str(g) for g in grid), "F"]
    for p in range(function.pieces):
        for d in range(dim):
            fields += [str(int(function.lo[p, d])), str(int(function.hi[p, d]))]
        row = function.coef[p] if function.degree == 1 else function.coef[p, -1:]
        fields += [format_coefficient(float(c)) for c in row]
    return ",".join(fields)


@settings(max_examples=300, deadline=None)
@given(st.lists(COEFFICIENTS, max_size=40))
def test_vectorised_coefficients_read_like_the_scalar_format(values: list[float]) -> None:
    assert format_coefficients(np.asarray(values, dtype=np.float64)) == [format_coefficient(v) for v in values]


@settings(max_examples=150, deadline=None)
@given(
    dims=st.integers(min_value=1, max_value=3),
    pieces=st.integers(min_value=0, max_value=12),
    degree=st.sampled_from([0, 1]),
    seed=st.integers(min_value=0, max_value=2**31),
    pwt=st.floats(min_value=0, max_value=1000),
)
def test_encoded_string_matches_the_piece_by_piece_encoder(dims: int, pieces: int, degree: int, seed: int,
                                                           pwt: float) -> None:
    rng = np.random.default_rng(seed)
    domain = IvPDomain(tuple(DomainVar(f"v{d}", 0, 10 * (d + 1), 11 + d) for d in range(dims)))
    lo = rng.integers(0, 9, size=(pieces, dims)).astype(np.int32)
    hi = (lo + rng.integers(0, 3, size=(pieces, dims))).astype(np.int32)
    coef = rng.normal(scale=50, size=(pieces, dims + 1))
    coef[rng.random(size=coef.shape) < 0.2] = 0.0
    function = IvPFunction(domain, lo, hi, coef, degree=degree, pwt=pwt, context="bhv")
    encoded = encode_ipf(function, context="7:bhv")
    assert encoded == reference_encode(function, "7:bhv")
    decoded = decode_ipf(encoded)
    assert decoded.function is not None and decoded.function.pieces == pieces


# --------------------------------------------------------------------------------------- ZAIC


def reference_peak_values(var: DomainVar, c: PeakComponent, *, wrap: bool, summit_insist: bool) -> FloatArray:
    """One ZAIC_PEAK component's utilities, written formula by formula (shared/notes §3.2)."""
    x = np.arange(var.points, dtype=np.float64) * var.delta + var.low
    d = np.abs(x - c.summit)
    if wrap:
        around = np.where(c.summit > x, ((x - var.low) + (var.high - c.summit)) + var.delta,
                          ((var.high - x) + (c.summit - var.low)) + var.delta)
        d = np.minimum(d, around)
    pw, bw, mx, mn = c.peakwidth, c.basewidth, c.maxutil, c.minutil
    summitdelta = 0.0 if pw <= 0 else c.summitdelta
    u = np.full(var.points, mn, dtype=np.float64)
    if bw > 0:
        d_base = np.clip(d, pw, pw + bw)
        u = np.where(d <= pw + bw, (mx - summitdelta) - ((mx - summitdelta - mn) / bw) * (d_base - pw), u)
    if pw > 0 and summitdelta != 0:
        u = np.where(d <= pw, mx - (summitdelta / pw) * np.minimum(d, pw), u)
    else:
        u = np.where(d <= pw, mx, u)
    u = np.minimum(u, mx)
    if summit_insist and bool(np.all(u == mn)):
        if c.summit < var.low:
            u[0] = mx
        elif c.summit > var.high:
            u[-1] = mx
        else:
            u[int(np.argmin(np.abs(x - c.summit)))] = mx
    return u


GRIDS = st.sampled_from([DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21),
                         DomainVar("x", -10, 10, 41), DomainVar("one", 3, 3, 1)])
WIDTH = st.one_of(st.just(0.0), st.integers(0, 30).map(float), st.floats(0, 400))


@settings(max_examples=400, deadline=None)
@given(var=GRIDS, summit=st.floats(-500, 500), peakwidth=WIDTH, basewidth=WIDTH, delta=st.floats(0, 1),
       minutil=st.floats(-50, 50), span=st.floats(0.001, 200), wrap=st.booleans(), insist=st.booleans())
def test_peak_values_are_bit_identical_to_the_formula(var: DomainVar, summit: float, peakwidth: float,
                                                      basewidth: float, delta: float, minutil: float, span: float,
                                                      wrap: bool, insist: bool) -> None:
    component = PeakComponent(summit, peakwidth, basewidth, delta * span, minutil, minutil + span)
    with np.errstate(all="ignore"):  # unvalidated widths may overflow: both sides alike (zaic_peak rejects them)
        fast = peak_component_values(var, component, wrap=wrap, summit_insist=insist)
        reference = reference_peak_values(var, component, wrap=wrap, summit_insist=insist)
    assert fast.tobytes() == reference.tobytes()


COURSE_SPEED = IvPDomain((DomainVar("speed", 0, 4, 21), DomainVar("course", 0, 359, 360)))


def test_a_repeated_zaic_build_is_an_equal_but_separate_function() -> None:
    args = (COURSE_SPEED, "speed", [PeakComponent(2.0, 1.0, 1.6, 20.0)])
    first = zaic_peak(*args, context="a")
    second = zaic_peak(*args, context="b")
    assert isinstance(first, IvPFunction) and isinstance(second, IvPFunction)
    assert first is not second and (first.context, second.context) == ("a", "b")
    assert np.array_equal(first.coef, second.coef) and np.array_equal(first.lo, second.lo)
    first.pwt = 7.0
    notes = first.extra["notes"]
    assert isinstance(notes, list)
    notes.append("mine")
    assert second.pwt == 1.0 and second.extra["notes"] == []
    # The shared arrays cannot be changed behind another behavior's back.
    with pytest.raises(ValueError):
        first.coef[0, 0] = 1.0


def test_a_clipped_parameter_note_comes_with_every_cached_copy() -> None:
    args = (COURSE_SPEED, "speed", [PeakComponent(2.0, -1.0, 1.6, 20.0)])
    built = [zaic_peak(*args) for _ in range(2)]
    assert all(isinstance(f, IvPFunction) and f.extra["notes"] == ["component 0: negative peakwidth -1 clipped to 0"]
               for f in built)


def writable(f: IvPFunction) -> IvPFunction:
    return IvPFunction(f.domain, f.lo.copy(), f.hi.copy(), f.coef.copy(), f.degree, f.pwt, f.context, f.grid,
                       dict(f.extra))


@settings(max_examples=60, deadline=None)
@given(heading=st.floats(0, 360), speed=st.floats(0, 5), weight=st.floats(1, 99), repeats=st.integers(1, 3))
def test_coupling_cached_functions_gives_the_same_function_as_fresh_ones(heading: float, speed: float,
                                                                        weight: float, repeats: int) -> None:
    for _ in range(repeats):
        course = zaic_peak(COURSE_SPEED, "course", [PeakComponent(heading, 0, 180, 50)], wrap=True)
        cruise = zaic_peak(COURSE_SPEED, "speed", [PeakComponent(speed, speed / 2, 1.6, 20)])
        assert isinstance(course, IvPFunction) and isinstance(cruise, IvPFunction)
        fast = couple(course, cruise, weight, 100 - weight)
        plain = couple(writable(course), writable(cruise), weight, 100 - weight)
        assert isinstance(fast, IvPFunction) and isinstance(plain, IvPFunction)
        assert fast.coef.tobytes() == plain.coef.tobytes()
        assert fast.lo.tobytes() == plain.lo.tobytes() and fast.hi.tobytes() == plain.hi.tobytes()
        assert fast.extra == plain.extra


@settings(max_examples=200, deadline=None)
@given(st.lists(COEFFICIENTS, min_size=1, max_size=8), st.integers(min_value=64, max_value=400),
       st.integers(min_value=0, max_value=2**31))
def test_repeated_coefficients_read_like_the_scalar_format(distinct: list[float], size: int, seed: int) -> None:
    """Few distinct values (an obstacle function's coefficients): each is formatted once."""
    values = np.random.default_rng(seed).choice(np.asarray(distinct, dtype=np.float64), size=size)
    assert format_coefficients(values) == [format_coefficient(float(v)) for v in values]
