"""Behavior and app parameter schemas: the manual's own listings check clean, and each kind of
defect fires its code exactly at the offending line."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ivpc.checker.params import (
    check_app_params,
    check_behavior_params,
    check_globals,
    parse_behavior_param,
)
from ivpc.diagnostics import CODES, Diagnostic, Severity
from ivpc.ir.span import Span
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, MODELLED


@dataclass(frozen=True)
class FakeParam:
    name: str
    value: str
    span: Span
    value_span: Span


def block(text: str, file: str = "t.bhv") -> list[FakeParam]:
    """`name = value` lines (// comments dropped) as params; line numbers are 1-based in `text`."""
    out: list[FakeParam] = []
    for number, line in enumerate(text.splitlines(), start=1):
        content = line.split("//")[0].rstrip()
        if "=" not in content:
            continue
        name, _, value = content.partition("=")
        value_col = len(name) + 2 + (len(value) - len(value.lstrip()))
        out.append(FakeParam(
            name=name.strip(), value=value.strip(),
            span=Span(file=file, line=number, col=len(name) - len(name.lstrip()) + 1),
            value_span=Span(file=file, line=number, col=value_col),
        ))
    return out


def check(behavior: str, text: str) -> list[Diagnostic]:
    return check_behavior_params(behavior, block(text), span=Span(file="t.bhv", line=1))


def codes(diags: list[Diagnostic]) -> list[tuple[str, int]]:
    return sorted((d.code, d.span.line if d.span else 0) for d in diags)


def line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


# ---------------------------------------------------------------------------------------------
# The manual's Appendix B listings (seed line numbers in the ids). OCR damage is repaired from the
# digests in shared/notes/seed-behaviors.md §10-§11; known defects of the listings are tested below.

SEED_LISTINGS: dict[str, str] = {
    "BHV_Waypoint": """
        name = waypt_survey            // Listing B.1, L10700-10750
        priority = 100
        updates = WPT_SURVEY_UPDATES
        condition = (DEPLOY == true) or (SURVEY == on)
        endflag = SURVEY = COMPLETE
        points = label,survey_points:60,-40:60,-160:150,-160:180,-100:150,-40
        speed = 3.0
        capture_radius = 8.0
        nm_radius = 16.5
        repeat = 0
        lead = 10
    """,
    "BHV_OpRegion": """
        name = bhv_opregion            // Listing B.2, L10785-10807
        polygon = label,opregion : -57,-60 : -70,-109 : 4,-150 : 40,-60
        max_depth = 50
        min_altitude = 10
        max_time = 3600
        trigger_entry_time = 0.5
        trigger_exit_time = 1.0
    """,
    "BHV_Loiter": """
        name = loiter_alpha            // Listing "B.8", L10838-10898 (aquire_dist repaired)
        pwt = 100
        duration = 3600
        updates = LOITER_ALPHA_UPDATES
        polygon = radial:100,-100,80,12
        speed = 3.0
        capture_radius = 8.0
        slip_radius = 16.0
        clockwise = true
        acquire_dist = 25
        center_assign = present_position
    """,
    "BHV_PeriodicSpeed": """
        name = periodic_speed          // Listing B.3 with today's names, L10940-10957
        period_busy = 30
        period_lazy = 120
        reset_upon_running = true
        initially_busy = false
        period_speed = 0.5
        peakwidth = 0.3
        basewidth = 0.5
        summit_delta = 25
    """,
    "BHV_PeriodicSurface": """
        name = bhv_periodic_surface    // Listing B.4, L11000-11038 (flags repaired)
        priority = 500
        activeflag = SURFACING = IN_PROGRESS
        inactiveflag = SURFACING = NO
        period = 3600
        ascent_speed = 1.0
        zero_speed_depth = 2.5
        max_time_at_surface = 120
        ascent_grade = linear
        acomms_mark_variable = RANGE_RECEIVED
        mark_variable = GPS_UPDATE_RECEIVED
    """,
    "BHV_ConstantDepth": """
        name = bhv_const_depth         // Listing B.5, L11075-11094
        priority = 100
        condition = AUTONOMY_MODE = SURVEY
        duration = no-time-limit
        updates = NEW_SURVEY_DEPTH
        nostarve = NAV_DEPTH, 3.0
        depth = 50
        peakwidth = 5
        basewidth = 10
        summitdelta = 45
    """,
    "BHV_ConstantHeading": """
        name = bhv_constant_heading    // Listing B.6, L11125-11146
        priority = 100
        duration = 60
        condition = AUTONOMY_MODE = PID_TEST
        updates = NEW_TEST_HEADING
        nostarve = NAV_HEADING, 3.0
        heading = 45
        peakwidth = 30
        basewidth = 150
        summitdelta = 25
    """,
    "BHV_ConstantSpeed": """
        name = const_speed_bravo       // Listing B.7, L11178-11197
        priority = 100
        duration = 60
        active_flag = BRAVO_SPEED_TEST = in-progress
        nostarve = NAV_SPEED, 2.0
        speed = 1.8
        peakwidth = 0.3
        basewidth = 1.0
        summitdelta = 22
    """,
    "BHV_GoToDepth": """
        name = goto_depth_set_alpha    // Listing "B.8", L11240-11270
        priority = 100
        condition = DEPLOY == true
        endflag = GOTO_DEPTH_ALPHA = DONE
        depths = 15,30:30,30:45,60:15,30
        capture_delta = 1
        capture_flag = DEPTH_LEVELS_ACHIEVED
        repeat = 4
    """,
    "BHV_MemoryTurnLimit": """
        name = memturnlimit            // Listing B.9, L11300-11317
        priority = 1000
        memory_time = 60
        turn_range = 35
    """,
    "BHV_StationKeep": """
        name = station_keep            // Listing B.10, L11360-11381
        pwt = 100
        condition = MODE == STATION-KEEPING
        center_activate = true
        inner_radius = 10
        outer_radius = 40
        outer_speed = 0.8
        transit_speed = 1.8
        passive_station_radius = 400
        passive_station_variable = PSKEEP_MODE
    """,
    "BHV_Timer": """
        name = bhv_timer_a             // Listing B.11, L11400-11422
        duration = 60
        condition = loiter = alpha
        end_flag = loiter = beta
    """,
    "BHV_AvoidCollision": """
        name = avoid_collision_alpha   // Listing B.12, L11457-11494
        pwt = 100
        condition = AVOIDANCE_MODE != INACTIVE
        contact = alpha
        on_no_contact_ok = true
        extrapolate = true
        decay = 30,60
        pwt_outer_dist = 150
        pwt_inner_dist = 75
        completed_dist = 500
        min_util_cpa_dist = 15
        max_util_cpa_dist = 80
        pwt_grade = linear
        bearing_line_config = white:0, green:0.65, yellow:0.8, red:1.0
    """,
    "BHV_CutRange": """
        name = cut_range_zulu          // Listing B.13, L11526-11549
        pwt = 100
        contact = zulu
        dist_priority_interval = 25,100
        time_on_leg = 60
        give_up_range = 400
        patience = 75
    """,
    "BHV_Shadow": """
        name = shadow_delta            // Listing B.14, L11582-11600
        pwt = 100
        contact = delta
        max_range = 200
        heading_peakwidth = 10
        heading_basewidth = 170
        speed_peakwidth = 10
        speed_basewidth = 170
    """,
    "BHV_Trail": """
        name = trail_delta             // Listing B.15, L11634-11692
        pwt = 100
        contact = delta
        extrapolate = true
        on_no_contact_ok = true
        decay = 20,60
        trail_range = 50
        trail_angle = 185
        trail_angle_type = relative
        radius = 10
        nm_radius = 30
        max_range = 300
    """,
    "BHV_BearingLine": """
        name = bng_line                // Echo Listing 23, L6983-6993
        templating = clone
        updates = BEARING_POINT
        bearing_point = 100,-100
        line_pct = 50
        show_pt = true
    """,
}


def test_every_modelled_behavior_has_a_seed_listing() -> None:
    assert set(SEED_LISTINGS) == {schema.name for schema in MODELLED}


# What today's helm refuses in the listings as printed (setParam of today's behaviors, and the real
# helm's verdicts on the same names in shared/helm-accept): names of the 2009 manual (S001) and the
# manual's one-word `acomms_mark_variable` (today `VAR, interval, max_time`).
LISTING_REFUSALS: dict[str, list[tuple[str, str]]] = {
    "BHV_GoToDepth": [("S001", "depths")],
    "BHV_StationKeep": [("S001", "passive_station_radius"), ("S001", "passive_station_variable")],
    "BHV_CutRange": [("S001", "dist_priority_interval"), ("S001", "give_up_range")],
    "BHV_Shadow": [("S001", "max_range")],
    "BHV_Trail": [("S001", "max_range")],
    "BHV_PeriodicSurface": [("S018", "acomms_mark_variable")],
}


@pytest.mark.parametrize("behavior", sorted(SEED_LISTINGS))
def test_seed_listing_is_refused_only_where_todays_helm_refuses_it(behavior: str) -> None:
    text = SEED_LISTINGS[behavior]
    found = [d for d in check(behavior, text) if d.severity is Severity.ERROR]
    expected = [(code, line_of(text, name)) for code, name in LISTING_REFUSALS.get(behavior, [])]
    assert codes(found) == sorted(expected)
    for diag in found:
        if diag.code == "S001":
            assert diag.hint and "today's helm" in diag.hint, diag.hint


def test_seed_listing_defects_are_found() -> None:
    """The listings as printed, with their known defects (seed-behaviors.md §14)."""
    loiter = SEED_LISTINGS["BHV_Loiter"].replace("acquire_dist", "aquire_dist")  # L10843 misspells it
    [typo] = check("BHV_Loiter", loiter)
    assert typo.code == "S001" and typo.hint == "did you mean `acquire_dist`?"
    periodic = """
        period_length = 30
        period_gap = 120
        reset_on_idle = true
    """  # L10948-10950: the old names, refused by today's helm
    found = check("BHV_PeriodicSpeed", periodic)
    assert [d.code for d in found] == ["S001", "S001", "S001"]
    assert [d.hint for d in found] == ["today's helm calls it `period_busy`", "today's helm calls it `period_lazy`",
                                       "today's helm calls it `reset_upon_running`"]
    surface = "active_flag = SURFACING, IN_PROGRESS\nstatus_variable = PERIODIC_PENDING_SURFACE"  # L11013
    found = check("BHV_PeriodicSurface", surface)
    assert codes(found) == [("S001", 2), ("S015", 1)]
    assert all(d.severity is Severity.ERROR for d in found)


# ---------------------------------------------------------------------------------------------
# Each kind of defect, exactly where it is


def test_unknown_parameter_with_did_you_mean() -> None:
    text = "name = w\nspeeed = 2.0\npoints = 0,0:10,10"
    [diag] = check("BHV_Waypoint", text)
    assert (diag.code, diag.severity, diag.span.line if diag.span else 0) == ("S001", Severity.ERROR, 2)
    assert "speeed" in diag.message and diag.hint == "did you mean `speed`?"


def test_unknown_parameter_of_another_behavior_says_where_it_belongs() -> None:
    [diag] = check("BHV_Waypoint", "points = 0,0:10,10\npwt_grade = linear")
    assert diag.code == "S001" and "BHV_AvoidCollision" in diag.message


def test_parameter_names_are_case_insensitive_and_one_leading_underscore_is_ignored() -> None:
    assert check("BHV_Waypoint", "NAME = w\nSpeed = 2\n_points = 0,0:5,5\nPWT = 50") == []


@pytest.mark.parametrize("behavior,text,code,needle", [
    ("BHV_Waypoint", "points = 0,0:1,1\nspeed = fast", "S010", "`fast` is not a number"),
    ("BHV_Waypoint", "points = 0,0:1,1\nspeed = -2", "S014", "allowed >= 0"),
    ("BHV_MemoryTurnLimit", "memory_time = 60\nturn_range = 270", "S014", "[0, 180]"),
    ("BHV_Waypoint", "points = 0,0:1,1\norder = backwards", "S013", "normal, reverse, reversed, toggle"),
    ("BHV_Loiter", "polygon = 0,0:10,0:10,10\nclockwise = sometimes", "S013", "true, false, best"),
    ("BHV_StationKeep", "station_pt = 0,0\ncenter_activate = ture", "S012", "not a boolean"),
    ("BHV_Waypoint", "points = 0,0:1,1\nrepeat = 1.5", "S011", "whole number"),
    ("BHV_Waypoint", "points = 0,0:1,1\nendflag = RETURN", "S015", "`VAR=value`"),
    ("BHV_Waypoint", "points = 0,0:1,1\nupdates = MY UPDATES", "S016", "a space"),
    ("BHV_Waypoint", "points = 0,0:1,1\nduration = forever", "S017", "no-time-limit"),
    ("BHV_AvoidCollision", "contact = a\ndecay = 30,15", "S018", "after the end"),
    ("BHV_ConstantDepth", "duration = 10\nnostarve = NAV_DEPTH", "S018", "seconds"),
    ("BHV_StationKeep", "station_pt = 100;250", "S019", "not a number"),
    ("BHV_Waypoint", "points = 0,0:abc,0", "S020", "`abc` is not a number"),
    ("BHV_Loiter", "polygon = pts={0,0:100,0}", "S021", "at least 3"),
    ("BHV_Loiter", "polygon = 0,0:100,0:50,50:100,100:0,100", "S022", "not convex"),
    ("BHV_OpRegion", "polygon = pts={0,0:100,100:0,100:100,0}", "S022", "not convex"),
    ("BHV_AvoidCollision", "contact = a\nmatch_region = 0,0:120,0:60,40:120,80:0,80", "S022", "not convex"),
])
def test_value_defects_fire_on_the_value(behavior: str, text: str, code: str, needle: str) -> None:
    diags = check(behavior, text)
    assert [d.code for d in diags] == [code], diags
    [diag] = diags
    bad_line = len(text.splitlines())
    assert diag.span is not None and diag.span.line == bad_line
    assert diag.span.col > 1  # the value, not the line start
    assert needle in diag.message, diag.message
    assert diag.hint


def test_perpetual_that_is_not_true_or_false_is_a_warning_because_the_helm_reads_it_as_false() -> None:
    [diag] = check("BHV_Timer", "duration = 5\nperpetual = yes")
    assert diag.code == "S012" and diag.severity is Severity.WARNING
    assert "false" in diag.message


def test_templating_values_the_helm_ignores_are_reported_once_by_the_bhv_parser() -> None:
    from ivpc.grammar.bhv_parser import parse_bhv
    from ivpc.ir.sourcemap import SourceMap

    # The parameter schema leaves `templating` to the .bhv parser, which sees every behavior type.
    assert check("BHV_Timer", "duration = 5\ntemplating = Spawn") == []
    text = "Behavior = BHV_Timer\n{\n  duration = 5\n  templating = Spawn\n}\n"
    _, diags = parse_bhv(text, SourceMap.identity("t.bhv", 6), path="t.bhv")
    [diag] = diags
    assert diag.code == "P066" and diag.severity is Severity.WARNING and diag.hint == "write `spawn`"
    assert diag.span is not None and diag.span.line == 4
    text = text.replace("Spawn", "disallowed")  # the manual's spelling of the default: harmless
    assert parse_bhv(text, SourceMap.identity("t.bhv", 6), path="t.bhv")[1] == []


def test_flags_accept_macros_clearall_and_underscore_spellings() -> None:
    text = """
        contact = to-be-set
        templating = spawn
        endflag = CONTACT_RESOLVED = $[CONTACT]
        end_flag = clearall
        inactive_flag = AVOIDING = false
        spawnx_flag = SPAWNED_$[CONTACT] = true
    """
    assert check("BHV_AvoidCollision", text) == []


def test_condition_values_are_left_to_the_logic_rules() -> None:
    assert check("BHV_Timer", "duration = 1\ncondition = ((((garbage") == []


def test_values_with_unexpanded_macros_are_never_type_errors() -> None:
    params = block("speed = $(SPEED)\npoints = $(PTS)\norder = %(ORDER)")
    diags = check_behavior_params("BHV_Waypoint", params, span=None,
                                  unknown_values=lambda p: "$(" in p.value or "%(" in p.value)
    assert diags == []
    assert {d.code for d in check_behavior_params("BHV_Waypoint", params, span=None)} == {"S010", "S020", "S013"}


def test_duplicate_single_valued_parameter_warns_at_the_second_line() -> None:
    [diag] = check("BHV_Waypoint", "points = 0,0:1,1\nspeed = 2\nspeed = 1")
    assert diag.code == "S006" and diag.span is not None and diag.span.line == 3
    assert diag.related and diag.related[0].span.line == 2
    assert check("BHV_Waypoint", "points = 0,0:1,1\nendflag = A = 1\nendflag = B = 2") == []


# Cross-parameter rules: each fires on the anchor line, with the value actually used.


def test_inner_greater_than_outer_is_a_warning_that_says_what_the_helm_does() -> None:
    """Today's helm accepts both lines and moves the one set first to match the one set last
    (setMinPartOfPairOnString; the real helm accepts it, shared/helm-accept v0761)."""
    text = "contact = a\npwt_inner_dist = 300\npwt_outer_dist = 400\ncompleted_dist = 500"
    assert check("BHV_AvoidCollision", text) == []
    bad = text.replace("400", "200")
    [diag] = check("BHV_AvoidCollision", bad)
    assert (diag.code, diag.severity, diag.span.line if diag.span else 0) == ("S040", Severity.WARNING, 2)
    assert "300" in diag.message and "200" in diag.message and "set last" in diag.message


def test_inner_greater_than_the_default_outer_counts_too() -> None:
    [diag] = check("BHV_AvoidCollision", "contact = a\npwt_inner_dist = 250")
    assert diag.code == "S040" and "(200, the default)" in diag.message  # pwt_outer_dist, Table 42


def test_min_util_cpa_above_max_util_cpa() -> None:
    text = "contact = a\nmin_util_cpa_dist = 90\nmax_util_cpa_dist = 80"
    assert codes(check("BHV_AvoidCollision", text)) == [("S040", 2)]


def test_completed_dist_inside_pwt_outer_dist_has_no_effect() -> None:
    text = "contact = a\npwt_outer_dist = 200\ncompleted_dist = 100"
    [diag] = check("BHV_AvoidCollision", text)
    assert (diag.code, diag.severity, diag.span.line if diag.span else 0) == ("S041", Severity.WARNING, 3)


def test_slip_radius_not_above_capture_radius_has_no_effect() -> None:
    text = "points = 0,0:1,1\ncapture_radius = 10\nslip_radius = 5"
    assert codes(check("BHV_Waypoint", text)) == [("S041", 3)]
    assert check("BHV_Waypoint", "points = 0,0:1,1\ncapture_radius = 10\nslip_radius = 20") == []
    assert check("BHV_Waypoint", "points = 0,0:1,1\ncapture_radius = 10\nslip_radius = 0") == []


def test_station_keep_inner_above_outer_warns() -> None:
    assert codes(check("BHV_StationKeep", "station_pt = 0,0\ninner_radius = 20\nouter_radius = 15")) == [("S040", 2)]


def test_trail_radius_above_nm_radius_warns() -> None:
    assert codes(check("BHV_Trail", "contact = a\nradius = 40\nnm_radius = 30")) == [("S040", 2)]


@pytest.mark.parametrize("behavior", ["BHV_ConstantDepth", "BHV_ConstantHeading", "BHV_ConstantSpeed"])
def test_constant_behaviors_without_duration_complete_at_once(behavior: str) -> None:
    [diag] = check(behavior, "name = c")
    assert diag.code == "S031" and diag.severity is Severity.WARNING and "first running iteration" in diag.message
    assert codes(check(behavior, "name = c\nduration = 0")) == [("S031", 2)]
    assert check(behavior, "name = c\nduration = no-time-limit") == []


@pytest.mark.parametrize("behavior,text,needle", [
    ("BHV_MemoryTurnLimit", "memory_time = 60", "turn_range"),
    ("BHV_StationKeep", "inner_radius = 5", "STATION POINT NOT SET"),
    ("BHV_AvoidCollision", "pwt = 100", "contact"),
    ("BHV_Waypoint", "speed = 2", "nothing to visit"),
    ("BHV_Loiter", "speed = 2", "no polygon"),
    ("BHV_GoToDepth", "repeat = 1", "no depth"),
])
def test_blocks_missing_what_they_need(behavior: str, text: str, needle: str) -> None:
    [diag] = check(behavior, text)
    assert diag.code == "S031" and needle in diag.message


def test_spawn_templates_need_no_contact() -> None:
    assert check("BHV_AvoidCollision", "templating = spawn\nupdates = CONTACT_INFO") == []


# ---------------------------------------------------------------------------------------------
# Behavior types


def test_behavior_types_of_today_that_the_manual_lacks_are_info() -> None:
    [diag] = check("BHV_HeadingChange", "whatever = 1")
    assert diag.code == "S002" and diag.severity is Severity.INFO


def test_behavior_type_case_is_an_error() -> None:
    [diag] = check("BHV_waypoint", "points = 0,0:1,1")
    assert diag.code == "S003" and diag.hint == "write `BHV_Waypoint`"


def test_unknown_behavior_type() -> None:
    [typo] = check("BHV_Waypiont", "")
    assert typo.code == "S004" and typo.severity is Severity.ERROR and typo.hint == "did you mean `BHV_Waypoint`?"
    [custom] = check("BHV_MyOwnThing", "")
    assert custom.code == "S004" and custom.severity is Severity.WARNING


# ---------------------------------------------------------------------------------------------
# The runtime entry point gives the checker's message


def test_parse_behavior_param_matches_the_checker() -> None:
    value, error = parse_behavior_param("BHV_Waypoint", "speed", "1.5")
    assert (value, error) == (1.5, None)
    value, error = parse_behavior_param("BHV_Waypoint", "SPEED", "fast")
    assert value is None and error is not None
    [diag] = check("BHV_Waypoint", "points = 0,0:1,1\nspeed = fast")
    assert error.split(": ", 1)[1] in diag.message
    assert parse_behavior_param("BHV_Waypoint", "foo", "bar") == (None, "`foo` is not a parameter of BHV_Waypoint")
    points, error = parse_behavior_param("BHV_Waypoint", "points", "0,0:10,0")
    assert error is None and points.vertices == ((0, 0), (10, 0))  # type: ignore[attr-defined]
    assert parse_behavior_param("BHV_Loiter", "polygon", "0,0:100,0:50,50:100,100:0,100")[1]


# ---------------------------------------------------------------------------------------------
# Apps and globals


def check_app(app: str, text: str, base_dir: str | None = None) -> list[Diagnostic]:
    return check_app_params(app, block(text, "t.moos"), span=Span(file="t.moos", line=1), base_dir=base_dir)


def test_helm_block_from_the_manual_checks_clean(tmp_path: Path) -> None:
    (tmp_path / "foobar.bhv").write_text("")
    text = """
        AppTick    = 4            // Listing 8, L1939-1973
        CommsTick  = 4
        Domain     = course:0:359:360
        Domain     = speed:0:3:16
        Domain     = depth:0:500:101
        Behaviors  = foobar.bhv
        VERBOSE    = terse
        OK_SKEW    = ANY
        START_ENGAGED        = false
        ALLOW_DISENGAGED     = true
        DISENGAGE_ON_ALLSTOP = false
    """
    assert check_app("pHelmIvP", text, str(tmp_path)) == []
    both = text.replace("ALLOW_DISENGAGED", "ALLOW_DISENGAGE").replace("DISENGAGE_ON", "DISENGAGED_ON")
    assert check_app("pHelmIvP", both, str(tmp_path)) == []


def test_helm_behaviors_file_must_exist(tmp_path: Path) -> None:
    text = "Domain = course:0:359:360\nBehaviors = alpah.bhv"
    [diag] = check_app("pHelmIvP", text, str(tmp_path))
    assert diag.code == "S101" and diag.span is not None and diag.span.line == 2
    assert check_app("pHelmIvP", text, None) == []


def test_helm_without_domain() -> None:
    [diag] = check_app("phelmivp", "Behaviors = a.bhv")
    assert diag.code == "S030" and "Domain" in diag.message


def test_unknown_app_parameter_is_a_warning_with_did_you_mean() -> None:
    [diag] = check_app("uSimMarine", "START_X = 0\nSTRAT_Y = 0\nPREFIX = NAV")
    assert (diag.code, diag.severity, diag.span.line if diag.span else 0) == ("S100", Severity.WARNING, 2)
    assert diag.hint == "did you mean `START_Y`?"


def test_unknown_apps_are_accepted() -> None:
    assert check_app("pMarineViewer", "tiff_file = x.tif\nfoo = bar") == []


def test_pid_gains_are_mandatory() -> None:
    diags = check_app("pMarinePID", "YAW_PID_KP = 1.2\nYAW_PID_KD = 0\nYAW_PID_KI = 0.3\nMAXRUDDER = 100")
    missing = sorted(d.message.split("`")[1] for d in diags if d.code == "S030")
    assert missing == ["MAXTHRUST", "SPEED_PID_KD", "SPEED_PID_KI", "SPEED_PID_KP"]


def test_pid_depth_control_needs_its_gains() -> None:
    text = "\n".join(f"{g} = 1" for g in ("YAW_PID_KP", "YAW_PID_KD", "YAW_PID_KI", "MAXRUDDER", "SPEED_PID_KP",
                                         "SPEED_PID_KD", "SPEED_PID_KI", "MAXTHRUST"))
    assert check_app("pMarinePID", text) == []
    [diag] = check_app("pMarinePID", text + "\nDEPTH_CONTROL = true")
    assert diag.code == "S031" and diag.severity is Severity.ERROR and "Z_TO_PITCH_PID_KP" in diag.message


def test_timer_script_events() -> None:
    good = 'EVENT = var=USM_FORCE_VECTOR_ADD, val="$[ANG],{$[MAG]*0.2}", time=0\nEVENT = var=A, val=1, time=10:20'
    assert check_app("uTimerScript", good + "\nRESET_TIME = end\nRESET_MAX = unlimited\nTIME_WARP = 0.25:2.0") == []
    [diag] = check_app("uTimerScript", "EVENT = var=A, val=1")
    assert diag.code == "S018" and "time=" in diag.message
    [order] = check_app("uTimerScript", "DELAY_RESET = 60:10")
    assert order.code == "S018"


def test_contact_manager_cpa_range_not_above_alert_range() -> None:
    assert check_app("pBasicContactMgr", 'ALERT = var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"\n'
                                         "ALERT_RANGE = 55\nALERT_CPA_RANGE = 80") == []
    [diag] = check_app("pBasicContactMgr", "ALERT_RANGE = 80\nALERT_CPA_RANGE = 55")
    assert diag.code == "S041" and diag.span is not None and diag.span.line == 2


def test_antler_run_lines() -> None:
    assert check_app("ANTLER", "MSBetweenLaunches = 200\nRun = MOOSDB @ NewConsole = false\n"
                               "Run = pXRelay @ NewConsole = true ~ pXRelay_PEARS") == []
    [diag] = check_app("ANTLER", "Run = @ NewConsole = true")
    assert diag.code == "S018"


def test_globals() -> None:
    good = "ServerHost = localhost\nServerPort = 9000\nCommunity = alpha\nMOOSTimeWarp = 10\n" \
           "LatOrigin = 43.825300\nLongOrigin = -70.330400"
    assert check_globals(block(good, "a.moos"), span=None) == []
    bad = good.replace("9000", "90000").replace("43.825300", "143.8").replace("= 10", "= 0")
    assert codes(check_globals(block(bad, "a.moos"), span=None)) == [("S014", 2), ("S014", 4), ("S014", 5)]
    assert check_globals(block("Foo = bar", "plug.moos"), span=None) == []


# ---------------------------------------------------------------------------------------------
# The code catalogue


def test_every_schema_code_is_documented() -> None:
    from ivpc.checker import params
    from ivpc.diagnostics import Code

    schema_codes = [v for v in vars(params).values() if isinstance(v, Code)]
    assert len(schema_codes) >= 25 and all(CODES[c.code] is c for c in schema_codes)
    for code in schema_codes:
        assert 1 <= int(code.code[1:]) <= 149
        for section in ("## What it detects", "## Why it matters", "## Example", "## Fix"):
            assert section in code.doc, (code.code, section)


# ---------------------------------------------------------------------------------------------
# Engine entry points over the real parsers


def test_rule_tuples_check_parsed_files() -> None:
    from types import SimpleNamespace

    from ivpc.checker.engine import app_params_rule
    from ivpc.checker.params import BHV_RULES
    from ivpc.grammar.bhv_parser import parse_bhv
    from ivpc.grammar.moos_parser import parse_moos

    bhv, _ = parse_bhv("Behavior = BHV_Waypoint\n{\n  name = w\n  speeed = 2\n  points = $(PTS)\n}\n", path="m.bhv")
    unknown = lambda p: "$(" in p.value  # noqa: E731
    [rule] = BHV_RULES
    [diag] = rule(SimpleNamespace(bhv=bhv, unknown=unknown))
    assert (diag.code, diag.span.line if diag.span else 0) == ("S001", 4)
    moos, _ = parse_moos("ServerHost = localhost\nServerPort = 9000\n\nProcessConfig = uSimMarine\n{\n"
                         "  STRAT_X = 0\n}\n", path="m.moos")
    moos_rule = app_params_rule  # the engine's rule (the config is not used)
    found = sorted((d.code, d.span.line if d.span else 0) for d in moos_rule(moos, None, unknown))
    assert found == [("S100", 6), ("S110", 1)]  # unknown parameter; no Community global


# ---------------------------------------------------------------------------------------------
# The tables themselves, and robustness on any input


def _all_schemas() -> list[object]:
    from ivpc.schemas.apps import APPS, GLOBALS

    return [*BEHAVIOR_SCHEMAS.values(), *APPS, GLOBALS]


def test_every_default_parses_and_no_name_is_claimed_twice() -> None:
    from ivpc.ir.values import Invalid
    from ivpc.schemas import Schema

    for schema in _all_schemas():
        assert isinstance(schema, Schema)
        names = [n.lower() for spec in schema.params for n in spec.all_names]
        assert len(names) == len(set(names)), (schema.name, sorted(n for n in names if names.count(n) > 1))
        for spec in schema.params:
            if spec.default is not None:
                assert not isinstance(spec.kind.parse(spec.default), Invalid), (schema.name, spec.name)


_NAMES = sorted({n for s in BEHAVIOR_SCHEMAS.values() for n in s.known_names()})


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from([*BEHAVIOR_SCHEMAS, "BHV_HeadingChange", "BHV_Nope"]),
    st.lists(st.tuples(st.one_of(st.sampled_from(_NAMES), st.text(min_size=1, max_size=8)),
                       st.text(max_size=25)), max_size=8),
)
def test_checking_never_raises(behavior: str, pairs: list[tuple[str, str]]) -> None:
    span = Span(file="t.bhv", line=1)
    params = [FakeParam(name=n, value=v, span=span, value_span=span) for n, v in pairs]
    for diag in check_behavior_params(behavior, params, span=span):
        assert diag.code in CODES and diag.message
    for name, value in pairs:
        typed, error = parse_behavior_param(behavior, name, value)
        assert typed is None or error is None


def test_updates_posts_apply_good_pairs_and_name_the_bad_ones() -> None:
    from ivpc.schemas.behaviors import parse_behavior_update

    good, bad = parse_behavior_update("BHV_Waypoint", "points = 50,50:60,60 # speed = 1.5 # speed = fast # foo = 1")
    assert [name for name, _ in good] == ["points", "speed"] and good[1][1] == 1.5
    assert len(bad) == 2 and "fast" in bad[0] and "`foo`" in bad[1]
    good, bad = parse_behavior_update("BHV_AvoidCollision", "name=avd_henry#contact=henry")
    assert good == [("name", "avd_henry"), ("contact", "henry")] and bad == []
    assert parse_behavior_update("BHV_Waypoint", "speed 1.5")[1]


def test_unknown_helm_parameter_is_an_error_because_the_helm_goes_malconfig() -> None:
    [diag] = check_app("pHelmIvP", "Domain = course:0:359:360\nSTART_ENAGED = true")
    assert (diag.code, diag.severity) == ("S100", Severity.ERROR)
    assert "MALCONFIG" in diag.message and diag.hint == "did you mean `START_ENGAGED`?"


def _mission(bhv_text: str, moos_text: str) -> tuple[object, object]:
    from ivpc.grammar.bhv_parser import parse_bhv
    from ivpc.grammar.moos_parser import parse_moos

    bhv, _ = parse_bhv(bhv_text, path="m.bhv")
    moos, _ = parse_moos(moos_text, path="m.moos")
    return bhv, moos


_TEMPLATE = """Behavior = BHV_AvoidCollision
{
  name = avd_
  templating = spawn
  updates = CONTACT_INFO
  contact = to-be-set
  pwt_outer_dist = 50
  pwt_inner_dist = 20
COMPLETED
}
"""
_MANAGER = """ServerHost = localhost
ServerPort = 9000
Community = alpha
LatOrigin = 43.8253
LongOrigin = -70.3304

ProcessConfig = pBasicContactMgr
{
  ALERT = var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"
RANGE
}
"""


def test_spawned_contact_behaviors_must_complete_outside_the_alert_range() -> None:
    from types import SimpleNamespace

    from ivpc.checker.params import BHV_RULES

    [rule] = BHV_RULES
    unknown = lambda p: False  # noqa: E731

    def run(completed: str, alert: str) -> list[Diagnostic]:
        bhv, moos = _mission(_TEMPLATE.replace("COMPLETED", completed), _MANAGER.replace("RANGE", alert))
        return [d for d in rule(SimpleNamespace(bhv=bhv, unknown=unknown, context=SimpleNamespace(moos=moos)))]

    assert run("  completed_dist = 75", "  ALERT_RANGE = 55") == []  # Berta, L7440-7456
    [diag] = run("  completed_dist = 50", "  ALERT_RANGE = 55")
    assert (diag.code, diag.span.line if diag.span else 0) == ("S042", 9)
    [default] = run("", "")  # completed_dist 500 against ALERT_RANGE 1000
    assert default.code == "S042" and "500, the default" in default.message
    bhv, _ = _mission(_TEMPLATE.replace("COMPLETED", ""), "")
    assert list(rule(SimpleNamespace(bhv=bhv, unknown=unknown, context=None))) == []


def test_node_reporter_needs_the_datum() -> None:
    from ivpc.checker.engine import app_params_rule
    from ivpc.grammar.moos_parser import parse_moos

    moos_rule = app_params_rule  # the engine's rule (the config is not used)
    base = "ServerHost = localhost\nServerPort = 9000\nCommunity = alpha\n"
    block = "\nProcessConfig = pNodeReporter\n{\n  PLATFORM_TYPE = KAYAK\n}\n"
    moos, _ = parse_moos(base + block, path="alpha.moos")
    assert [d.code for d in moos_rule(moos, None, lambda p: False)] == ["S111"]
    moos, _ = parse_moos(base + "LatOrigin = 43.8\nLongOrigin = -70.3\n" + block, path="alpha.moos")
    assert list(moos_rule(moos, None, lambda p: False)) == []


def test_timer_script_random_variables() -> None:
    good = "RANDVAR = varname=ANG, min=0, max=359, key=at_reset\nRAND_VAR = varname=MAG, min=0.5, max=1.5"
    assert check_app("uTimerScript", good) == []
    assert [d.code for d in check_app("uTimerScript", "RANDVAR = varname=ANG, min=359, max=0")] == ["S018"]
    assert [d.code for d in check_app("uTimerScript", "RANDVAR = varname=ANG, min=0, max=1, key=sometimes")] == ["S013"]
    assert [d.code for d in check_app("uTimerScript", "RANDVAR = EXAMPLE_VAR")] == ["S018"]


def test_settings_the_behavior_overrides() -> None:
    text = "points = 0,0:1,1\nrepeat = 2\nperpetual = false"
    assert codes(check("BHV_Waypoint", text)) == [("S041", 3)]
    assert check("BHV_Waypoint", text.replace("repeat = 2", "repeat = 0")) == []
    assert codes(check("BHV_Waypoint", text.replace("repeat = 2", "repeat = forever"))) == [("S041", 3)]
    keep = "station_pt = 100,250\ncenter_activate = true"
    assert codes(check("BHV_StationKeep", keep)) == [("S041", 1)]
    assert check("BHV_StationKeep", keep + "\nupdates = STATION_UPDATES") == []  # on-demand use, L5458-5506


_ANTLER = "ProcessConfig = ANTLER\n{\n  Run = MOOSDB @ NewConsole = false\n{runs}}\n"
_HELM = "\nProcessConfig = pHelmIvP\n{\n  behaviors = a.bhv\n  domain = course:0:359:360\n}\n"


def _mission_globals(globals_text: str, runs: tuple[str, ...], blocks: str = "") -> list[tuple[str, str]]:
    from ivpc.checker.params import check_mission_globals
    from ivpc.grammar.moos_parser import parse_moos

    antler = _ANTLER.replace("{runs}", "".join(f"  Run = {r} @ NewConsole = false\n" for r in runs))
    moos, _ = parse_moos(globals_text + "\n" + antler + blocks, path="m.moos")
    return [(d.code, d.severity.value) for d in check_mission_globals(moos, require=True)]


def test_server_host_and_port_default_silently_like_every_moos_app() -> None:
    # Today's CMOOSApp uses LOCALHOST and 9000 when the mission file does not say: nothing to report.
    datum = "LatOrigin = 43.8\nLongOrigin = -70.3\n"
    assert _mission_globals("Community = alpha\n" + datum, ("pHelmIvP", "uSimMarine"), _HELM) == []
    # A port out of range is still wrong where it is given.
    assert [d.code for d in check_globals(block("ServerPort = 0", "a.moos"), span=None)] == ["S014"]


def test_community_is_needed_where_an_app_needs_it() -> None:
    datum = "LatOrigin = 43.8\nLongOrigin = -70.3\n"
    # pHelmIvP comes up MALCONFIG without it: an error.
    assert _mission_globals(datum, ("pHelmIvP", "uSimMarine"), _HELM) == [("S110", "error")]
    # Other apps report a config warning and run.
    assert _mission_globals(datum, ("uSimMarine", "pNodeReporter")) == [("S110", "warning")]
    # A MOOSDB alone needs no name (it calls itself "#1").
    assert _mission_globals(datum, ()) == []


def test_the_helm_refuses_a_mission_without_its_datum() -> None:
    found = _mission_globals("Community = alpha\n", ("pHelmIvP",), _HELM)
    assert found == [("S111", "error")]
    # Without a helm, pNodeReporter only loses LAT/LON: a warning.
    reporter = "\nProcessConfig = pNodeReporter\n{\n  platform_type = kayak\n}\n"
    assert _mission_globals("Community = alpha\n", ("pNodeReporter",), reporter) == [("S111", "warning")]


def test_an_empty_app_parameter_is_dropped_by_moos_not_a_bad_value() -> None:
    # m4_dingo's pNodeReporter has `CommsTick =`: MOOS drops the line and the app runs (P008 says so).
    from ivpc.checker.engine import app_params_rule
    from ivpc.grammar.moos_parser import parse_moos

    moos_rule = app_params_rule  # the engine's rule (the config is not used)
    text = ("Community = alpha\nLatOrigin = 43.8\nLongOrigin = -70.3\n\nProcessConfig = pNodeReporter\n{\n"
            "  CommsTick =\n  AppTick = fast\n}\n")
    moos, parse_diags = parse_moos(text, path="m.moos")
    assert [d.code for d in parse_diags] == ["P008"]
    found = [(d.code, d.span.line if d.span else 0) for d in moos_rule(moos, None, lambda p: False)]
    assert found == [("S010", 8)]  # the bad value beside it still fires
