"""The .bhv reader: pHelmIvP's populator rules, the IR they produce and the diagnostics for what
the helm would reject (or silently drop)."""

from __future__ import annotations

import logging
import textwrap
from pathlib import Path

import pytest
from lark import Lark

from ivpc.diagnostics import CODES
from ivpc.grammar import bhv_parser
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.ir.models import BehaviorFile
from ivpc.ir.values import helm_is_number as is_number
from ivpc.ir.values import split_quoted_at


def lalr_conflicts(grammar: str, caplog: pytest.LogCaptureFixture) -> list[str]:
    """Build an LALR parser and return the conflicts Lark resolved silently (as shifts)."""
    with caplog.at_level(logging.DEBUG, logger="lark"):
        caplog.clear()
        Lark(grammar, parser="lalr", debug=True)
    return [r.getMessage() for r in caplog.records if "conflict" in r.getMessage().lower()]


def parse(text: str) -> tuple[BehaviorFile, list[tuple[str, int]]]:
    bhv, diags = parse_bhv(textwrap.dedent(text).lstrip("\n"), path="t.bhv")
    return bhv, sorted((d.code, d.span.line if d.span else 0) for d in diags if d.code.startswith("P0"))


BERTA = """
initialize   DEPLOY = false, RETURN = false
initialize_  LOITER = "true"
INITIALIZE   SPEED = 1.5

set MODE = ACTIVE {
  DEPLOY = true
} INACTIVE

set MODE = RETURNING {
  MODE = ACTIVE
  RETURN = true
}

Behavior = BHV_Waypoint
{
  name      = waypt_return
  pwt       = 100
  condition = MODE==RETURNING
  condition = (DEPLOY = true) and (X < 3)
  endflag   = STATION_KEEP = true
  end_flag  = DONE = 1
  runflag   = RUNNING = true
  perpetual = true
  updates   = RETURN_UPDATE
  templating = spawn
  speed = 1.3   // m/s
  points = 0,0 : 10,0
  points = 5,5
}

behavior = BHV_Loiter {
  name = loiter
}
"""


def test_berta_like_file() -> None:
    bhv, diags = parse(BERTA)
    assert diags == []
    assert [(i.var, i.value, i.numeric, i.deferred) for i in bhv.initializations] == [
        ("DEPLOY", "false", False, False),
        ("RETURN", "false", False, False),
        ("LOITER", "true", False, True),
        ("SPEED", "1.5", True, False),
    ]
    assert bhv.initializations[1].var_span.line == 1 and bhv.initializations[1].var_span.col == 30
    active, returning = bhv.modes
    assert (active.var, active.value, active.else_value, active.prefix) == ("MODE", "ACTIVE", "INACTIVE", None)
    assert active.else_span is not None and active.else_span.line == 7
    assert returning.full_value == "ACTIVE:RETURNING" and returning.modevar_conditions == (0,)
    assert [c.text for c in returning.conditions] == ["MODE = ACTIVE", "RETURN = true"]
    wpt, loiter = bhv.behaviors
    assert (wpt.type, wpt.name, loiter.type, loiter.name) == ("BHV_Waypoint", "waypt_return", "BHV_Loiter", "loiter")
    assert [c.text for c in wpt.conditions] == ["MODE==RETURNING", "(DEPLOY = true) and (X < 3)"]
    assert [f.var for f in wpt.flags_of("endflag")] == ["STATION_KEEP", "DONE"]
    assert wpt.flags_of("runflag")[0].var == "RUNNING"
    assert [(f.kind, f.var, f.value) for f in wpt.flags] == [
        ("endflag", "STATION_KEEP", "true"),
        ("endflag", "DONE", "1"),
        ("runflag", "RUNNING", "true"),
    ]
    assert wpt.perpetual and wpt.updates == "RETURN_UPDATE" and wpt.templating == "spawn" and wpt.pwt == "100"
    # raw parameters: every line in order, duplicates kept, values trimmed with inner blanks kept
    points = wpt.get("points")
    assert [p.value for p in points] == ["0,0 : 10,0", "5,5"]
    assert points[0].span.line == 27 and points[0].value_span.col == 12
    speed = wpt.get("speed")[0]
    assert speed.value == "1.3"  # the trailing comment is not part of the value
    assert len(wpt.params) == 13


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("speed = 2\n", [("P050", 1)]),
        ("#include plug.bhv\n", [("P051", 1)]),
        ("Behavior = BHV_A\n{\n{\n}\n", [("P052", 3)]),
        ("}\n", [("P053", 1)]),
        ("Behavior = BHV_A\n  name = a\n}\n", [("P054", 1)]),
        ("Behavior = BHV_A { // comment\n  name = a\n}\n", [("P055", 1)]),
        ("set MODE = A { // comment\n  X = 1\n}\n", [("P055", 1)]),
        ("Behavior = BHV_A\n{\n  name = a\n", [("P056", 1)]),
        ("Behavior = BHV_A\n{\n  name = a\nBehavior = BHV_B\n{\n  name = b\n}\n", [("P056", 1)]),
        ("set MODE = A {\n  X = 1\n", [("P057", 1)]),
        ("initialize DEPLOY\n", [("P058", 1)]),
        ("initialize A = 1, = 2, B C = 3, D =\n", [("P058", 1), ("P058", 1), ("P058", 1)]),
        ("set MODE ACTIVE {\n X = 1\n}\n", [("P059", 1)]),
        ("set MY MODE = A {\n X = 1\n}\n", [("P059", 1)]),
        ("set MODE = A {\n X = 1\n} NOT ACTIVE\n", [("P060", 3)]),
        ("Behavior = BHV_A\n{\n  pwt 100\n}\n", [("P062", 3)]),
        ("Behavior = BHV_A\n{\n  speed = 2 }\n", [("P056", 1), ("P063", 3)]),
        ("Behavior =\n{\n}\n", [("P064", 1)]),
        ("{\n}\nspeed = 2\n", [("P065", 3)]),
        ("Behavior = BHV_A\n{\n  templating = Spawn\n}\n", [("P066", 3)]),
        ("Behavior = BHV_A\n{\n  x = 1 \\", [("P056", 1), ("P068", 3)]),
        ("INITIALIZE_ DEPLOY = false\n", [("P071", 1)]),
    ],
)
def test_malformed_input_gives_the_code_at_the_line(text: str, expected: list[tuple[str, int]]) -> None:
    _, diags = parse(text)
    assert diags == expected


def test_else_value_on_the_next_line_but_not_after_a_blank_line() -> None:
    bhv, diags = parse("set MODE = A {\n  X = 1\n}\nINACTIVE\n")
    assert diags == [] and bhv.modes[0].else_value == "INACTIVE" and bhv.modes[0].else_span is not None
    bhv, diags = parse("set MODE = A {\n  X = 1\n}\n\nINACTIVE\n")
    assert diags == [("P050", 5)] and bhv.modes[0].else_value is None


def test_prefix_needs_the_exact_modevar_form() -> None:
    bhv, _ = parse("set MODE = B {\n  (MODE = A)\n  MODE=A\n  MODE = C\n}\n")
    entry = bhv.modes[0]
    assert entry.prefix == "A" and entry.modevar_conditions == (1,)


def test_mode_variable_need_not_be_MODE_and_value_may_have_spaces() -> None:
    bhv, diags = parse("set IVPHELM_MODE = SURVEY ING {\n  X = 1\n}\n")
    assert diags == [] and (bhv.modes[0].var, bhv.modes[0].value) == ("IVPHELM_MODE", "SURVEY ING")


def test_unterminated_set_at_eof_without_newline_is_dropped_by_the_helm() -> None:
    bhv, diags = parse_bhv("set MODE = A {\n  X = 1\n}", path="t.bhv")
    assert [d.code for d in diags] == ["P057"] and not bhv.modes[0].terminated
    bhv, diags = parse_bhv("set MODE = A {\n  X = 1\n}\n", path="t.bhv")
    assert diags == [] and bhv.modes[0].terminated


def test_keywords_any_case_and_the_bare_behavior_prefix() -> None:
    bhv, diags = parse("BEHAVIOR = BHV_A\n{\n}\nBehaviors = BHV_B\n{\n}\nSET MODE = X {\n}\n")
    assert diags == [] and [b.type for b in bhv.behaviors] == ["BHV_A", "BHV_B"] and bhv.modes[0].value == "X"


def test_keyword_lines_inside_a_block_are_parameters() -> None:
    bhv, diags = parse("Behavior = BHV_A\n{\n  initialize X = 1\n}\n")
    assert diags == [] and bhv.behaviors[0].params[0].name == "initialize X"


def test_hash_line_inside_a_behavior_is_a_parameter_and_is_recorded() -> None:
    bhv, diags = parse("Behavior = BHV_A\n{\n  # speed = 2\n}\n")
    assert diags == [] and bhv.behaviors[0].params[0].name == "# speed" and bhv.hash_lines[0].span.line == 3


def test_misc_block_is_ignored() -> None:
    bhv, diags = parse("{\n  anything at all\n}\n\ninitialize X = 1\n")
    assert diags == [] and len(bhv.misc_blocks) == 1 and bhv.initializations[0].var == "X"


def test_brace_on_its_own_line_after_blank_and_comment_lines() -> None:
    bhv, diags = parse("Behavior = BHV_A\n\n// the block\n{\n  name = a\n}\n")
    assert diags == [] and bhv.behaviors[0].name == "a"


def test_continuation_lines_are_joined() -> None:
    bhv, diags = parse("Behavior = BHV_A\n{\n  points = 0,0 : \\\n     10,0\n}\n")
    assert diags == [] and bhv.behaviors[0].params[0].value == "0,0 :      10,0"


def test_behavior_condition_commas_become_equals() -> None:
    bhv, _ = parse("Behavior = BHV_A\n{\n  condition = DEPLOY , true\n}\n")
    assert bhv.behaviors[0].conditions[0].text == "DEPLOY = true"


@pytest.mark.parametrize(
    ("text", "expected"),
    [("1", True), ("+1.5", True), ("-3", True), ("--5", True), (".5", True), ("1e5", False), ("1.2.3", False), ("", False)],
)
def test_is_number_matches_the_helm(text: str, expected: bool) -> None:
    assert is_number(text) is expected


def test_split_quoted_respects_quotes_and_braces() -> None:
    assert [s for _, s in split_quoted_at('A="x,y", B={1,2}, C=3', braces=True)] == ['A="x,y"', " B={1,2}", " C=3"]


def test_quoted_initialize_value_is_a_string() -> None:
    bhv, _ = parse('initialize X = "5", Y = ""\n')
    x, y = bhv.initializations
    # the helm's isNumber sees the quotes: a quoted number is posted as the string 5
    assert (x.value, x.numeric, x.quoted) == ("5", False, True)
    assert (y.value, y.numeric, y.quoted) == ("", False, True)


def test_every_bhv_code_is_documented() -> None:
    found = [CODES[c] for c in CODES if c.startswith("P0") and 50 <= int(c[1:]) <= 99]
    assert len(found) >= 15
    for code in found:
        for heading in ("What it detects", "Why it matters", "Example", "Fix"):
            assert heading in code.doc, (code.code, heading)


def test_grammar_is_lalr_without_conflicts(caplog: pytest.LogCaptureFixture) -> None:
    text = (Path(bhv_parser.__file__).parent / "bhv.lark").read_text()
    assert lalr_conflicts(text, caplog) == []


def test_declaration_followed_by_another_declaration_is_reported_once() -> None:
    bhv, diags = parse("Behavior = BHV_A\nBehavior = BHV_B\n{\n  name = b\n}\n")
    assert diags == [("P054", 1)]
    assert [(b.type, b.terminated) for b in bhv.behaviors] == [("BHV_A", False), ("BHV_B", True)]


def test_tab_after_a_keyword_is_fatal_with_a_hint() -> None:
    _, diags = parse_bhv("initialize\tDEPLOY = true\n", path="t.bhv")
    (d,) = diags
    assert d.code == "P050" and d.hint is not None and "tab" in d.hint


def test_grammar_classifies_corpus_lines_as_the_helm_does() -> None:
    # The grammar's line kinds must agree with the helm's own prefix rules on every real line.
    from conftest import shared_path

    from ivpc.grammar.bhv_parser import bhv_grammar
    from ivpc.grammar.moos_parser import scan_lines

    checked = 0
    for path in sorted(shared_path("corpus").rglob("*.bhv")):
        for item in scan_lines(bhv_grammar(), path.read_text(encoding="utf-8", errors="replace")):
            code = item.code
            low = code.lower()
            if item.kind is None:
                assert code == ""
                continue
            expected = (
                "init_line" if low.startswith(("initialize ", "initialize_ "))
                else "behavior_line" if low.startswith("behavior")
                else "set_line" if low.startswith("set ")
                else "open_line" if code.startswith("{")
                else "close_line" if code.startswith("}")
                else "hash_line" if code.startswith("#")
                else "assignment" if "=" in code
                else "bare"
            )
            assert item.kind == expected, (path, item.number, code)
            checked += 1
    assert checked > 1000


def test_open_brace_right_after_a_closed_block_is_unexpected() -> None:
    # Only the top level opens a misc block; right after `}` of a set block the helm is still in
    # its "defined-ish" state, where `{` is an error.
    _, diags = parse("set MODE = A {\n  X = 1\n}\n{\n}\n")
    assert diags[0] == ("P052", 4)
    _, diags = parse("set MODE = A {\n  X = 1\n}\n\n{\n}\n")
    assert diags == []
