"""Lenient app parameters and combining config lines (issue 12, items 3 and 4): what an app silently
reinterprets is a warning that says what it will do, lines the app merges are checked merged, and
a real defect beside each still fires. The checker and the runtime read the block through the same
schema (`Schema.read`), so both say the same."""

from __future__ import annotations

import random

from ivpc.checker.params import check_app_params
from ivpc.diagnostics import Diagnostic, Severity
from ivpc.grammar.moos_parser import parse_moos
from ivpc.ir.models import ProcessConfig
from ivpc.runtime.apps.contact_mgr import ContactMgr, build_contact_mgr
from ivpc.runtime.apps.timer_script import TimerScript, build_timer_script


def parsed(app: str, body: str) -> tuple[ProcessConfig, list[Diagnostic]]:
    moos, diags = parse_moos(f"ProcessConfig = {app}\n{{\n{body}\n}}\n", path="t.moos")
    return moos.blocks[0], diags


def block(app: str, body: str) -> ProcessConfig:
    config, diags = parsed(app, body)
    assert not diags, diags
    return config


def check(app: str, body: str) -> list[Diagnostic]:
    config = block(app, body)
    return check_app_params(app, config.params, span=config.span, base_dir=None)


def by_line(diags: list[Diagnostic]) -> dict[int, tuple[str, Severity]]:
    return {d.span.line: (d.code, d.severity) for d in diags if d.span is not None}


def test_a_moos_boolean_pLogger_reads_as_false_is_a_warning_saying_so() -> None:
    diags = check("pLogger", "AsyncLog = true@0\nFileTimeStamp = true\nDoublePrecision = many")
    found = by_line(diags)
    assert found[3] == ("S012", Severity.WARNING)
    assert "reads `true@0` as false" in next(d.message for d in diags if d.span and d.span.line == 3)
    assert 4 not in found
    assert found[5] == ("S011", Severity.ERROR)  # not an integer: still an error


def test_a_parameter_with_no_value_is_dropped_by_moos_a_warning() -> None:
    config, parse_diags = parsed("pMarinePID", "CommsTick =\nAppTick = 20\nYAW_PID_KP = 0.9")
    # the parser's warning says what MOOS does; the schema does not judge a line the app never sees
    assert [(d.code, d.severity) for d in parse_diags] == [("P008", Severity.WARNING)]
    diags = check_app_params("pMarinePID", config.params, span=config.span, base_dir=None)
    assert 3 not in by_line(diags)
    # the controller still refuses to start without its other gains
    assert any(d.code == "S030" and d.severity is Severity.ERROR for d in diags)


def test_reset_max_no_limit_warns_and_the_script_runs_with_no_limit() -> None:
    body = "RESET_MAX = no_limit\nEVENT = var=A, val=1, time=1\nEVENT = var=B, val=2"
    found = by_line(check("uTimerScript", body))
    assert found[3] == ("S011", Severity.WARNING)
    assert found[5] == ("S018", Severity.ERROR)  # an event without a time still is
    timer = build_timer_script(block("uTimerScript", body), "alpha", random.Random(0))
    assert isinstance(timer, TimerScript) and timer.config.reset_max is None
    assert [e.var for e in timer.config.events] == ["A"]
    assert any("no limit" in p.message for p in timer.config_problems)


def test_alert_lines_with_one_id_are_one_alert() -> None:
    body = ('ALERT = id=avd, var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"\n'
            "ALERT = id=avd, alert_range=20, cpa_range=30\n"
            "ALERT = id=lost, alert_range=40\n"
            "ALERT_RANGE = 55")
    diags = check("pBasicContactMgr", body)
    # the second line completes the first: no "has no var=" any more; an alert that no line gives
    # a post still draws a warning that says it posts nothing
    assert [(d.code, d.severity, d.span.line if d.span else 0) for d in diags] == [("S018", Severity.WARNING, 5)]
    assert "posts nothing" in diags[0].message
    manager = build_contact_mgr(block("pBasicContactMgr", body), "henry", random.Random(0))
    assert isinstance(manager, ContactMgr)
    avd = next(a for a in manager.config.alerts if a.id == "avd")
    assert avd.flags == (("CONTACT_INFO", "name=avd_$[VNAME]#contact=$[VNAME]"),)  # MOOS strips the spaces
    assert (avd.alert_range, avd.cpa_range) == (20.0, 30.0)


def test_an_alert_component_the_app_does_not_handle_drops_the_rest_of_its_line() -> None:
    body = "ALERT = id=avd, alert_range=near, var=CONTACT_INFO, val=x\nALERT = id=ok, var=A, val=b"
    diags = check("pBasicContactMgr", body)
    lines = sorted(d.span.line for d in diags if d.span is not None)
    assert lines == [3, 3] and all(d.severity is Severity.WARNING for d in diags)
    manager = build_contact_mgr(block("pBasicContactMgr", body), "henry", random.Random(0))
    assert isinstance(manager, ContactMgr)
    assert [(a.id, a.flags) for a in manager.config.alerts] == [("avd", ()), ("ok", (("A", "b"),))]
