"""The condition and mode-set evaluator behaves as today's helm (upstream-parsing.md §4.2-4.3, §5.2)."""

from __future__ import annotations

import pytest

from ivpc.grammar.logic import parse_behavior_condition, parse_condition
from ivpc.ir.condition import Condition
from ivpc.ir.evaluate import Value, all_hold, component_match, evaluate, evaluate_modes, iterate_modes
from ivpc.ir.modes import ModeEntry


def cond(text: str) -> Condition:
    condition, diagnostics = parse_condition(text)
    assert condition.root is not None, diagnostics
    return condition


def ev(text: str, **values: Value) -> bool:
    root = cond(text).root
    assert root is not None
    return evaluate(root, values)


def entry(head: str, lines: list[str], else_value: str | None = None) -> ModeEntry:
    """A set block, with the prefix detected as the helm does it (upstream-parsing.md §5.1)."""
    var, value = (part.strip() for part in head.split("=", 1))
    conditions: list[Condition] = []
    prefix: str | None = None
    modevar: list[int] = []
    for index, line in enumerate(lines):
        condition, diagnostics = parse_condition(line, allow_root_double_equals=False)
        assert condition.root is not None, diagnostics
        conditions.append(condition)
        left, _, right = line.partition("=")
        if prefix is None and left.strip() == var:
            prefix = right.strip()
            modevar.append(index)
    return ModeEntry(
        var=var,
        value=value,
        conditions=tuple(conditions),
        modevar_conditions=tuple(modevar),
        else_value=else_value,
        prefix=prefix,
    )


# ---- relations ----


def test_unset_is_false_for_every_operator_including_not_equal() -> None:
    for op in ["=", "==", "!=", "<", "<=", ">", ">="]:
        assert not ev(f"DEPLOY {op} true")
        assert not ev(f"X {op} $(Y)", X="a")
    assert ev("!(DEPLOY = true)")
    assert not ev("DEPLOY != true")


def test_strings_are_case_sensitive_and_unquoted() -> None:
    assert ev("DEPLOY = true", DEPLOY="true")
    assert not ev("DEPLOY = true", DEPLOY="TRUE")
    assert ev("DEPLOY != true", DEPLOY="TRUE")
    assert ev('NAME = "hello world"', NAME="hello world")
    assert ev("NAME = hello", NAME='"hello"')
    assert ev("NAME < b", NAME="a") and not ev("NAME < B", NAME="a")


def test_type_mismatch_is_false_unless_the_string_is_a_number() -> None:
    assert not ev("W != 0", W="alpha")
    assert not ev("W = alpha", W=3.0)
    assert not ev("REQUESTED != $(RUN)", REQUESTED="run", RUN=7.0)
    assert ev('X = "888"', X=888.0)
    assert ev("X = 888", X="888")
    assert ev("X < 10", X=" 9.5")
    assert ev("X = 0", X="--5")  # isNumber accepts it; atof reads 0
    assert not ev("X = 1e3", X=1000.0)  # 1e3 is a string literal; "1e3" is not a number


def test_numbers() -> None:
    assert ev("NAV_SPEED > 1.5", NAV_SPEED=2.0)
    assert not ev("NAV_SPEED > 1.5", NAV_SPEED=1.5)
    assert ev("NAV_SPEED == 1.5", NAV_SPEED=1.5)
    assert ev("X = $(Y)", X=2.0, Y=2.0) and not ev("X = $(Y)", X=2.0, Y=3.0)


def test_nested_relations_are_always_false() -> None:
    assert not ev("A = 1 || B = 2", A="1 || B", B="2")
    assert not ev("A = B = C", A="B", B="C")
    condition, _ = parse_behavior_condition("A = 1, B = 2")
    assert not all_hold([condition], {"A": "1", "B": "2"})


@pytest.mark.parametrize(
    ("left", "right", "expected"),
    [
        ("ACTIVE:LOITERING", "LOITERING", True),
        ("ACTIVE", "ACTIVE:LOITERING", True),
        ("ACTIVE:LOITERING", "LOITER", False),
        ("ACTIVE:LOITERING", "ACTIVE:LOITERING", True),
        ("ACTIVE:RETURNING", "ACTIVE", True),
        ("Alpha:Echo:Sierra", "Sierra", True),
        ("Alpha:Echo:Sierra", "Echo:Sierra", True),
        ("Alpha:Echo:Sierra", "Alpha:Sierra", False),
        # The helm's index bug: every three-part match fails, even exact equality.
        ("A:B:C", "A:B:C", False),
        ("A:A:B", "A:B", False),
        ("A:B:C:C", "A:B:C", True),  # third part compared with long[3]
        # parts are trimmed, but the substring pre-check uses the whole strings
        ("ACTIVE:SURVEYING", "SURVEYING ", False),
    ],
)
def test_component_match(left: str, right: str, expected: bool) -> None:
    assert component_match(left, right) is expected


def test_double_equals_in_a_condition() -> None:
    assert ev("MODE == SURVEYING", MODE="ACTIVE:SURVEYING")
    assert not ev("MODE = SURVEYING", MODE="ACTIVE:SURVEYING")
    assert not ev("MODE == Alpha:Echo:Sierra", MODE="Alpha:Echo:Sierra")


# ---- the manual's Alpha table (seed §6.4.2, Table 5): modes implicit in behavior conditions ----

SURVEY = [cond("RETURN = false"), cond("DEPLOY = true")]
RETURN = [cond("RETURN = true"), cond("DEPLOY = true")]


@pytest.mark.parametrize(
    ("deploy", "ret", "mode"),
    [("true", "true", "Returning"), ("true", "false", "Surveying"), ("false", "true", "Idle"), ("false", "false", "Idle")],
)
def test_alpha_table(deploy: str, ret: str, mode: str) -> None:
    values = {"DEPLOY": deploy, "RETURN": ret}
    running = {"Surveying": all_hold(SURVEY, values), "Returning": all_hold(RETURN, values)}
    active = [name for name, runs in running.items() if runs]
    assert active == ([] if mode == "Idle" else [mode])


def test_alpha_warning_case_false_with_capital_f_leaves_vehicle_idle() -> None:
    values = {"DEPLOY": "true", "RETURN": "False"}
    assert not all_hold(SURVEY, values) and not all_hold(RETURN, values)


# ---- mode sets ----

BRAVO = [
    entry("MODE = ACTIVE", ["DEPLOY = true"], "INACTIVE"),
    entry("MODE = SURVEYING", ["MODE = ACTIVE", "RETURN != true"], "RETURNING"),
]


@pytest.mark.parametrize(
    ("values", "mode"),
    [
        ({}, "INACTIVE"),
        ({"DEPLOY": "false"}, "INACTIVE"),
        # RETURN never posted: `RETURN != true` is false, so the else value applies (bravo.bhv
        # initialises RETURN = false to avoid exactly this).
        ({"DEPLOY": "true"}, "ACTIVE:RETURNING"),
        ({"DEPLOY": "true", "RETURN": "false"}, "ACTIVE:SURVEYING"),
        ({"DEPLOY": "true", "RETURN": "true"}, "ACTIVE:RETURNING"),
        ({"DEPLOY": "false", "RETURN": "true"}, "INACTIVE"),
    ],
)
def test_bravo(values: dict[str, Value], mode: str) -> None:
    assert evaluate_modes(BRAVO, values) == {"MODE": mode}
    # The previous mode value does not matter here: the root always assigns.
    assert evaluate_modes(BRAVO, {**values, "MODE": "ACTIVE:RETURNING"}) == {"MODE": mode}


def test_first_matching_sibling_wins_and_values_propagate() -> None:
    berta = [
        entry("MODE = ACTIVE", ["DEPLOY = true"], "INACTIVE"),
        entry("MODE = STATION-KEEPING", ["MODE = ACTIVE", "STATION_KEEP = true"]),
        entry("MODE = RETURNING", ["MODE = ACTIVE", "RETURN = true"]),
        entry("MODE = LOITERING", ["MODE = ACTIVE", "LOITER = true"]),
    ]
    values: dict[str, Value] = {"DEPLOY": "true", "RETURN": "true", "LOITER": "true"}
    assert evaluate_modes(berta, values) == {"MODE": "ACTIVE:RETURNING"}
    assert evaluate_modes(berta, {"DEPLOY": "true"}) == {"MODE": "ACTIVE"}


def test_stale_value_when_no_entry_assigns() -> None:
    entries = [entry("MODE = ACTIVE", ["DEPLOY = true"])]
    assert evaluate_modes(entries, {}) == {}
    assert evaluate_modes(entries, {"MODE": "ACTIVE"}) == {"MODE": "ACTIVE"}
    assert evaluate_modes(entries, {"MODE": "SOMETHING"}) == {"MODE": "SOMETHING"}


def test_previous_value_is_visible_to_conditions() -> None:
    # A self-referencing entry latches: it holds only if the previous iteration already was ON.
    entries = [entry("MODE = ON", ["(MODE = ON) or (GO = true)"], "OFF")]
    state: dict[str, Value] = {"GO": "true"}
    state = iterate_modes(entries, state)
    assert state["MODE"] == "ON"
    state["GO"] = "false"
    assert iterate_modes(entries, state)["MODE"] == "ON"
    assert evaluate_modes(entries, {"GO": "false"}) == {"MODE": "OFF"}


def test_else_value_gated_by_modevar_condition() -> None:
    entries = [
        entry("MODE = ACTIVE", ["DEPLOY = true"]),
        entry("MODE = SURVEYING", ["MODE = ACTIVE", "RETURN != true"], "RETURNING"),
    ]
    # Root does not assign and MODE is unset: the child's modevar condition fails, no else value.
    assert evaluate_modes(entries, {}) == {}
    assert evaluate_modes(entries, {"DEPLOY": "true", "RETURN": "true"}) == {"MODE": "ACTIVE:RETURNING"}


FIGURE14 = [
    entry("MODE = Alpha", ["MISSION = SURVEYING"]),
    entry("MODE = Bravo", ["MISSION = LOITERING"], "Charlie"),
    entry("MODE = Delta", ["MODE = Alpha", "SITE = Archipelagos"], "Echo"),
    entry("MODE = Foxtrot", ["MODE = Charlie", "VIDEO = Streaming"], "Golf"),
    entry("Mode = Sierra", ["MODE = Alpha:Echo", "WATER_DEPTH = Shallow"]),
    entry("Mode = Tango", ["MODE = Alpha:Echo", "WATER_DEPTH = Deep"]),
]


@pytest.mark.parametrize(
    ("mission", "site", "video", "depth", "mode"),
    [
        ("SURVEYING", "Archipelagos", "Off", "Medium", "Charlie:Golf"),
        ("SURVEYING", "Reef", "Off", "Medium", "Charlie:Golf"),
        ("SURVEYING", "Reef", "Off", "Shallow", "Charlie:Golf"),
        ("SURVEYING", "Reef", "Streaming", "Deep", "Charlie:Foxtrot"),
        ("LOITERING", "Reef", "Streaming", "Deep", "Bravo"),
        ("TRANSITING", "Reef", "Streaming", "Deep", "Charlie:Foxtrot"),
        ("TRANSITING", "Reef", "Off", "Deep", "Charlie:Golf"),
    ],
)
def test_figure14_under_todays_helm(mission: str, site: str, video: str, depth: str, mode: str) -> None:
    values = {"MISSION": mission, "SITE": site, "VIDEO": video, "WATER_DEPTH": depth}
    assert evaluate_modes(FIGURE14, values) == {"MODE": mode}
