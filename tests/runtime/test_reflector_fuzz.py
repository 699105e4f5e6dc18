"""The Reflector's string form and spec never raise, whatever a build_info string says."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.ivpfunction import DomainVar, IvPDomain, IvPFunction
from ivpc.runtime.reflector import ReflectorSpec, parse_reflector_spec, reflect
from ivpc.runtime.zaic import BuildError

HELM = IvPDomain((DomainVar("course", 0, 359, 36), DomainVar("speed", 0, 4, 21)))
params = st.sampled_from(
    ["uniform_amount", "uniform_piece", "uniform_grid", "refine_region", "refine_piece", "plateau_region",
     "basin_region", "smart_amount", "smart_percent", "smart_thresh", "strict_range", "auto_peak", "queue_levels",
     "bogus"]
)
numbers = st.sampled_from(["0", "1", "3", "-2", "1e400", "nan", "inf", "2.5", "x", "", "99999999999999999999"])
values = st.one_of(
    numbers,
    st.sampled_from(["true", "false", "maybe"]),
    st.builds(lambda kind, var, a, b: f"{kind} @ {var}:{a}" + (f":{b}" if b else ""),
              st.sampled_from(["discrete", "native", "weird"]), st.sampled_from(["course", "speed", "depth"]),
              numbers, st.none() | numbers),
)
texts = st.lists(st.tuples(params, values), max_size=6).map(lambda kv: " # ".join(f"{k} = {v}" for k, v in kv))


def fn(x: np.ndarray) -> np.ndarray:
    return np.asarray(np.cos(np.radians(x[:, 0])) * x[:, 1], dtype=np.float64)


@settings(max_examples=300, deadline=None)
@given(text=texts | st.text(max_size=80))
def test_any_build_info_gives_a_spec_or_an_error_and_the_spec_builds(text: str) -> None:
    spec = parse_reflector_spec(HELM, text)
    assert isinstance(spec, ReflectorSpec | BuildError)
    if isinstance(spec, ReflectorSpec):
        result = reflect(HELM, fn, spec)
        assert isinstance(result, IvPFunction | BuildError)
