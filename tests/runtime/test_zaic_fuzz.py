"""Builders never raise on any numbers a user can type: they return a function or a BuildError."""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.zaic import (
    BuildError,
    PeakComponent,
    Quirks,
    zaic_hdg,
    zaic_heq,
    zaic_leq,
    zaic_peak,
    zaic_spd,
    zaic_vector,
)

HELM = IvPDomain((DomainVar("course", 0, 359, 360), DomainVar("speed", 0, 4, 21)))
anything = st.floats(allow_nan=True, allow_infinity=True) | st.floats(-1e6, 1e6) | st.integers(-400, 400).map(float)


def check(result: object) -> None:
    assert isinstance(result, IvPFunction | BuildError)
    if isinstance(result, IvPFunction):
        assert np.all(np.isfinite(result.coef)), result.coef
        assert (result.lo <= result.hi).all()


@settings(max_examples=300, deadline=None)
@given(args=st.lists(anything, min_size=8, max_size=8), quirks=st.sampled_from(list(Quirks)),
       wrap=st.booleans(), var=st.sampled_from(["course", "speed"]))
def test_no_exception_and_no_warning_for_any_parameters(
    args: list[float], quirks: Quirks, wrap: bool, var: str
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy overflow/invalid warnings would reach the user's terminal
        check(zaic_peak(HELM, var, [PeakComponent(*args[:6])], wrap=wrap, quirks=quirks))
        check(zaic_heq(HELM, "speed", *args[:5], quirks=quirks))
        check(zaic_leq(HELM, "speed", *args[:5], quirks=quirks))
        check(zaic_spd(HELM, "speed", *args, quirks=quirks))
        check(zaic_hdg(HELM, "course", *args, quirks=quirks))
        check(zaic_vector(HELM, var, args[:4], args[4:]))
