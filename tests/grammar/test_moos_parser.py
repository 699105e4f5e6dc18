"""The .moos reader: what MOOS apps see, and a diagnostic for what they would not find."""

from __future__ import annotations

import logging
import textwrap
from pathlib import Path

import pytest
from lark import Lark

from ivpc.diagnostics import CODES, Severity
from ivpc.grammar import moos_parser
from ivpc.grammar.moos_parser import parse_domain_value, parse_moos
from ivpc.ir.models import MoosFile
from ivpc.ir.span import Span


def parse(text: str) -> tuple[MoosFile, list[tuple[str, int]]]:
    moos, diags = parse_moos(textwrap.dedent(text).lstrip("\n"), path="t.moos")
    return moos, sorted((d.code, d.span.line if d.span else 0) for d in diags)


def test_globals_blocks_and_antler() -> None:
    moos, diags = parse(
        """
        ServerHost = localhost   // the DB host
        Community  = alpha
        Processconfig = ANTLER
        {
          MSBetweenLaunches = 200
          Run = MOOSDB   @ NewConsole = false
          Run = pHelmIvP @ NewConsole = true, XConfig = 3 ~ pHelmIvP_B
          Run = uTimerScript ~ uTimerScript_PING
        }
        PROCESSCONFIG = pHelmIvP
        {
          behaviors = alpha.bhv
          Domain    = course:0:359:360
          domain    = speed, 0, 4, 21
          domain    = depth:0:100:delta=5:optional
          polygon   = 0, 0 : 10, 0
        }
        """
    )
    assert diags == []
    assert [(g.name, g.value) for g in moos.globals] == [("ServerHost", "localhost"), ("Community", "alpha")]
    assert [b.app for b in moos.blocks] == ["ANTLER", "pHelmIvP"]
    assert moos.antler is not None and moos.antler.ms_between_launches == "200"
    runs = moos.antler.runs
    assert [r.moos_name for r in runs] == ["MOOSDB", "pHelmIvP_B", "uTimerScript_PING"]
    assert [(o.name, o.value) for o in runs[1].options] == [("NewConsole", "true"), ("XConfig", "3")]
    assert [(d.name, d.low, d.high, d.points, d.optional) for d in moos.helm_domain] == [
        ("course", 0, 359, 360, False),
        ("speed", 0, 4, 21, False),
        ("depth", 0, 100, 21, True),
    ]
    assert moos.behavior_files == ("alpha.bhv",)
    helm = moos.block("phelmivp")
    assert helm is not None
    polygon = helm.get("POLYGON")[0]
    # apps see the value with every blank removed; the raw text is kept too
    assert polygon.value == "0,0:10,0" and polygon.raw_value == "0, 0 : 10, 0"
    assert polygon.value_span.line == 16 and polygon.value_span.col == 15


def test_value_keeps_everything_after_the_first_equals_and_stops_at_comment() -> None:
    moos, diags = parse(
        """
        ProcessConfig = uTimerScript
        {
          event = var=REGION, val="west", time=90   // first leg
          url = http://example.com
        }
        """
    )
    assert diags == []
    event, url = moos.blocks[0].params
    assert event.name == "event" and event.value == 'var=REGION,val="west",time=90'
    assert url.value == "http:"  # `//` starts a comment even inside a URL, as in every IvP app


def test_duplicates_are_kept_in_order() -> None:
    moos, _ = parse(
        """
        ProcessConfig = pLogger
        {
          Log = A @ 0
          Log = B @ 0
          Log = A @ 0
        }
        """
    )
    assert [p.value for p in moos.blocks[0].params] == ["A@0", "B@0", "A@0"]
    assert [p.span.line for p in moos.blocks[0].params] == [3, 4, 5]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("ProcessConfig = A {\n  x = 1\n}\n", [("P001", 1)]),
        ("ProcessConfig = A\n  x = 1\n}\n", [("P002", 1), ("P005", 3)]),
        ("ProcessConfig = A\n{\n  x = 1\nProcessConfig = B\n{\n  y = 2\n}\n", [("P003", 1)]),
        ("ProcessConfig = A\n{\n  x = 1\n", [("P003", 1)]),
        ("ProcessConfig = A\n{\n{\n  x = 1\n}\n", [("P004", 3)]),
        ("x = 1\n}\n", [("P005", 2)]),
        ("ProcessConfig = A\n{ AppTick = 4\n}\n", [("P006", 2)]),
        ("ProcessConfig = A\n{\n  AppTick 4\n}\n", [("P007", 3)]),
        ("ProcessConfig = A\n{\n  behaviors =\n}\n", [("P008", 3)]),
        ("ProcessConfig = A\n{\n  x = " + "9" * 2000 + "\n}\n", [("P009", 3)]),
        ("#include plug.moos\nServerPort = 9000\n", [("P010", 1)]),
        ("ProcessConfig = ANTLER\n{\n  Run = @ NewConsole = true\n}\n", [("P011", 3)]),
        ("ProcessConfig = pHelmIvP\n{\n  domain = speed:0:4\n}\n", [("P012", 3)]),
        ("ProcessConfig = A\n{\n}\nProcessConfig = a\n{\n}\n", [("P013", 4)]),
        ("ProcessConfig =\n{\n}\n", [("P014", 1)]),
        ("ProcessConfig = A\n{\n  = 4\n}\n", [("P015", 3)]),
    ],
)
def test_malformed_input_gives_the_code_at_the_line(text: str, expected: list[tuple[str, int]]) -> None:
    _, diags = parse(text)
    assert diags == expected


def test_unclosed_block_keeps_its_own_parameters_and_the_next_block_parses() -> None:
    moos, _ = parse("ProcessConfig = A\n{\n  x = 1\nProcessConfig = B\n{\n  y = 2\n}\n")
    a, b = moos.blocks
    assert not a.terminated and [p.name for p in a.params] == ["x"]
    assert b.terminated and [p.name for p in b.params] == ["y"]


def test_processconfig_prefix_word_is_a_global() -> None:
    moos, diags = parse("ProcessConfigX = 3\n")
    assert diags == [] and moos.globals[0].name == "ProcessConfigX"


def test_hash_line_inside_a_block_is_a_parameter_named_with_the_hash() -> None:
    moos, diags = parse("ProcessConfig = A\n{\n  #BUTTON = x\n}\n")
    assert diags == [("P010", 3)]
    assert moos.blocks[0].params[0].name == "#BUTTON"
    assert moos.hash_lines[0].span.line == 3


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("course:0:359:360", ("course", 0.0, 359.0, 360, False)),
        ("speed,0,4,21", ("speed", 0.0, 4.0, 21, False)),
        ("speed:0:4:21:optional", ("speed", 0.0, 4.0, 21, True)),
        ("speed:0:4:21:OPTIONAL", ("speed", 0.0, 4.0, 21, True)),
        ("speed:0:4:21:maybe", ("speed", 0.0, 4.0, 21, False)),
        ("depth:0:10:delta=0.5", ("depth", 0.0, 10.0, 21, False)),
        ("x:1:1:1", ("x", 1.0, 1.0, 1, False)),
        ("x:abc:4:5", ("x", 0.0, 4.0, 5, False)),  # atof: non-numeric text reads as 0
    ],
)
def test_domain_forms(value: str, expected: tuple[str, float, float, int, bool]) -> None:
    domain, problem = parse_domain_value(value, Span(file="t", line=1))
    assert domain is not None, problem
    assert (domain.name, domain.low, domain.high, domain.points, domain.optional) == expected


@pytest.mark.parametrize(
    "value", ["speed:0:4", "a:b:c:d:e:f", "speed:4:0:5", "speed:1:1:3", "speed:0:4:0", "s:0:4:delta=9", ":0:1:2"]
)
def test_domain_rejections(value: str) -> None:
    domain, problem = parse_domain_value(value, Span(file="t", line=1))
    assert domain is None and problem


def test_every_moos_code_is_documented() -> None:
    for number in range(1, 50):
        code = CODES.get(f"P{number:03d}")
        if code is None:
            continue
        for heading in ("What it detects", "Why it matters", "Example", "Fix"):
            assert heading in code.doc, (code.code, heading)
        assert code.severity in (Severity.ERROR, Severity.WARNING, Severity.INFO)


def lalr_conflicts(grammar: str, caplog: pytest.LogCaptureFixture, **options: object) -> list[str]:
    """Build an LALR parser and return the conflicts Lark resolved silently (as shifts)."""
    with caplog.at_level(logging.DEBUG, logger="lark"):
        caplog.clear()
        Lark(grammar, parser="lalr", debug=True, **options)  # type: ignore[arg-type]
    return [r.getMessage() for r in caplog.records if "conflict" in r.getMessage().lower()]


def test_conflict_detector_sees_a_conflict(caplog: pytest.LogCaptureFixture) -> None:
    assert lalr_conflicts('start: a | a "x"\na: "x"?\n', caplog)


def test_grammar_is_lalr_without_conflicts(caplog: pytest.LogCaptureFixture) -> None:
    text = (Path(moos_parser.__file__).parent / "moos.lark").read_text()
    assert lalr_conflicts(text, caplog, start=["start", "run_spec"]) == []
