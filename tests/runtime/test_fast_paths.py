"""The runtime's fast paths give the same output as the straightforward code they replace.

Each speed-up (vectorised BHV_IPF formatting, cached ZAIC functions, ...) is held equal to a
reference written the plain way, on random inputs: a difference would change run.alog bytes.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.ipf import (
    decode_ipf,
    encode_ipf,
    format_coefficient,
    format_coefficients,
    format_compact,
    format_domain,
)
from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction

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
