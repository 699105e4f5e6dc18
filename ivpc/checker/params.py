"""Schema rules: behavior parameters, app parameters and MOOS globals against the schema tables.

Codes S001-S149. Each parameter value is parsed by its schema kind (ivpc.schemas); a value
that does not parse becomes a diagnostic whose code names the kind of defect. `condition` values
are left to the logic rules. A value that still holds an unexpanded nsplug macro (the caller's
`unknown_values`) is never a type error.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar

from ivpc.diagnostics import Code, Diagnostic, Related, Severity
from ivpc.grammar.nsplug_macros import has_macro_syntax
from ivpc.ir.models import BehaviorFile, MoosFile, Param
from ivpc.ir.span import Span
from ivpc.ir.values import Parsed, closest
from ivpc.schemas import Line, ParamSpec, Problem, Schema
from ivpc.schemas.apps import APP_SCHEMAS, GLOBALS
from ivpc.schemas.behaviors import (
    BEHAVIOR_SCHEMAS,
    KNOWN_UNMODELLED,
    behavior_schema,
    installed_plugins,
    parse_behavior_param,
)
from ivpc.schemas.bhv.avoid_obstacle import DEPRECATED_KINDS, DEPRECATION_FLAG, deprecation_lines
from ivpc.schemas.kinds import FileRef, Templating

__all__ = [
    "BHV_RULES", "ParamLike", "check_app_params", "check_behavior_params", "check_globals",
    "check_mission_globals", "is_fragment", "launched_apps",
    "parse_behavior_param",
]


# One `name = value` line with spans of the line and the value (ivpc.ir.models.Param matches it).
ParamLike = Line

ParamT = TypeVar("ParamT", bound=ParamLike)


def _no_unknowns(_p: ParamLike) -> bool:
    return False


# ---------------------------------------------------------------------------------------------
# Codes

def _doc(detects: str, matters: str, example: str, fix: str) -> str:
    return (f"## What it detects\n{detects}\n\n## Why it matters\n{matters}\n\n"
            f"## Example\n```\n{example}\n```\n\n## Fix\n{fix}\n")


S001 = Code("S001", Severity.ERROR, "unknown behavior parameter", _doc(
    "A parameter name that the behavior type does not accept (names are case-insensitive), including names "
    "of the 2009 manual that today's helm refuses (`period_length`, `depths`, `max_range`): the hint names "
    "today's spelling.",
    "The helm refuses to launch when any behavior line is rejected (seed L4090-4092); at run time an "
    "`updates` post with it is ignored with a BHV_WARNING.",
    "Behavior = BHV_Loiter\n{\n  aquire_dist = 25   // S001: did you mean `acquire_dist`?\n}",
    "Use the spelling the did-you-mean suggests, or remove the line."))
S002 = Code("S002", Severity.INFO, "behavior type not modelled by the runtime", _doc(
    "A behavior type of today's MOOS-IvP that the manual does not describe, so ivpc does not check its "
    "parameters.",
    "Its parameters are passed through unchecked; mistakes in them are found only when the helm starts.",
    "Behavior = BHV_AvoidObstacleV21   // S002",
    "Nothing to fix; check the behavior's parameters against its own documentation."))
S003 = Code("S003", Severity.ERROR, "behavior type in the wrong case", _doc(
    "A behavior type that matches a known type only when case is ignored.",
    "The helm looks types up case-sensitively; `BHV_waypoint` is not found and the helm does not start.",
    "Behavior = BHV_waypoint   // S003: did you mean `BHV_Waypoint`?",
    "Spell the type exactly as listed."))
S004 = Code("S004", Severity.WARNING, "unknown behavior type", _doc(
    "A behavior type that is neither in the manual, nor in today's helm, nor declared by an installed ivpc "
    "plugin (an error when it is close to a known type, which suggests a typo).",
    "The real helm can only load it from a dynamic behavior library (IVP_BEHAVIOR_DIRS), otherwise it fails to "
    "start; ivpc neither checks its parameters nor runs it (`ivpc run` refuses the mission, R001).",
    "Behavior = BHV_Waypiont   // S004: did you mean `BHV_Waypoint`?",
    "Fix the spelling. A behavior of your own (a lab's C++ behavior) becomes known to ivpc through a plugin: a "
    "Python package that declares its schema and runtime class under the entry-point group `ivpc.behaviors` "
    "(docs/plugins.md)."))
S007 = Code("S007", Severity.ERROR, "behavior plugin not usable", _doc(
    "A behavior type declared by an installed ivpc plugin (entry-point group `ivpc.behaviors`) whose plugin "
    "could not be used: its code failed to import, its entry point gives something other than a "
    "`BehaviorPlugin`, its schema is named differently, two plugins declare the type, or it would replace a "
    "built-in behavior.",
    "ivpc cannot check the block's parameters nor run the behavior; the message says what went wrong.",
    "Behavior = BHV_Pulse   // S007: the plugin `pulse:PLUGIN` for BHV_Pulse failed to load: ImportError: ...",
    "Fix the plugin package (docs/plugins.md), or uninstall it."))
S008 = Code("S008", Severity.ERROR, "behavior type no longer supported", _doc(
    "A behavior type that today's helm still contains but refuses unless the block says "
    "`i_understand_this_behavior_is_deprecated = true`: BHV_AvoidObstacle, BHV_AvoidObstacleV21 and "
    "BHV_AvoidObstacleX.",
    "The helm lists \"<type> is no longer supported\" among its configuration warnings and goes MALCONFIG: it "
    "does not drive. With the flag it runs the old behavior at your own risk.",
    "Behavior = BHV_AvoidObstacle   // S008: no longer supported\n{\n  buffer_dist = 5\n}",
    "Move to BHV_AvoidObstacleV24 (its buffer is min_util_cpa_dist / max_util_cpa_dist), or add "
    "`i_understand_this_behavior_is_deprecated = true` to keep the old behavior."))
S005 = Code("S005", Severity.WARNING, "deprecated parameter name", _doc(
    "An old spelling of a parameter that today's helm still accepts but its source marks deprecated, such as "
    "`zaic_peakwidth` for `peakwidth`. (Old names today's helm refuses, such as `period_length`, are S001.)",
    "Old names are kept for compatibility and may go in a later release of the helm.",
    "Behavior = BHV_PeriodicSpeed\n{\n  zaic_peakwidth = 0.3   // S005: use `peakwidth`\n}",
    "Use the canonical name given in the message."))
S006 = Code("S006", Severity.WARNING, "parameter set twice", _doc(
    "A single-valued parameter set more than once in one block.",
    "Only the last line takes effect; the earlier ones are silently overwritten.",
    "speed = 2.0\nspeed = 1.0   // S006: only 1.0 is used",
    "Delete the line that should not apply."))
S010 = Code("S010", Severity.ERROR, "value is not a number", _doc(
    "A numeric parameter whose value is not a number as today's helm reads numbers (`isNumber`: plain "
    "decimals, no exponent, no unit). A warning where the behavior reads the text with C atof instead "
    "(`slip_radius = abc` is read as 0) and the value it gets is allowed.",
    "The helm rejects it (it must not silently read it as 0, seed L3608-3647) and does not start; where it "
    "reads it with atof it runs with a value the file does not say.",
    "speed = fast   // S010",
    "Write a plain number such as 2.5."))
S011 = Code("S011", Severity.ERROR, "value is not an integer", _doc(
    "An integer parameter whose value is not a whole number.",
    "The value is rejected.",
    "repeat = 1.5   // S011",
    "Write a whole number."))
S012 = Code("S012", Severity.ERROR, "value is not a boolean", _doc(
    "A boolean parameter whose value is not true/false (on/off, yes/no; `1` is not a boolean to the helm). A "
    "warning for `toggle` (it flips the current value), for `perpetual` (read as false unless it is `true`) and "
    "for the parameters whose bad value today's helm ignores (Waypoint `use_alt_speed`).",
    "The value is rejected, or read as false when the user meant something else.",
    "center_activate = ture   // S012: did you mean `true`?",
    "Write true or false."))
S013 = Code("S013", Severity.ERROR, "value not allowed", _doc(
    "A parameter whose value must be one of a few words and is not.",
    "The behavior or app rejects the line.",
    "order = backwards   // S013: allowed normal, reverse, toggle",
    "Use one of the listed values."))
S014 = Code("S014", Severity.ERROR, "value out of range", _doc(
    "A number outside the range the parameter allows (a warning when the tool clips it into range, e.g. "
    "ConstantDepth `depth = -5` is clipped to 0).",
    "The value is rejected, or silently changed.",
    "turn_range = 270   // S014: allowed [0, 180]",
    "Use a value inside the range given in the message."))
S015 = Code("S015", Severity.ERROR, "malformed flag", _doc(
    "A flag (runflag, endflag, ...) or `duration_reset` that is not `VAR=value` as today's helm reads it: an "
    "empty variable or value, the manual's `VAR, value` comma form, an `[if]` condition that does not parse, "
    "a contact `cnflag` without its range or event tag.",
    "Today's helm rejects the line and goes MALCONFIG.",
    "endflag = RETURN   // S015: no `=value`",
    "Write `endflag = RETURN = true`."))
S016 = Code("S016", Severity.ERROR, "invalid variable name", _doc(
    "A MOOS variable name that contains whitespace, `=`, `,` or `#`.",
    "No process can post or subscribe to it as written; for `updates` the helm silently turns spawning off.",
    "updates = LOITER UPDATES   // S016",
    "Use one word, e.g. LOITER_UPDATES."))
S017 = Code("S017", Severity.ERROR, "malformed duration", _doc(
    "A `duration` that is neither seconds >= 0 nor `no-time-limit`.",
    "The behavior is rejected.",
    "duration = forever   // S017",
    "Write a number of seconds or `no-time-limit`."))
S018 = Code("S018", Severity.ERROR, "malformed list", _doc(
    "A list or pair value (decay `start,end`, nostarve, post_mapping, depth levels, key=value hints) that "
    "does not have the required shape, or a pair whose first value exceeds the second.",
    "The line is rejected, or the behavior works over an empty interval.",
    "decay = 30,15   // S018: start is after end",
    "Follow the shape given in the message."))
S019 = Code("S019", Severity.ERROR, "malformed point", _doc(
    "A point value that is not `x,y` or `x=..,y=..`.",
    "The behavior is rejected.",
    "station_pt = 100;250   // S019",
    "Write `station_pt = 100,250`."))
S020 = Code("S020", Severity.ERROR, "malformed segment list", _doc(
    "A waypoint list (plain, `pts={...}` or `format=lawnmower`) that does not parse.",
    "The behavior is rejected at startup; in an `updates` post the change is discarded with a warning "
    "(seed L4280-4283).",
    "points = 0,0:abc,0   // S020",
    "Write vertices as `x,y` pairs separated by `:`."))
S021 = Code("S021", Severity.ERROR, "malformed polygon", _doc(
    "A polygon value (plain, `pts={...}`, radial or ellipse) that does not parse or has fewer than 3 vertices.",
    "The behavior is not created and the helm does not start.",
    "polygon = pts={0,0:100,0}   // S021: 2 vertices",
    "Give at least three vertices, or fix the pattern's fields."))
S022 = Code("S022", Severity.ERROR, "polygon is not convex", _doc(
    "A polygon whose vertices do not form a convex shape (including self-crossing vertex orders).",
    "Loiter, OpRegion and the contact filters accept convex polygons only; a concave one fails "
    "initialisation (seed L4501-4504).",
    "polygon = 0,0:100,0:50,50:100,100:0,100   // S022",
    "Reorder the vertices around the boundary, or use a convex region."))
S024 = Code("S024", Severity.WARNING, "templating-ignored", _doc(
    "A `templating` value other than exactly clone, spawn or disallow.",
    "Today's helm silently ignores it (the value is case-sensitive), so templating stays off and no "
    "behavior is ever spawned.",
    "templating = Spawn   // S024",
    "Write `templating = spawn`."),
    removed="the .bhv parser checks `templating` for every behavior type (P066), so the schema rule "
            "reported the same line twice (retired with the move of the schemas to ivpc/schemas).")
S025 = Code("S025", Severity.ERROR, "malformed value", _doc(
    "A value the parameter's kind does not accept, not covered by a more specific code (for example an "
    "empty value).",
    "The line is rejected.",
    "contact =   // S025",
    "Give a value of the kind named in the message."))
S030 = Code("S030", Severity.ERROR, "mandatory parameter missing", _doc(
    "A parameter that a behavior or app requires is not set.",
    "The app or behavior refuses to start, or starts without doing its job.",
    "ProcessConfig = pMarinePID\n{\n  // S030: no YAW_PID_KP\n}",
    "Add the parameter."))
S031 = Code("S031", Severity.WARNING, "block does nothing", _doc(
    "A block that lacks a setting it needs to do anything: a Constant* behavior with no duration "
    "(completes at once), MemoryTurnLimit without memory_time/turn_range, StationKeep without a station "
    "point, a contact behavior without a contact that is not a spawn template.",
    "The helm starts, but the behavior never produces a function, or completes on its first iteration.",
    "Behavior = BHV_ConstantSpeed\n{\n  speed = 1.5   // S031: no duration\n}",
    "Set the parameter named in the message."))
S040 = Code("S040", Severity.ERROR, "paired limits in the wrong order", _doc(
    "Two parameters that must be ordered are not: pwt_inner_dist <= pwt_outer_dist, min_util_cpa_dist <= "
    "max_util_cpa_dist, inner_radius <= outer_radius, radius <= nm_radius.",
    "The weight or utility ramp is reversed or empty; the behavior does not do what its numbers suggest.",
    "pwt_inner_dist = 300\npwt_outer_dist = 200   // S040",
    "Swap the values or fix the one that is wrong."))
S041 = Code("S041", Severity.WARNING, "setting has no effect", _doc(
    "A combination of parameters under which one of them has no effect: slip_radius <= capture_radius, "
    "completed_dist < pwt_outer_dist, `perpetual = false` with repeat > 0, station_pt with "
    "center_activate = true, ALERT_CPA_RANGE <= ALERT_RANGE.",
    "The user configured behavior that never happens.",
    "capture_radius = 10\nslip_radius = 5   // S041",
    "Use the relation given in the hint (e.g. slip_radius about 2 x capture_radius)."))
S042 = Code("S042", Severity.WARNING, "contact behavior respawns in a loop", _doc(
    "A contact behavior spawned by pBasicContactMgr alerts whose `completed_dist` is not larger than the "
    "manager's ALERT_RANGE (default 1000 m; the behavior's default completed_dist is 500 m).",
    "The behavior completes and dies while the contact is still inside the alert range, and the next alert "
    "spawns it again at once (seed L7440-7456).",
    "// pBasicContactMgr: ALERT_RANGE = 55\nBehavior = BHV_AvoidCollision\n{\n  completed_dist = 50   // S042\n}",
    "Make completed_dist larger than ALERT_RANGE (Berta uses 75 against 55)."))
S100 = Code("S100", Severity.WARNING, "unknown app parameter", _doc(
    "A parameter a modelled app does not know (an error for pHelmIvP, which refuses to run with it).",
    "The app ignores it and reports `Unhandled config line` in its appcast; pHelmIvP goes MALCONFIG.",
    "ProcessConfig = uSimMarine\n{\n  STRAT_X = 0   // S100: did you mean `START_X`?\n}",
    "Fix the spelling or remove the line."))
S101 = Code("S101", Severity.ERROR, "behavior file not found", _doc(
    "A pHelmIvP `Behaviors` file that does not exist next to the mission file.",
    "The helm has no behaviors and does not start.",
    "Behaviors = alpah.bhv   // S101",
    "Fix the path (relative to the .moos file)."))
S102 = Code("S102", Severity.ERROR, "behavior directory not found", _doc(
    "A pHelmIvP `ivp_behavior_dir` (or `ivp_behavior_dirs`) that is not a directory, with no "
    "`bhv_dir_not_found_ok = true` in the block.",
    "The helm reports `Could not find behavior directory` as a configuration warning and comes up "
    "MALCONFIG: no behavior runs (today's Populator_BehaviorSet). With `bhv_dir_not_found_ok = true` "
    "it goes on without the directory.",
    "ProcessConfig = pHelmIvP\n{\n  ivp_behavior_dir = /Users/someone/lib   // S102\n}",
    "Fix the path (it is read from the mission's folder), remove the line, or add "
    "`bhv_dir_not_found_ok = true` when the directory is only there on some machines."))
S110 = Code("S110", Severity.ERROR, "global parameter missing", _doc(
    "A mission file without the `Community` global. It is an error when the mission launches pHelmIvP "
    "and a warning when it launches only other apps; ServerHost and ServerPort may be left out (every "
    "app then uses localhost and port 9000, silently).",
    "pHelmIvP reports `Community/Vehicle name not found in mission file` as a configuration warning and "
    "comes up MALCONFIG (no behavior runs); every other appcasting app reports the same warning and runs, "
    "and pNodeReporter's reports then carry no vehicle name.",
    "// S110: no Community = alpha\nProcessConfig = ANTLER\n{\n  Run = pHelmIvP @ NewConsole = false\n}",
    "Add `Community = <vehicle name>` at the top of the .moos file."))

S111 = Code("S111", Severity.WARNING, "datum missing", _doc(
    "A mission that runs pHelmIvP (an error) or pNodeReporter (a warning) without the LatOrigin/LongOrigin "
    "globals.",
    "pHelmIvP reports `No LatOrigin in *.moos file` as a configuration warning and comes up MALCONFIG "
    "(today's HelmIvP::OnStartUp). pNodeReporter needs the datum to fill LAT/LON in NODE_REPORT "
    "(seed-platform.md §11.4); uSimMarine publishes no NAV_LAT/NAV_LONG without it.",
    "Community = alpha\n// S111: no LatOrigin / LongOrigin",
    "Add `LatOrigin = 43.825300` and `LongOrigin = -70.330400` (or your area's datum)."))

_REASON_CODES: dict[str, Code] = {
    "number": S010, "integer": S011, "bool": S012, "enum": S013, "range": S014, "flag": S015, "var": S016,
    "duration": S017, "list": S018, "pair": S018, "order": S018, "point": S019, "seglist": S020,
    "lawnmower pattern": S020, "polygon": S021, "nonconvex": S022,
}
_CONSTRAINT_CODES: dict[str, Code] = {"order": S040, "no-effect": S041, "missing": S031}


# ---------------------------------------------------------------------------------------------
# Shared machinery


def _severity(name: str) -> Severity:
    return Severity.ERROR if name == "error" else Severity.WARNING


def _suggest(name: str, schema: Schema) -> str | None:
    match = closest(name.lower(), schema.known_names())
    return schema.spelled(match) if match else None


def _check_block(
    schema: Schema,
    params: Sequence[ParamT],
    *,
    span: Span | None,
    where: str,
    unknown_values: Callable[[ParamT], bool],
    on_unknown: Callable[[ParamT, str], Diagnostic | None],
    base_dir: str | None = None,
) -> list[Diagnostic]:
    """The schema reads the block (`Schema.read`); this reports what it found, and the lints about
    the text itself: unknown and old names, a parameter set twice, a file that is not there."""
    out: list[Diagnostic] = []
    reading = schema.read(params, unknown_values=unknown_values)
    problems: dict[int, list[Problem]] = {}
    for each in reading.problems:
        if each.line is not None and each.spec is not None and each.reason != "mandatory":
            problems.setdefault(id(each.line), []).append(each)
    first_line: dict[str, ParamT] = {}
    used = "first" if schema.winner == "first" else "last"
    for param in params:
        raw_name = param.name.strip()
        spec = schema.lookup(raw_name.removeprefix("_"))
        if spec is None:
            problem = on_unknown(param, raw_name)
            if problem is not None:
                out.append(problem)
            continue
        if raw_name.removeprefix("_").lower() in (d.lower() for d in spec.deprecated):
            out.append(S005(f"`{raw_name}` is an old name of `{spec.name}` in {where}: today's tools still accept "
                            f"it, but their source marks it deprecated", param.span, hint=f"write `{spec.name}`",
                            data={"parameter": spec.name}))
        earlier = first_line.get(spec.name)
        if earlier is not None and not spec.repeatable and earlier.value.strip() != param.value.strip():
            winning = earlier if used == "first" else param
            out.append(S006(f"`{spec.name}` is set twice in {where}: only the {used} value (`{winning.value.strip()}`) "
                            f"is used", param.span, hint="delete the line that should not apply",
                            related=(Related(span=earlier.span, message="first set here"),),
                            data={"parameter": spec.name}))
        first_line.setdefault(spec.name, param)
        found = problems.get(id(param))
        if found:
            if not isinstance(spec.kind, Templating):  # reported by the .bhv parser (P066) for every type
                out.extend(_problem_diagnostic(param, spec, each, where) for each in found)
            continue
        if isinstance(spec.kind, FileRef) and base_dir is not None and not unknown_values(param):
            path = os.path.join(base_dir, param.value.strip())
            if not os.path.exists(path):
                out.append(S101(f"`{spec.name}` file `{param.value.strip()}` does not exist (looked in {base_dir})",
                                param.value_span, hint="fix the path; it is relative to the .moos file"))
    for each in reading.problems:
        line = each.line
        if each.reason == "mandatory":
            out.append(S030(f"{where} {each.message}", span, hint=each.hint,
                            severity=_severity(each.severity or "error")))
        elif each.reason in _CONSTRAINT_CODES and each.spec is None:
            code = _CONSTRAINT_CODES.get(each.reason, S031)
            out.append(code(f"{where}: {each.message}", line.span if line is not None else span,
                            hint=each.hint, severity=_severity(each.severity or "warning")))

    return out


def _problem_diagnostic(param: ParamLike, spec: ParamSpec, problem: Problem, where: str) -> Diagnostic:
    code = _REASON_CODES.get(problem.reason, S025)
    severity = Severity.WARNING if problem.warning_only else None
    return code(f"`{param.name.strip()}` in {where}: {problem.message}", param.value_span, hint=problem.hint,
                severity=severity, data={"parameter": spec.name, "value": param.value})


# ---------------------------------------------------------------------------------------------
# Behaviors


def _other_behavior_with(name: str, this: str) -> str | None:
    for type_name, schema in BEHAVIOR_SCHEMAS.items():
        if type_name != this and schema.lookup(name) is not None:
            return type_name
    return None


def check_behavior_params(
    behavior_type: str,
    params: Sequence[ParamT],
    *,
    span: Span | None,
    unknown_values: Callable[[ParamT], bool] = _no_unknowns,
) -> list[Diagnostic]:
    """Check one `Behavior = <type> { ... }` block's parameters against the behavior's schema."""
    type_name = behavior_type.strip()
    schema = behavior_schema(type_name)
    if schema is None:
        return _unmodelled_type(type_name, span)
    behavior_name = next((p.value.strip() for p in params if p.name.strip().lower() in ("name", "descriptor")), "")
    where = f"{type_name} `{behavior_name}`" if behavior_name else type_name

    def on_unknown(param: ParamT, raw_name: str) -> Diagnostic:
        retired = schema.retired_hint(raw_name.removeprefix("_"))
        if retired is not None:
            return S001(f"`{raw_name}` is a parameter name of {schema.retired_from} that today's helm refuses for "
                        f"{type_name}", param.span, hint=retired, data={"parameter": raw_name, "suggestion": None})
        suggestion = _suggest(raw_name.removeprefix("_"), schema)
        elsewhere = _other_behavior_with(raw_name.removeprefix("_"), type_name)
        hint = f"did you mean `{suggestion}`?" if suggestion else f"see the {type_name} parameters in docs/behaviors.md"
        extra = f" (it is a parameter of {elsewhere})" if elsewhere and not suggestion else ""
        return S001(f"unknown parameter `{raw_name}` for {type_name}{extra}", param.span, hint=hint,
                    data={"parameter": raw_name, "suggestion": suggestion})

    out = _check_block(schema, params, span=span, where=where, unknown_values=unknown_values, on_unknown=on_unknown)
    if type_name in DEPRECATED_KINDS:
        out += _deprecated_type(type_name, schema, params, span, unknown_values)
    return out


def _deprecated_type(type_name: str, schema: Schema, params: Sequence[ParamT], span: Span | None,
                     unknown_values: Callable[[ParamT], bool]) -> list[Diagnostic]:
    """S008 unless the block's last `i_understand_this_behavior_is_deprecated` line reads true
    (the helm's isDeprecated; an unknowable value is given the benefit of the doubt)."""
    spec = schema.lookup(DEPRECATION_FLAG)
    lines = [p for p in params if spec is not None and schema.lookup(p.name.strip().removeprefix("_")) is spec]
    if lines:
        if unknown_values(lines[-1]):
            return []
        parsed = spec.kind.parse(lines[-1].value) if spec is not None else None
        if isinstance(parsed, Parsed) and parsed.value is True:
            return []
    text = " ".join(deprecation_lines(type_name)[:2])
    return [S008(f"{text} Today's helm refuses the behavior (MALCONFIG) unless the block sets "
                 f"`{DEPRECATION_FLAG} = true`", span,
                 hint=f"move to BHV_AvoidObstacleV24, or add `{DEPRECATION_FLAG} = true` to run it at your own risk")]


_PLUGINS = "an ivpc plugin (entry-point group `ivpc.behaviors`, docs/plugins.md)"


def _unmodelled_type(type_name: str, span: Span | None) -> list[Diagnostic]:
    problem = installed_plugins().problems.get(type_name)
    if problem is not None:
        return [S007(problem, span, hint="fix or remove the plugin (docs/plugins.md)")]
    if type_name in KNOWN_UNMODELLED:
        return [S002(f"{type_name} is a behavior of today's MOOS-IvP that the manual does not describe: its "
                     f"parameters are not checked", span)]
    known = [*BEHAVIOR_SCHEMAS, *sorted(KNOWN_UNMODELLED)]
    for candidate in known:
        if candidate.lower() == type_name.lower():
            return [S003(f"behavior type `{type_name}` is spelled `{candidate}`: the helm matches types "
                         f"case-sensitively", span, hint=f"write `{candidate}`")]
    suggestion = closest(type_name, known, case_sensitive=True)
    if suggestion:
        return [S004(f"unknown behavior type `{type_name}`: neither today's MOOS-IvP nor an installed plugin "
                     f"(docs/plugins.md) has it", span, hint=f"did you mean `{suggestion}`?", severity=Severity.ERROR)]
    return [S004(f"unknown behavior type `{type_name}`: neither today's MOOS-IvP nor an installed plugin has it; the "
                 f"real helm can load it only from a behavior library on IVP_BEHAVIOR_DIRS, ivpc only from "
                 f"{_PLUGINS}", span,
                 hint="check the spelling, or install the ivpc plugin that declares it (docs/plugins.md)")]


# ---------------------------------------------------------------------------------------------
# Apps and globals


def check_app_params(
    app: str,
    params: Sequence[ParamT],
    *,
    span: Span | None,
    base_dir: str | None,
    unknown_values: Callable[[ParamT], bool] = _no_unknowns,
) -> list[Diagnostic]:
    """Check one `ProcessConfig = <app>` block. Apps without a schema are accepted as they are.

    A `name =` line with no value never reaches the app (MOOS drops it; the parser reports P008),
    so the schema does not read it (`Schema.drops_empty`): `CommsTick =` is not a bad number."""
    schema = APP_SCHEMAS.get(app.strip().lower())
    if schema is None:
        return []

    def on_unknown(param: ParamT, raw_name: str) -> Diagnostic:
        suggestion = _suggest(raw_name, schema)
        effect = schema.unknown_is_fatal or "the app ignores it (\"Unhandled config line\")"
        return S100(f"`{raw_name}` is not a parameter of {schema.name}: {effect}", param.span,
                    hint=f"did you mean `{suggestion}`?" if suggestion else "remove the line",
                    severity=Severity.ERROR if schema.unknown_is_fatal else None,
                    data={"parameter": raw_name, "suggestion": suggestion})

    return _check_block(schema, params, span=span, where=f"ProcessConfig = {app.strip()}",
                        unknown_values=unknown_values, on_unknown=on_unknown, base_dir=base_dir)


def check_globals(
    params: Sequence[ParamT],
    *,
    span: Span | None,
    unknown_values: Callable[[ParamT], bool] = _no_unknowns,
) -> list[Diagnostic]:
    """Check the values of the global `NAME = value` lines of a mission file (ServerHost, ServerPort,
    Community, ...). Unknown globals are fine (apps may read their own); which globals a mission
    needs depends on the apps it launches (check_mission_globals)."""
    return _check_block(GLOBALS, params, span=span, where="the mission file", unknown_values=unknown_values,
                        on_unknown=lambda _p, _n: None)


def launched_apps(moos: MoosFile) -> set[str]:
    """The lower-case programs a mission launches: its ANTLER `Run` lines, or, with no ANTLER
    block, the apps it has a ProcessConfig block for."""
    if moos.antler is not None:
        return {run.program.strip().lower() for run in moos.antler.runs}
    return {b.app.strip().lower() for b in moos.blocks if b.app.strip().lower() != "antler"}


def check_mission_globals(moos: MoosFile, *, require: bool) -> list[Diagnostic]:
    """S110 and S111: the globals the launched apps need; S102: the helm's behavior directories.
    `require` False for a fragment (a plug file, a config snippet), which is not a mission on its own."""
    if not require:
        return []
    apps = launched_apps(moos)
    names = {g.name.strip().lower() for g in moos.globals}
    helm = "phelmivp" in apps
    where = Span(file=moos.path, line=1)
    out: list[Diagnostic] = []
    if "community" not in names and apps - {"moosdb"}:
        if helm:
            out.append(S110("the mission file has no `Community` global: pHelmIvP reports \"Community/Vehicle name "
                            "not found in mission file\" and comes up MALCONFIG (no behavior runs)", where,
                            hint="add `Community = <vehicle name>` at the top of the file"))
        else:
            out.append(S110("the mission file has no `Community` global: every appcasting app reports \"Community/"
                            "Vehicle name not found in mission file\" and runs without a vehicle name", where,
                            severity=Severity.WARNING, hint="add `Community = <vehicle name>` at the top of the file"))
    if not {"latorigin", "longorigin"} <= names:
        missing = "LatOrigin" if "latorigin" not in names else "LongOrigin"
        helm_block = moos.block("pHelmIvP")
        reporter = moos.block("pNodeReporter")
        if helm and helm_block is not None:
            out.append(S111(f"the mission runs pHelmIvP but has no {missing} global: the helm reports \"No "
                            f"{missing} in *.moos file\" and comes up MALCONFIG (no behavior runs)", helm_block.span,
                            severity=Severity.ERROR, hint="add the LatOrigin and LongOrigin globals (the local datum)"))
        elif reporter is not None and ("pnodereporter" in apps or moos.antler is None):
            out.append(S111("the mission runs pNodeReporter but has no LatOrigin/LongOrigin globals", reporter.span,
                            hint="add the LatOrigin and LongOrigin globals (the local datum)"))
    return out + _behavior_dirs(moos)


def _behavior_dirs(moos: MoosFile) -> list[Diagnostic]:
    """S102: pHelmIvP behavior directories that do not exist, unless bhv_dir_not_found_ok is true."""
    helm = moos.block("pHelmIvP")
    if helm is None:
        return []
    values = {p.name.strip().lower(): p.value.strip().lower() for p in helm.params}
    if "true" in (values.get("bhv_dir_not_found_ok"), values.get("bhv_dirs_not_found_ok")):
        return []
    base = os.path.dirname(os.path.abspath(moos.path))
    out: list[Diagnostic] = []
    for param in helm.params:
        if param.name.strip().lower() not in ("ivp_behavior_dir", "ivp_behavior_dirs") or has_macro_syntax(param.value):
            continue
        directory = param.value.strip()
        if directory and not os.path.isdir(os.path.join(base, directory)):
            out.append(S102(f"behavior directory `{directory}` does not exist: pHelmIvP reports \"Could not find "
                            f"behavior directory\" and comes up MALCONFIG (no behavior runs)", param.value_span,
                            hint="fix or remove the line, or add `bhv_dir_not_found_ok = true`"))
    return out


# ---------------------------------------------------------------------------------------------
# Entry points for the check engine (ivpc.checker.engine: behavior_params_rule, app_params_rule)


class _BhvRuleInput(Protocol):
    @property
    def bhv(self) -> BehaviorFile: ...
    @property
    def unknown(self) -> Callable[[Param], bool]: ...


def check_behavior_blocks(inp: _BhvRuleInput) -> list[Diagnostic]:
    """Every `Behavior = ...` block of a .bhv file against its schema, and, when the .bhv is checked
    as part of a mission, its contact behaviors against the mission's contact manager."""
    out: list[Diagnostic] = []
    for behavior in inp.bhv.behaviors:
        out += check_behavior_params(behavior.type, behavior.params, span=behavior.span, unknown_values=inp.unknown)
    context = getattr(inp, "context", None)
    moos = getattr(context, "moos", None)
    if isinstance(moos, MoosFile):
        out += check_respawn_loops(inp.bhv, moos, inp.unknown)
    return out


def _last_value(params: Sequence[Param], name: str, unknown: Callable[[Param], bool]) -> str | None:
    """The value the tool uses for `name` (the last line wins); None when absent or unexpanded."""
    found = [p for p in params if p.name.strip().lower().removeprefix("_") == name.lower()]
    if not found or unknown(found[-1]):
        return None
    return found[-1].value.strip()


def check_respawn_loops(bhv: BehaviorFile, moos: MoosFile, unknown: Callable[[Param], bool]) -> list[Diagnostic]:
    """S042: spawned contact behaviors whose completed_dist lies inside the alert range."""
    manager = next((b for b in moos.blocks if b.app.strip().lower() == "pbasiccontactmgr"), None)
    if manager is None:
        return []
    alert_text = _last_value(manager.params, "ALERT_RANGE", unknown)
    if alert_text is None and any(p.name.strip().lower() == "alert_range" for p in manager.params):
        return []
    alert_range = parse_behavior_number(alert_text or "1000")
    alert_vars = set()
    for param in manager.params:
        if param.name.strip().lower() == "alert" and not unknown(param):
            for part in param.value.split(","):
                key, _, value = part.partition("=")
                if key.strip().lower() == "var":
                    alert_vars.add(value.strip())
    out: list[Diagnostic] = []
    for behavior in bhv.behaviors:
        schema = behavior_schema(behavior.type)
        if schema is None or schema.lookup("completed_dist") is None:
            continue
        updates = _last_value(behavior.params, "updates", unknown)
        if updates is None or updates not in alert_vars:
            continue
        done_text = _last_value(behavior.params, "completed_dist", unknown)
        done = parse_behavior_number(done_text or "500")
        if alert_range is None or done is None or done > alert_range:
            continue
        anchor = next((p for p in reversed(behavior.params) if p.name.strip().lower() == "completed_dist"), None)
        shown = f"{done:g}" + ("" if done_text else ", the default")
        out.append(S042(
            f"{behavior.type} `{behavior.name or '?'}` is spawned by pBasicContactMgr alerts on {updates}, but its "
            f"completed_dist ({shown}) is not larger than ALERT_RANGE ({alert_range:g}): it dies inside the alert "
            f"range and is spawned again at once",
            anchor.span if anchor else behavior.span,
            hint=f"set completed_dist above {alert_range:g}",
            related=(Related(span=manager.span, message="the contact manager"),),
        ))
    return out


def parse_behavior_number(text: str) -> float | None:
    from ivpc.ir.values import Parsed, parse_number

    number = parse_number(text)
    return number.value if isinstance(number, Parsed) else None


def is_fragment(moos: MoosFile) -> bool:
    """An include fragment (a plug file, a file of globals only) or a config snippet shipped with an
    app (one block, no ANTLER, no globals): not a mission of its own, so it needs no globals."""
    return (os.path.basename(moos.path).lower().startswith("plug")
            or not moos.blocks
            or (moos.antler is None and not moos.globals))


BHV_RULES = (check_behavior_blocks,)
