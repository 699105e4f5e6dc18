"""The typed value parsers of ivpc.ir.values, against plain-Python oracles."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from ivpc.ir import values
from ivpc.ir.values import Flag, Invalid, NumberRange, Parsed
from ivpc.schemas.kinds import HelmBool, parse_helm_flag

_VAR = st.text(alphabet=st.sampled_from(list("ABCDEFGHIJKLMNOPQRSTUVWXYZ_0123456789$[]")), min_size=1, max_size=12)


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_numbers_read_back_exactly(x: float) -> None:
    assert values.parse_number(repr(x)) == Parsed(x)


@given(st.integers(-10**9, 10**9))
def test_integers_read_back_and_fractions_are_rejected(n: int) -> None:
    assert values.parse_integer(str(n)) == Parsed(n)
    result = values.parse_integer(f"{n}.5")
    assert isinstance(result, Invalid) and result.reason == "integer"


def test_non_numbers_are_rejected_not_read_as_zero() -> None:
    for text in ("", "fast", "1,5", "nan", "inf", "1e", "--1", "0x10"):
        result = values.parse_number(text)
        assert isinstance(result, Invalid), text
    assert values.parse_number('"2.5"') == Parsed(2.5)


@given(st.floats(-100, 100), st.floats(-100, 100), st.floats(-200, 200), st.booleans(), st.booleans())
def test_range_membership_matches_comparisons(a: float, b: float, x: float, low_in: bool, high_in: bool) -> None:
    low, high = min(a, b), max(a, b)
    allowed = NumberRange(low, high, low_inclusive=low_in, high_inclusive=high_in)
    expected = (low < x or (low_in and x == low)) and (x < high or (high_in and x == high))
    assert allowed.contains(x) == expected
    assert (values.check_range(x, allowed, repr(x)) is None) == expected


def test_boolean_tokens_of_the_helm() -> None:
    for token in ("true", "TRUE", "on", "Yes"):
        assert values.parse_bool(token) == Parsed(True)
    for token in ("false", "Off", "NO"):
        assert values.parse_bool(token) == Parsed(False)
    typo = values.parse_bool("ture")
    assert isinstance(typo, Invalid) and typo.hint == "did you mean `true`?"
    strict = HelmBool("true-only").parse("yes")  # perpetual: anything but `true` is false, with a warning
    assert isinstance(strict, Invalid) and strict.warning_only and strict.value is False


@given(_VAR, st.text(min_size=1, max_size=20).filter(lambda v: v.strip() and '"' not in v and "[if]" not in v))
def test_flags_split_at_the_first_equals(var: str, value: str) -> None:
    parsed = parse_helm_flag(f"{var} = {value}")
    assert parsed == Parsed(Flag(var, value.strip()))


@given(st.floats(0, 1000), st.floats(0, 1000))
def test_ordered_pairs(a: float, b: float) -> None:
    result = values.parse_number_pair(f"{a!r},{b!r}", ordered=True)
    if a <= b:
        assert result == Parsed((a, b))
    else:
        assert isinstance(result, Invalid) and result.reason == "order"


def test_durations() -> None:
    assert values.parse_duration("no-time-limit") == Parsed(None)
    assert values.parse_duration("-1") == Parsed(None)
    assert values.parse_duration("60") == Parsed(60.0)
    negative = values.parse_duration("-5")
    assert isinstance(negative, Invalid) and negative.reason == "range"


def test_nostarve_and_depth_levels() -> None:
    ns = values.parse_nostarve("NAV_X, NAV_Y, 5.0")
    assert isinstance(ns, Parsed) and ns.value.variables == ("NAV_X", "NAV_Y") and ns.value.seconds == 5.0
    levels = values.parse_depth_levels("15,30:30,30:45,60:15")
    assert isinstance(levels, Parsed)
    assert [(lv.depth, lv.hold_seconds) for lv in levels.value] == [(15, 30), (30, 30), (45, 60), (15, 0)]


def test_enum_suggestions_respect_case_sensitivity() -> None:
    assert values.parse_enum("REVERSE", ("normal", "reverse")) == Parsed("reverse")
    exact = values.parse_enum("Spawn", ("clone", "spawn"), case_sensitive=True)
    assert isinstance(exact, Invalid) and exact.hint == "did you mean `spawn`?"


@given(st.text(max_size=30))
def test_value_parsers_never_raise(text: str) -> None:
    for parse in (values.parse_number, values.parse_integer, values.parse_bool, parse_helm_flag,
                  values.parse_duration, values.parse_nostarve, values.parse_post_mapping,
                  values.parse_depth_levels, values.parse_behavior_name, values.parse_var_name):
        result = parse(text)
        assert isinstance(result, Parsed | Invalid)
        if isinstance(result, Parsed) and isinstance(result.value, float):
            assert math.isfinite(result.value)
