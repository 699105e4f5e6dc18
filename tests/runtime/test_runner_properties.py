"""Property tests of the runner's formats and measures against simple oracles."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.runtime.alog import AlogHeader, format_row, parse_alog, render_alog
from ivpc.runtime.runner import CommunityRecord, Poke, closest_approaches, parse_poke, typed_value

names = st.text(alphabet=st.characters(min_codepoint=33, max_codepoint=126), min_size=1, max_size=30)
strings = st.text(alphabet=st.characters(blacklist_categories=("Cs", "Cc", "Zl", "Zp")), max_size=60).map(str.strip)
doubles = st.floats(allow_nan=False, allow_infinity=False, width=64)
times = st.integers(min_value=0, max_value=10**7).map(lambda ms: ms / 1000)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(times, names, names, st.one_of(strings, doubles)), max_size=20))
def test_alog_rows_read_back_as_written(rows: list[tuple[float, str, str, str | float]]) -> None:
    text = render_alog(AlogHeader(1.5e9, "m.moos", ("alpha",)), (format_row(*row) for row in rows))
    logstart, parsed = parse_alog(text)
    assert logstart == 1.5e9
    assert len(parsed) == len(rows)
    for (time, var, source, value), row in zip(rows, parsed, strict=True):
        assert row.time == time and row.var == var and row.source == source
        if isinstance(value, float):
            assert float(row.value) == value  # doubles in full precision
        else:
            assert row.value == value


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 10**6).map(lambda t: t / 100), st.from_regex(r"[A-Z][A-Z0-9_]{0,15}", fullmatch=True),
       st.one_of(st.from_regex(r"[a-z][a-z0-9=,_#]{0,20}", fullmatch=True), doubles.map(repr)))
def test_pokes_parse_to_their_parts(time: float, var: str, value: str) -> None:
    parsed = parse_poke(f"{time}:{var}={value}")
    assert parsed == Poke(time, var, typed_value(value))
    assert isinstance(parse_poke(f"{time}:henry/{var}={value}"), Poke)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-500, 500), st.floats(-500, 500), st.floats(-500, 500), st.floats(-500, 500)),
                min_size=1, max_size=40))
def test_closest_approach_is_the_minimum_over_common_steps(points: list[tuple[float, float, float, float]]) -> None:
    a = CommunityRecord("a")
    b = CommunityRecord("b")
    nan = math.nan
    for step, (ax, ay, bx, by) in enumerate(points):
        t = step * 0.1
        a.trajectory.append((t, ax, ay, nan, nan, nan, nan, nan, nan, ""))
        b.trajectory.append((t, bx, by, nan, nan, nan, nan, nan, nan, ""))
    ((first, second, distance, when),) = closest_approaches([a, b])
    brute = min(math.hypot(ax - bx, ay - by) for ax, ay, bx, by in points)
    assert (first, second) == ("a", "b")
    assert distance == brute
    index = round(when / 0.1)
    ax, ay, bx, by = points[index]
    assert math.hypot(ax - bx, ay - by) == brute
