"""No input a user can write makes a behavior raise: random parameter values (as in an `updates`
post) are accepted or rejected with a message, and the behavior keeps running on random
navigation and contact data."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ivpc.runtime.behaviors import BEHAVIORS

KINDS = sorted(BEHAVIORS)
VALUE_PARTS = st.sampled_from(["0", "-1", "1e9", "nan", "inf", "true", "forever", "best", "x=1,y=2", "1,2", "3:4",
                               "format=radial, x=0, y=0, radius=10, pts=3", "", " ", "=", "#", "pts={1,2:3,4}",
                               "present_position", "0,0:10,0:10,10:0,10", "lawnmower", "label,foo", "\"q\"",
                               "15,30", "a=b", "henry", "clearall", "99999999999999999999"])
VALUES = st.lists(VALUE_PARTS, min_size=1, max_size=3).map(lambda parts: "".join(parts))
FINITE = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(KINDS), data=st.data())
def test_random_parameters_and_navigation_never_raise(make, kind, data) -> None:
    bhv, helm = make(BEHAVIORS[kind])
    names = sorted(getattr(bhv, "params", {}))
    for _ in range(data.draw(st.integers(0, 8))):
        name = data.draw(st.sampled_from(names)) if names else "nothing"
        result = bhv.set_param(name, data.draw(VALUES))
        assert result is None or isinstance(result, str)
    bhv.check_params()
    for _ in range(data.draw(st.integers(1, 6))):
        helm.nav(data.draw(FINITE), data.draw(FINITE), heading=data.draw(st.floats(-720, 720)),
                 speed=data.draw(st.floats(0, 10)), depth=data.draw(st.floats(0, 600)))
        if data.draw(st.booleans()):
            helm.contact(data.draw(st.sampled_from(["henry", "zulu", "to-be-set"])), data.draw(FINITE),
                         data.draw(FINITE), heading=data.draw(st.floats(0, 360)), speed=data.draw(st.floats(0, 10)))
        step = helm.step(bhv, runnable=data.draw(st.booleans()), dt=data.draw(st.sampled_from([0.0, 0.25, 7.0])))
        if step.function is not None:
            assert step.function.pieces > 0
            assert math.isfinite(step.function.pwt)
