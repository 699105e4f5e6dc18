"""Every numeric behavior parameter with a boundary, at the boundary, just inside and just outside.

BOUNDS is the audit of today's `setParam` code in table form (moos-ivp ivp/src/lib_behaviors*/:
`setNonNegDoubleOnString` is `>= 0`, `setPosDoubleOnString` `> 0`, `vclip(v, 0, 100)` a clip,
`setDoubleStrictRngOnString(v, 0, 100)` a refused range, ...). The tests hold three things to it:
the schema tables declare exactly these boundaries; `ivpc check` refuses (an error on the line),
clips (a warning, and the runtime gets the clipped value) or accepts exactly as the table says; and
wherever the real helm's verdicts (shared/helm-accept) probed a plain number of one of these
parameters, the table says what the real helm did.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest
from conftest import shared_path

from ivpc.checker.params import check_behavior_params
from ivpc.diagnostics import Diagnostic, Severity
from ivpc.grammar.bhv_parser import parse_bhv
from ivpc.ir.values import NumberRange
from ivpc.schemas.behaviors import BEHAVIOR_SCHEMAS, CONTACT, CONTACT_BEHAVIORS, GENERAL, parse_behavior_param
from ivpc.schemas.kinds import HelmNumber

# (behavior, parameter, rule): `>= 0`, `> 0`, `[1, 99]`, `(0, 1]` are refused outside; `clip ...` clipped.
# "general" and "contact" rows hold for every behavior / every contact behavior.
BOUNDS: tuple[tuple[str, str, str], ...] = (
    ("general", "priority", ">= 0"),
    ("contact", "time_on_leg", ">= 0"),
    ("BHV_Waypoint", "speed", ">= 0"),
    ("BHV_Waypoint", "speed_alt", ">= 0"),
    ("BHV_Waypoint", "capture_radius", "> 0"),
    ("BHV_Waypoint", "slip_radius", ">= 0"),
    ("BHV_Waypoint", "lead_damper", "> 0"),
    ("BHV_Waypoint", "crs_spd_zaic_ratio", "[1, 99]"),
    ("BHV_Waypoint", "repeat", ">= 0"),
    ("BHV_Waypoint", "currix", ">= 0"),
    ("BHV_OpRegion", "max_time", ">= 0"),
    ("BHV_OpRegion", "max_depth", ">= 0"),
    ("BHV_OpRegion", "min_altitude", ">= 0"),
    ("BHV_OpRegion", "trigger_entry_time", ">= 0"),
    ("BHV_OpRegion", "trigger_exit_time", ">= 0"),
    ("BHV_Loiter", "speed", ">= 0"),
    ("BHV_Loiter", "capture_radius", ">= 0"),
    ("BHV_Loiter", "slip_radius", ">= 0"),
    ("BHV_Loiter", "acquire_dist", ">= 0"),
    ("BHV_Loiter", "slingshot", ">= 0"),
    ("BHV_Loiter", "patience", "[1, 99]"),
    ("BHV_PeriodicSpeed", "period_busy", "> 0"),
    ("BHV_PeriodicSpeed", "period_lazy", "> 0"),
    ("BHV_PeriodicSpeed", "period_speed", ">= 0"),
    ("BHV_PeriodicSpeed", "peakwidth", ">= 0"),
    ("BHV_PeriodicSpeed", "basewidth", ">= 0"),
    ("BHV_PeriodicSpeed", "summit_delta", ">= 0"),
    ("BHV_PeriodicSurface", "period", "> 0"),
    ("BHV_PeriodicSurface", "max_time_at_surface", ">= 0"),
    ("BHV_PeriodicSurface", "ascent_speed", ">= 0"),
    ("BHV_PeriodicSurface", "zero_speed_depth", ">= 0"),
    *((kind, summit, "clip >= 0") for kind, summit in (
        ("BHV_ConstantDepth", "depth"), ("BHV_ConstantSpeed", "speed"))),
    *((kind, width, "clip >= 0") for kind in ("BHV_ConstantDepth", "BHV_ConstantHeading", "BHV_ConstantSpeed")
      for width in ("peakwidth", "basewidth")),
    *((kind, "summitdelta", "clip [0, 100]") for kind in ("BHV_ConstantDepth", "BHV_ConstantHeading",
                                                         "BHV_ConstantSpeed")),
    ("BHV_GoToDepth", "capture_delta", ">= 0"),
    ("BHV_GoToDepth", "repeat", ">= 0"),
    ("BHV_MemoryTurnLimit", "memory_time", ">= 0"),
    ("BHV_MemoryTurnLimit", "turn_range", "[0, 180]"),
    ("BHV_StationKeep", "inner_radius", "> 0"),
    ("BHV_StationKeep", "outer_radius", "> 0"),
    ("BHV_StationKeep", "outer_speed", "> 0"),
    ("BHV_StationKeep", "transit_speed", "> 0"),
    ("BHV_StationKeep", "hibernation_radius", "> 0"),
    ("BHV_StationKeep", "swing_time", "clip [0, 60]"),
    ("BHV_BearingLine", "line_pct", "clip [0, 100]"),
    *(("BHV_AvoidCollision", n, ">= 0") for n in (
        "pwt_outer_dist", "pwt_inner_dist", "completed_dist", "min_util_cpa_dist", "max_util_cpa_dist",
        "pcheck_thresh", "roc_max_dampen", "roc_max_heighten")),
    ("BHV_AvoidCollision", "collision_depth", "> 0"),
    ("BHV_CutRange", "giveup_range", ">= 0"),
    ("BHV_CutRange", "patience", "[0, 100]"),
    ("BHV_CutRange", "max_patience", "[0, 100]"),
    ("BHV_CutRange", "pwt_outer_dist", ">= 0"),
    ("BHV_CutRange", "pwt_inner_dist", ">= 0"),
    *(("BHV_Shadow", n, ">= 0") for n in (
        "pwt_outer_dist", "heading_peakwidth", "heading_basewidth", "speed_peakwidth", "speed_basewidth")),
    *(("BHV_Trail", n, ">= 0") for n in ("trail_range", "radius", "nm_radius", "pwt_outer_dist")),
    ("BHV_Trail", "mod_trail_range_pct", "> 0"),
    # Today's behaviors outside the manual. BHV_LegRun: setDoubleRngOnString(speed, 0, max),
    # setDoubleStrictRngOnString for the mid percentages, setDoubleClipRngOnString(patience, 1, 99);
    # WaypointEngineX refuses negative radii and (setNonNegDoubleOnString) lead values; LegRun refuses
    # radii and lengths <= 0 and extensions < 0, clips biases into [-100, 100] and the point gap to 0.5.
    *(("BHV_LegRun", n, ">= 0") for n in ("speed", "capture_radius", "slip_radius", "lead", "lead_damper",
                                           "turn1_ext", "turn2_ext", "turn_ext")),
    *(("BHV_LegRun", n, "> 0") for n in ("leg_len", "turn1_rad", "turn2_rad", "turn_rad", "turn_rad_min")),
    *(("BHV_LegRun", n, "[0, 100]") for n in ("mid_leg_pct", "mid_turn_pct")),
    ("BHV_LegRun", "patience", "clip [1, 99]"),
    *(("BHV_LegRun", n, "clip [-100, 100]") for n in ("turn1_bias", "turn2_bias", "turn_bias")),
    ("BHV_LegRun", "turn_pt_gap", "clip >= 0.5"),
    # BHV_ZigZag: setNonNegDoubleOnString, setPosDoubleOnString, setUIntOnString; the angles in [1, 75],
    # max_zig_zags >= 1. BHV_FixedTurn: setNonNegDoubleOnString, setPosDoubleOnString.
    *(("BHV_ZigZag", n, ">= 0") for n in ("speed", "hdg_thresh", "max_zig_legs")),
    ("BHV_ZigZag", "max_stem_odo", "> 0"),
    *(("BHV_ZigZag", n, "[1, 75]") for n in ("zig_angle", "delta_heading")),
    ("BHV_ZigZag", "max_zig_zags", ">= 1"),
    *(("BHV_FixedTurn", n, ">= 0") for n in ("fix_turn", "speed")),
    ("BHV_FixedTurn", "stale_nav_thresh", "> 0"),
    # Issue 13, obstacles and limits (BHV_AvoidObstacleV24 / lib_dep_behaviors: non_neg_number and
    # ObShipModel's "cannot be a negative number"; MaxDepth/MaxSpeed vclip_min; OpRegionV24
    # setNonNegDouble/setPosDouble; MinAltitudeX and OpRegionRecover's own `dval < 0` refusals).
    ("BHV_AvoidObstacleV24", "allowable_ttc", ">= 0"),
    ("BHV_AvoidObstacleV24", "min_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleV24", "max_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleV24", "pwt_inner_dist", ">= 0"),
    ("BHV_AvoidObstacleV24", "pwt_outer_dist", ">= 0"),
    ("BHV_AvoidObstacleV24", "completed_dist", ">= 0"),
    ("BHV_AvoidObstacleV21", "allowable_ttc", ">= 0"),
    ("BHV_AvoidObstacleV21", "min_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleV21", "max_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleV21", "pwt_inner_dist", ">= 0"),
    ("BHV_AvoidObstacleV21", "pwt_outer_dist", ">= 0"),
    ("BHV_AvoidObstacleV21", "completed_dist", ">= 0"),
    ("BHV_AvoidObstacleX", "allowable_ttc", ">= 0"),
    ("BHV_AvoidObstacleX", "min_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleX", "max_util_cpa_dist", ">= 0"),
    ("BHV_AvoidObstacleX", "pwt_inner_dist", ">= 0"),
    ("BHV_AvoidObstacleX", "pwt_outer_dist", ">= 0"),
    ("BHV_AvoidObstacleX", "completed_dist", ">= 0"),
    ("BHV_AvoidObstacle", "allowable_ttc", ">= 0"),
    ("BHV_AvoidObstacle", "buffer_dist", ">= 0"),
    ("BHV_AvoidObstacle", "pwt_inner_dist", ">= 0"),
    ("BHV_AvoidObstacle", "pwt_outer_dist", ">= 0"),
    ("BHV_AvoidObstacle", "completed_dist", ">= 0"),
    ("BHV_MaxDepth", "max_depth", "clip >= 0"),
    ("BHV_MaxDepth", "basewidth", "clip >= 0"),
    ("BHV_MaxSpeed", "max_speed", "clip >= 0"),
    ("BHV_MaxSpeed", "basewidth", "clip >= 0"),
    ("BHV_MinAltitudeX", "min_altitude", ">= 0"),
    ("BHV_OpRegionRecover", "buffer_dist", ">= 0"),
    ("BHV_OpRegionRecover", "trigger_entry_time", ">= 0"),
    ("BHV_OpRegionRecover", "trigger_exit_time", ">= 0"),
    ("BHV_OpRegionV24", "save_dist", ">= 0"),
    ("BHV_OpRegionV24", "halt_dist", ">= 0"),
    ("BHV_OpRegionV24", "max_depth", ">= 0"),
    ("BHV_OpRegionV24", "min_altitude", ">= 0"),
    ("BHV_OpRegionV24", "max_time", ">= 0"),
    ("BHV_OpRegionV24", "trigger_entry_time", ">= 0"),
    ("BHV_OpRegionV24", "trigger_exit_time", ">= 0"),
    ("BHV_OpRegionV24", "recover_spd", "> 0"),
    *((f"BHV_AvdColregs{v}", n, ">= 0") for v in ("V17", "V19", "V22") for n in (
        "pwt_outer_dist", "pwt_inner_dist", "min_util_cpa_dist", "max_util_cpa_dist", "completed_dist",
        "turn_radius")),
    *((f"BHV_AvdColregs{v}", n, ">= 0") for v in ("V19", "V22") for n in ("giveway_bow_dist", "pcheck_thresh")),
    ("BHV_AvdColregsV22", "eval_tol", "[5, 300]"),
    *(("BHV_Convoy", n, ">= 0") for n in ("radius", "nm_radius")),
    *(("BHV_Convoy", n, "> 0") for n in ("max_mark_range", "inter_mark_range", "cruise_speed", "spd_max",
                                         "rng_estop", "rng_tgating", "rng_lagging")),
    ("BHV_Convoy", "spd_slower", "(0, 1]"),  # setPosDoubleOnString, then refused above 1
    ("BHV_Convoy", "spd_faster", "[1, 3]"),
    *(("BHV_AbortToPoint", n, "> 0") for n in ("speed", "radius", "nm_radius")),
    ("BHV_PModelView", "vertex_size", ">= 0"),
)


@dataclass(frozen=True)
class Rule:
    allowed: NumberRange
    clip: bool

    @staticmethod
    def of(text: str) -> Rule:
        clip = text.startswith("clip ")
        body = text.removeprefix("clip ")
        if body[0] in "[(":
            low, high = (float(x) for x in body.strip("[]()").split(","))
            return Rule(NumberRange(low, high, low_inclusive=body[0] == "[", high_inclusive=body[-1] == "]"), clip)
        op, bound = body.split()
        return Rule(NumberRange(low=float(bound), low_inclusive=op == ">="), clip)


def _where(owner: str) -> str:
    """A behavior the row can be checked on: one that takes the parameter."""
    return {"general": "BHV_ConstantSpeed", "contact": "BHV_AvoidCollision"}.get(owner, owner)


def _owners(behavior: str) -> list[str]:
    return [owner for owner in ("general", "contact") if owner == "general" or behavior in CONTACT_BEHAVIORS]


def _declared() -> set[tuple[str, str, str]]:
    """The (owner, parameter, rule) the schema tables declare for HelmNumber kinds with a bound."""
    found: set[tuple[str, str, str]] = set()
    shared = {("general", s.name): s for s in GENERAL} | {("contact", s.name): s for s in CONTACT}
    for (owner, name), spec in shared.items():
        if isinstance(spec.kind, HelmNumber) and (spec.kind.allowed or spec.kind.clip):
            found.add((owner, name, _rule_text(spec.kind)))
    shared_names = {name for _, name in shared}
    for kind, schema in BEHAVIOR_SCHEMAS.items():
        for spec in schema.params:
            if spec.name in shared_names or not isinstance(spec.kind, HelmNumber):
                continue
            if spec.kind.allowed or spec.kind.clip:
                found.add((kind, spec.name, _rule_text(spec.kind)))
    return found


def _rule_text(kind: HelmNumber) -> str:
    bound = kind.clip or kind.allowed
    assert bound is not None
    prefix = "clip " if kind.clip else ""
    if bound.high is not None:
        assert bound.low is not None
        opening, closing = "[" if bound.low_inclusive else "(", "]" if bound.high_inclusive else ")"
        return f"{prefix}{opening}{bound.low:g}, {bound.high:g}{closing}"
    return f"{prefix}{'>=' if bound.low_inclusive else '>'} {bound.low:g}"


def test_the_schemas_declare_exactly_the_audited_boundaries() -> None:
    assert _declared() == set(BOUNDS)


def _check(behavior: str, line: str) -> tuple[list[Diagnostic], int]:
    text = f"Behavior = {behavior}\n{{\n  name = tst\n  {line}\n}}\n"
    bhv, _ = parse_bhv(text, path="t.bhv")
    [block] = bhv.behaviors
    return check_behavior_params(behavior, block.params, span=block.span), 4


def _probes(rule: Rule, step: float) -> list[tuple[float, str]]:
    """(value, what the helm does: ok / refuse / clip) at, inside and outside each end."""
    out: list[tuple[float, str]] = []
    outside = "clip" if rule.clip else "refuse"
    ends = [(rule.allowed.low, rule.allowed.low_inclusive, -1.0), (rule.allowed.high, rule.allowed.high_inclusive, 1.0)]
    for bound, inclusive, away in ends:
        if bound is None:
            continue
        out.append((bound, "ok" if inclusive else outside))
        out.append((bound - away * step, "ok"))
        out.append((bound + away * step, outside))
    return out


def _text(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


@pytest.mark.parametrize("owner,param,rule_text", BOUNDS, ids=[f"{o}-{p}" for o, p, _ in BOUNDS])
def test_value_at_inside_and_outside_the_boundary(owner: str, param: str, rule_text: str) -> None:
    behavior = _where(owner)
    rule = Rule.of(rule_text)
    spec = BEHAVIOR_SCHEMAS[behavior].lookup(param)
    assert spec is not None and isinstance(spec.kind, HelmNumber)
    step = 1.0 if spec.kind.integer else 0.5
    for value, expected in _probes(rule, step):
        diags, line = _check(behavior, f"{param} = {_text(value)}")
        here = [d for d in diags if d.span is not None and d.span.line == line]
        errors = [d for d in here if d.severity is Severity.ERROR]
        warnings = [d for d in here if d.severity is Severity.WARNING and d.code == "S014"]
        typed, problem = parse_behavior_param(behavior, param, _text(value))
        shown = f"{behavior} {param} = {_text(value)}: expected {expected}, got {[str(d) for d in here]}"
        if expected == "refuse":
            assert [d.code for d in errors] == ["S014"], shown
            assert problem is not None, shown
        elif expected == "clip":
            assert not errors and warnings, shown
            low, high = rule.allowed.low, rule.allowed.high
            assert typed == (low if low is not None and value < low else high), shown
        else:
            assert not errors and not warnings, shown
            assert problem is None and typed == value, shown


def _cross_parameter(behavior: str, param: str, case: dict[str, object]) -> bool:
    """A probe whose baseline sets the other parameter of an order rule with `param` (AvoidObstacleV24's
    pwt_inner_dist above pwt_outer_dist): a verdict on the pair, which test_helm_accept compares."""
    baseline = case.get("baseline")
    names = set(baseline) if isinstance(baseline, dict) else set()
    return any(param in c.later_of and names & (set(c.later_of) - {param})
               for c in BEHAVIOR_SCHEMAS[behavior].constraints)


def test_the_boundaries_agree_with_the_real_helm() -> None:
    """Every plain-number probe of shared/helm-accept on a bounded parameter: the table's verdict
    (refused or not) is the real helm's."""
    cases = [json.loads(line) for line in shared_path("helm-accept", "cases.jsonl").read_text().splitlines()
             if line.strip()]
    rules = {(owner, param): Rule.of(text) for owner, param, text in BOUNDS}
    compared = 0
    for case in cases:
        behavior, value = case["behavior"], case["value"]
        if behavior not in BEHAVIOR_SCHEMAS or value is None:
            continue
        spec = BEHAVIOR_SCHEMAS[behavior].lookup(case["param"])
        owners = [behavior, *_owners(behavior)]
        rule = next((rules[(o, spec.name)] for o in owners if spec is not None and (o, spec.name) in rules), None)
        try:
            number = float(value)
        except ValueError:
            continue
        if rule is None or "e" in value.lower() or _cross_parameter(behavior, spec.name if spec else "", case):
            continue
        refused = not rule.clip and not rule.allowed.contains(number)
        assert refused == (case["verdict"] == "malconfig"), (case["id"], behavior, case["param"], value)
        compared += 1
    assert compared >= 60


def test_timer_status_suffix_empty_is_an_error() -> None:
    """`status_suffix =` makes today's helm abort at start (it reads the first character of the
    empty value; shared/helm-accept README); a suffix with white space is refused (MALCONFIG)."""
    for value, code in (("", "S025"), ("A B", "S016")):
        diags, line = _check("BHV_Timer", f"status_suffix = {value}")
        assert [d.code for d in diags if d.severity is Severity.ERROR and d.span and d.span.line == line] == [code]
    assert _check("BHV_Timer", "status_suffix = alpha")[0] == []


# Boundaries inside list and pair values (IvPContactBehavior decay, BHV_Waypoint setEndSpeed,
# BHV_PeriodicSurface acomms_mark_variable, IvPBehavior nostarve, BHV_GoToDepth depth levels):
# (behavior, line, refused?) at, just inside and just outside each boundary.
LIST_BOUNDS: tuple[tuple[str, str, bool], ...] = (
    ("BHV_AvoidCollision", "decay = 0,0", False),
    ("BHV_AvoidCollision", "decay = 0.5,1", False),
    ("BHV_AvoidCollision", "decay = -0.5,1", True),
    ("BHV_AvoidCollision", "decay = 5,5", False),
    ("BHV_AvoidCollision", "decay = 5,5.5", False),
    ("BHV_AvoidCollision", "decay = 5,4.5", True),
    ("BHV_Waypoint", "end_spd = slow_dist=5,stop_dist=5", False),
    ("BHV_Waypoint", "end_spd = slow_dist=5,stop_dist=4.5", False),
    ("BHV_Waypoint", "end_spd = slow_dist=5,stop_dist=5.5", True),
    ("BHV_Waypoint", "end_spd = slow_dist=5,stop_dist=0", False),
    ("BHV_Waypoint", "end_spd = slow_dist=5,stop_dist=-0.5", True),
    ("BHV_Waypoint", "end_spd = slow_dist=0,stop_dist=0", True),
    ("BHV_Waypoint", "end_spd = slow_dist=0.5,stop_dist=0", False),
    ("BHV_PeriodicSurface", "acomms_mark_variable = MARK,0,10", True),
    ("BHV_PeriodicSurface", "acomms_mark_variable = MARK,0.5,10", False),
    ("BHV_PeriodicSurface", "acomms_mark_variable = MARK,5,5", False),
    ("BHV_PeriodicSurface", "acomms_mark_variable = MARK,5,5.5", False),
    ("BHV_PeriodicSurface", "acomms_mark_variable = MARK,5,4.5", True),
    ("BHV_ConstantSpeed", "nostarve = NAV_X,0", True),
    ("BHV_ConstantSpeed", "nostarve = NAV_X,0.5", False),
    ("BHV_ConstantSpeed", "nostarve = NAV_X,-0.5", True),
    ("BHV_GoToDepth", "depth = 0,0", False),
    ("BHV_GoToDepth", "depth = 0.5,0.5", False),
    ("BHV_GoToDepth", "depth = -0.5,10", True),
    ("BHV_GoToDepth", "depth = 10,-0.5", True),
)


@pytest.mark.parametrize("behavior,line,refused", LIST_BOUNDS, ids=[f"{b}-{line}" for b, line, _ in LIST_BOUNDS])
def test_boundaries_inside_list_values(behavior: str, line: str, refused: bool) -> None:
    diags, number = _check(behavior, line)
    errors = [d for d in diags if d.severity is Severity.ERROR and d.span is not None and d.span.line == number]
    assert bool(errors) == refused, [str(d) for d in diags]
    name, _, value = line.partition("=")
    assert (parse_behavior_param(behavior, name.strip(), value)[1] is not None) == refused
