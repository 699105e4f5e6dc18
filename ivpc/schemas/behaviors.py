"""Parameter schemas of the IvP behaviors in the manual (seed §7-§9, Appendix B), as today's helm reads them.

Names, kinds and defaults: shared/notes/seed-behaviors.md (§2 general parameters, §10-§11
behaviors, §12 defaults) with the seed line numbers in `seed=`. What values are accepted, clipped
or refused follows today's `setParam` code (moos-ivp: ivp/src/lib_behaviors/IvPBehavior.cpp,
IvPContactBehavior.cpp, lib_behaviors-marine/BHV_*.cpp, lib_helmivp/BehaviorSpec.cpp, and the
lib_mbutil / lib_geometry readers they call), held against the verdicts of the real pHelmIvP
(MOOS-IvP 24.8) in shared/helm-accept: every kind says in `helm()` what the helm refuses (an error:
it goes MALCONFIG), clips or ignores (a warning); `helm=` adds what a kind cannot say. Names of the
2009 manual that today's helm refuses are listed in each schema's `retired`.

Parameter names are case-insensitive and one leading `_` is ignored (today's `IvPBehavior::
setParam`). Values are checked by kind; `condition` values are left to the logic rules.
"""

from __future__ import annotations

from ivpc.ir import values
from ivpc.ir.condition import atof, is_number
from ivpc.ir.values import Invalid, NumberRange, Parsed, ParseResult
from ivpc.schemas import Constraint, ParamSpec, Schema, Values, plugins
from ivpc.schemas.bhv import (
    abort_to_point,
    avd_colregs,
    avoid_obstacle,
    convoy,
    limits,
    op_region_recover,
    op_region_v24,
    pmodel_view,
    test_failure,
)
from ivpc.schemas.bhv.fixed_turn import FIXED_TURN
from ivpc.schemas.bhv.hs_line import HS_LINE
from ivpc.schemas.bhv.leg_run import LEG_RUN
from ivpc.schemas.bhv.zig_zag import ZIG_ZAG
from ivpc.schemas.constraints import at_most, contact_needed, needs, pair_adjusts
from ivpc.schemas.constraints import fmt_number as _fmt
from ivpc.schemas.constraints import num_value as _num
from ivpc.schemas.contact import CONTACT as CONTACT
from ivpc.schemas.kinds import (
    ConditionText,
    Duration,
    HelmBool,
    HelmCustom,
    HelmEnum,
    HelmFlag,
    HelmNumber,
    HelmText,
    Kind,
    PointKind,
    PolygonKind,
    SegListKind,
    Templating,
    Text,
    axis_assign,
    condition_problem,
    loose_hints,
    parse_acomms_mark,
    parse_center_assign,
    parse_duration_reset,
    parse_end_speed,
    parse_hint_list,
)
from ivpc.schemas.readers import (
    NONNEG,
    POSITIVE,
    SETBOOL,
    TRUEFALSE,
    anynum,
    anytext,
    atof_num,
    clip_min0,
    clip_range,
    nonneg,
    positive,
    strict_range,
    var,
)

P = ParamSpec

def _flags(name: str, doc: str, seed: str, extra: tuple[str, ...] = (), *, underscore: bool = True) -> ParamSpec:
    """A flag parameter; today's helm takes the `_flag` spelling of the general ones too (`end_flag`)."""
    base = name[: -len("flag")]
    spelling = (f"{base}_flag",) if underscore and "_flag" not in name else ()
    return P(name, HelmFlag(), doc, seed, aliases=(*spelling, *extra), repeatable=True)


def _parse_max_spawnings(text: str) -> ParseResult[object]:
    """`max_spawnings` is read by the behavior spec with `setUIntOnString`, whose answer is
    ignored: a value that is not a plain number >= 0 leaves the limit unset (no limit)."""
    raw = text.strip()
    if is_number(raw) and atof(raw) >= 0:
        return Parsed(int(atof(raw)))
    return Invalid(f"`{raw}` is not a number >= 0: today's helm ignores the line and spawns without a limit",
                   "integer", hint="write a whole number, e.g. 5", warning_only=True, value=0)


def _parse_lead_condition(text: str) -> ParseResult[object]:
    """Waypoint `lead_condition`: a logic condition (`,` read as `=`), as for `condition`."""
    raw = text.strip()
    problem = condition_problem(raw.replace(",", "=")) if raw else "the condition is empty"
    if problem is not None:
        return Invalid(f"`{raw}` is not a condition today's helm reads: {problem}", "text",
                       hint="write a condition such as `lead_condition = MODE = TRANSIT`")
    return Parsed(raw)


def _parse_clockwise(text: str) -> ParseResult[object]:
    """Loiter `clockwise`: `best` (any case) or a `setBooleanOnString` boolean."""
    if text.strip().lower() == "best":
        return Parsed("best")
    parsed = SETBOOL.parse(text)
    if isinstance(parsed, Invalid) and not parsed.warning_only:
        return Invalid(f"`{text.strip()}` is not one of: true, false, best (also on/off, yes/no, toggle)", "enum",
                       hint=parsed.hint)
    return parsed


# ---------------------------------------------------------------------------------------------
# General IvPBehavior parameters (seed-behaviors.md §2; Table 6 L4095-4129; IvPBehavior::setParam,
# BehaviorSpec::addBehaviorConfig for templating and max_spawnings)

GENERAL: tuple[ParamSpec, ...] = (
    # The characters and uniqueness of names are checked by the structural rules (S201/S202);
    # the runtime validates spawned names with ivpc.ir.values.parse_behavior_name.
    P("name", Text("behavior name (letters, digits, `_-[]()#@+`)",
                   "refuses an empty name and other characters (S202); names must be unique (S201)"),
      "Unique instance name; keys posts, life events and spawning.", "L3399-3410", aliases=("descriptor",)),
    P("priority", nonneg(), "Priority weight of the objective function.", "L3417-3422",
      aliases=("pwt", "priwt"), default="100"),
    P("duration", Duration(), "Seconds until the behavior completes; none by default.", "L3411-3416, L3547-3576"),
    P("duration_status", HelmText(what="MOOS variable", empty="ok", white="warn"),
      "Variable that receives the seconds remaining while running.", "L3469-3472"),
    P("duration_reset", HelmCustom(parse_duration_reset, "`VAR=value`", "refuses an empty variable; the value may be empty"),
      "`VAR=value` that restarts the duration clock when posted.", "L3571-3576"),
    P("duration_idle_decay", SETBOOL, "If false the duration clock stops while idle.", "L3565-3569", default="true"),
    P("post_mapping", HelmCustom(values.parse_post_mapping, "`VAR,NEWVAR` (or `VAR,SILENT`)",
                                 "refuses white space in either name; an empty mapping maps nothing (a warning)"),
      "Renames (or silences) a variable the behavior posts.", "L3474-3483", repeatable=True),
    P("condition", ConditionText(), "Run condition; several lines are ANDed.", "L3424-3441", repeatable=True),
    _flags("runflag", "Posted every iteration the behavior is running.", "L3443-3473"),
    _flags("idleflag", "Posted every iteration the behavior is idle.", "L3443-3473"),
    _flags("activeflag", "Posted every iteration the behavior is active.", "L3443-3473"),
    _flags("inactiveflag", "Posted every iteration the behavior is not active.", "L3443-3473"),
    _flags("endflag", "Posted when the behavior completes.", "L3443-3473"),
    _flags("spawnflag", "Posted when the behavior is spawned (today's helm).", ""),
    _flags("runxflag", "Posted on the first running iteration (today's helm).", ""),
    _flags("spawnxflag", "Posted when a spawn is attempted (today's helm).", ""),
    _flags("configflag", "Posted once when the behavior is configured (today's helm).", ""),
    P("updates", HelmText(what="MOOS variable", empty="warn", white="warn", warn_why="the behavior takes no updates",
                          white_why="today's helm takes it but never spawns from it"),
      "Variable carrying runtime parameter updates and spawn requests.", "L3495-3545"),
    P("nostarve", HelmCustom(values.parse_nostarve, "`VAR, ..., seconds`",
                             "refuses fewer than two items and a last item that is not > 0 (read with atof)"),
      "Staleness limit on variables; a stale one makes the helm halt.", "L3594-3606", aliases=("no_starve",)),
    P("perpetual", HelmBool("true-only"), "If true the behavior survives completion.", "L3578-3592", default="false"),
    P("templating", Templating(), "`disallow` (static), `clone` or `spawn` (dynamic instances).", "L3945-3972",
      default="disallow"),
    P("max_spawnings", HelmCustom(_parse_max_spawnings, "integer >= 0",
                                  "ignores a value that is not a plain number >= 0 (no limit; a warning)"),
      "Maximum number of spawned instances; 0 = no limit (today's helm).", ""),
    P("comms_policy", HelmEnum(("open", "lean", "dire")), "Comms policy under which the behavior posts (today's helm).",
      ""),
    P("build_info", anytext(), "IvP build options for the behavior's function (today's helm).", ""),
    P("precision", anytext(), "Precision hint of the IvP build (today's helm).", ""),
    P("us", anytext("vehicle name"), "Ownship name; the helm sets it itself (today's helm).", ""),
)

# ---------------------------------------------------------------------------------------------
# Constraints


def slip_vs_capture() -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        slip, capture = _num(v, "slip_radius"), _num(v, "capture_radius")
        if "slip_radius" not in configured or slip is None or capture is None or slip <= 0 or slip > capture:
            return None
        return (f"`slip_radius` ({_fmt(slip)}) is not larger than `capture_radius` ({_fmt(capture)}): "
                f"the non-monotonic arrival test never fires")

    return Constraint("no-effect", check, anchor="slip_radius",
                      hint="use a slip_radius larger than capture_radius (about twice it), or 0 to turn it off",
                      doc="`slip_radius` > `capture_radius`, else it has no effect (seed L4287-4306).")


def completes_before_weight() -> Constraint:
    def check(v: Values, _configured: frozenset[str]) -> str | None:
        done, outer = _num(v, "completed_dist"), _num(v, "pwt_outer_dist")
        if done is None or outer is None or done >= outer:
            return None
        return (f"`completed_dist` ({_fmt(done)}) is smaller than `pwt_outer_dist` ({_fmt(outer)}): the behavior "
                f"completes and dies before the contact is close enough to give it any weight between "
                f"{_fmt(done)} and {_fmt(outer)} m")

    return Constraint("no-effect", check, anchor="completed_dist",
                      hint="make completed_dist at least pwt_outer_dist (and larger than the contact manager's alert range)",
                      doc="`completed_dist` >= `pwt_outer_dist` (seed L5701-5841, L7440-7456).")


def needs_any(names: tuple[str, ...], why: str) -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if any(n in configured for n in names) or "updates" in configured:
            return None
        return f"none of {', '.join(f'`{n}`' for n in names)} is set and there is no `updates` variable: {why}"

    return Constraint("missing", check, anchor="name", hint=f"set `{names[0]}` (or give it through `updates`)",
                      doc=f"one of {', '.join(names)} (or `updates`) should be set: {why}")


def constant_duration() -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if "duration" not in configured:
            return ("no `duration` is set: a Constant* behavior's duration defaults to 0, so it completes on its "
                    "first running iteration")
        if _num(v, "duration") == 0:
            return "`duration = 0`: the behavior completes on its first running iteration"
        return None

    return Constraint("missing", check, anchor="duration", hint="set `duration` in seconds, or `duration = no-time-limit`",
                      doc="Constant* behaviors need `duration` (default 0: completes at once; seed L5095-5099).")


def station_point() -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if "station_pt" in configured or v.get("center_activate") is True or "updates" in configured:
            return None
        return ("no `station_pt` and `center_activate` is false: the behavior runs without a function and posts "
                "\"STATION POINT NOT SET\"")

    return Constraint("missing", check, anchor="name", hint="set `station_pt = x,y` or `center_activate = true`",
                      doc="StationKeep needs `station_pt` or `center_activate = true` (seed L5368-5372).")


def repeat_makes_perpetual() -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        repeat = v.get("repeat")
        repeats = repeat == "forever" or (isinstance(repeat, int) and not isinstance(repeat, bool) and repeat > 0)
        if "perpetual" not in configured or v.get("perpetual") is not False or not repeats:
            return None
        return "`perpetual = false` has no effect: `repeat` > 0 makes the behavior perpetual"

    return Constraint("no-effect", check, anchor="perpetual", hint="drop `perpetual = false`, or set repeat = 0",
                      doc="`repeat` > 0 sets perpetual = true (seed L4425), so `perpetual = false` is ignored.")


def station_point_ignored() -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if "station_pt" not in configured or v.get("center_activate") is not True or "updates" in configured:
            return None
        return "`station_pt` has no effect: with `center_activate = true` the station is the vehicle's position"

    return Constraint("no-effect", check, anchor="station_pt",
                      hint="drop station_pt, or set center_activate = false (or switch it through `updates`)",
                      doc="`center_activate = true` ignores `station_pt` unless updates can switch it (seed L5323-5341).")


def rep_repeat() -> Kind:
    """Waypoint `repeat`: `forever` (any case), or `atoi` of a plain number >= 0."""
    return HelmNumber(allowed=NONNEG, integer=True, words=("forever",))


_SPEED_CLIP = "clipped to the upper end of the helm's `speed` domain (a warning when the mission's domain is known)"

# ---------------------------------------------------------------------------------------------
# Single-vehicle behaviors (seed §8; seed-behaviors.md §10)

WAYPOINT = Schema(
    "BHV_Waypoint",
    (
        P("points", SegListKind(specials=("empty", "start")), "Waypoints to visit in order.", "L4186-4221",
          aliases=("polygon",), helm="`empty` and `start` (any case) are keywords"),
        P("xpoints", SegListKind(specials=("empty", "start")), "New waypoints that keep the current index "
          "(today's helm).", "", helm="refused when the number of points differs from the current list (not checked "
                                    "by ivpc)"),
        P("point", PointKind(specials=("empty", "start")), "A single waypoint `x,y`.", "L4186-4221"),
        P("newpt", PointKind(), "Add a waypoint (today's helm).", ""),
        P("order", HelmEnum(("normal", "reverse", "reversed", "toggle"), case_sensitive=True),
          "Visit the list forwards or backwards.", "L4186-4221", default="normal"),
        P("repeat", rep_repeat(), "Extra passes over the list, or `forever`.", "L4273-4283", default="0",
          helm="> 0 or `forever` also makes the behavior perpetual"),
        P("speed", nonneg("m/s"), "Transit speed.", "L4186-4221", default="0", helm=_SPEED_CLIP,
          domain_var="speed", domain_rule="clip-high"),
        P("capture_radius", atof_num(POSITIVE, "m"), "Arrival radius.", "L4287-4306", aliases=("radius",),
          default="3"),
        P("slip_radius", atof_num(NONNEG, "m"), "Non-monotonic arrival radius; 0 turns it off.", "L4287-4306",
          aliases=("nm_radius",), default="15"),
        P("lead", anynum("m"), "Track-line following lead distance.", "L4308-4336", default="-1",
          helm="a value <= 0 turns the lead off"),
        P("lead_damper", atof_num(POSITIVE, "m"), "Cross-track distance inside which the lead is stretched; "
          "unset by default (no damping).", "L4308-4336"),
        P("lead_to_start", SETBOOL, "Track-line following on the first leg too.", "L4308-4336", default="false"),
        P("lead_condition", HelmCustom(_parse_lead_condition, "logic condition",
                                       "refuses a condition that does not parse (an empty one included)"),
          "Condition under which the lead applies (today's helm).", "", repeatable=True),
        _flags("cycleflag", "Posted at the end of every pass through the list.", "L4186-4221", underscore=False),
        _flags("wptflag", "Posted at every waypoint arrival (today's helm).", "", underscore=False),
        P("post_suffix", HelmText(what="suffix", empty="ok", white="refuse"),
          "Suffix for WPT_STAT, WPT_INDEX and CYCLE_INDEX.", "L4207", helm="a `_` is put in front when missing"),
        P("visual_hints", HelmCustom(parse_hint_list, "`key=value, ...`",
                                     "refuses a hint whose key contains `color` and whose value is not a colour, "
                                     "or whose value is not a number >= 0"),
          "Rendering hints (colours, sizes).", "L4186-4221", repeatable=True),
        P("capture_line", HelmEnum(("true", "false", "absolute")), "Arrive when crossing the line through the "
          "waypoint (today's helm).", "", helm="`absolute` also sets capture_radius and slip_radius to 0"),
        P("speed_alt", nonneg("m/s"), "Alternative speed (today's helm).", ""),
        P("use_alt_speed", HelmBool("lenient"), "Use `speed_alt` (today's helm).", ""),
        P("crs_spd_zaic_ratio", atof_num(NumberRange(1, 99)), "Course/speed weight ratio (today's helm).", "",
          aliases=("patience",)),
        P("ipf_type", HelmEnum(("zaic", "zaic_spd", "roc", "rate_of_closure"), unknown="ignore"),
          "How the objective function is built (today's helm).", "", aliases=("ipf-type",)),
        P("end_spd", HelmCustom(parse_end_speed, "`slow_dist=D1,stop_dist=D2`",
                                "refuses anything but both fields with slow_dist > 0 and 0 <= stop_dist <= "
                                "slow_dist"),
          "Slow-down near the final waypoint (today's helm).", ""),
        P("efficiency_measure", HelmEnum(("all", "off")), "Path efficiency measure (today's helm).", ""),
        P("currix", atof_num(NONNEG), "Set the current waypoint index (today's helm).", "",
          helm="the whole part of the value is the index"),
        *(P(n, SETBOOL, "Option of today's helm.", "") for n in (
            "wptflag_on_start", "eager_prev_index_flag", "reset_on_idle", "draw_path_loop")),
        P("greedy_tour", HelmBool("lenient"), "Reorder the points into a greedy tour (today's helm).", "",
          aliases=("shortest_tour",)),
        P("wpt_status", var(words=("silent",)), "Status variable name; `silent` posts none (today's helm).", "",
          aliases=("wpt_status_var",)),
        P("wpt_index", var(words=("silent",)), "Index variable name; `silent` posts none (today's helm).", "",
          aliases=("wpt_index_var",)),
        P("cycle_index_var", var(words=("silent",)), "Cycle index variable name (today's helm; its source marks "
          "it deprecated).", ""),
        *(P(n, var(empty="ok", words=("silent",)), "Distance variable; empty or `silent` posts none (today's helm).",
            "") for n in ("wpt_dist_to_next", "wpt_dist_to_prev")),
    ),
    doc="Visit a list of waypoints in order, optionally following the track-line between them.",
    seed="L4156-4425, L10648-10750",
    constraints=(slip_vs_capture(), needs_any(("points", "point"), "the behavior has nothing to visit"),
                 repeat_makes_perpetual()),
    retired=(("lead_on_start", "today's helm calls it `lead_to_start`"),),
)

OPREGION = Schema(
    "BHV_OpRegion",
    (
        P("polygon", PolygonKind(), "Convex region the vehicle must stay inside.", "L4486-4504"),
        P("max_time", nonneg("s"), "Longest run time; 0 = no check.", "L4505-4523", default="0"),
        P("max_depth", nonneg("m"), "Deepest allowed depth; 0 = no check.", "L4486-4504", default="0"),
        P("min_altitude", nonneg("m"), "Lowest allowed altitude; 0 = no check.", "L4486-4504", default="0"),
        P("trigger_entry_time", nonneg("s"), "Time inside before the containment check starts.", "L4524-4537",
          default="0"),
        P("trigger_exit_time", nonneg("s"), "Time outside before it counts as a breach.", "L4524-4537", default="0"),
        P("visual_hints", HelmCustom(loose_hints({"vertex_color": "color", "edge_color": "color",
                                                  "label_color": "color", "edge_size": "nonneg",
                                                  "vertex_size": "nonneg"}), "`key=value, ...`",
                                     "always accepted; ignores unknown or bad hints (a warning)"),
          "Rendering hints (colours, sizes).", "L4486-4504", repeatable=True),
        P("reset_var", var(), "Variable that resets the monitor (today's helm).", ""),
        P("time_remaining_var", var(), "Variable that receives the seconds left of max_time (today's helm).", ""),
        P("opregion_poly_var", var(), "Variable that receives the region polygon (today's helm).", ""),
        P("soft_poly_breach", SETBOOL, "On a breach, post manual override instead of an error (today's helm).", ""),
        *(_flags(f"breached_{what}_flag", f"Posted on a {what} breach (today's helm).", "", underscore=False)
          for what in ("poly", "time", "depth", "altitude")),
    ),
    doc="Safety monitor: region, time, depth and altitude limits; errors (all-stop) on a breach.",
    seed="L4426-4574, L10751-10807",
)

_LOITER_HINTS = {"vertex_size": "number", "edge_size": "number", "vertex_color": "color", "edge_color": "color",
                 "nextpt_color": "color", "nextpt_lcolor": "color", "nextpt_vertex_size": "number",
                 "label": "any", "lcolor": "any", "label_color": "any"}

LOITER = Schema(
    "BHV_Loiter",
    (
        P("polygon", PolygonKind(), "Convex polygon to go round.", "L4600-4628"),
        P("speed", nonneg("m/s"), "Desired speed.", "L4600-4628", default="0", helm=_SPEED_CLIP,
          domain_var="speed", domain_rule="clip-high"),
        P("capture_radius", nonneg("m"), "Arrival radius.", "L4600-4628", aliases=("radius",), default="3"),
        P("slip_radius", nonneg("m"), "Non-monotonic arrival radius; 0 turns it off.", "L4600-4628",
          aliases=("nm_radius",), default="15"),
        P("clockwise", HelmCustom(_parse_clockwise, "`best`, or boolean (true/false, on/off, yes/no, toggle)",
                                  "refuses anything but `best` and the booleans (any case)"),
          "Direction round the polygon.", "L4749-4778", default="true"),
        P("acquire_dist", nonneg("m"), "Width of the stable zone around the polygon edge.", "L4780-4851",
          aliases=("acquire_distance",), default="10"),
        P("center_activate", TRUEFALSE, "Re-centre the polygon on the vehicle at each idle->running.", "L4700-4745",
          default="false"),
        P("center_assign", HelmCustom(parse_center_assign, "`x,y`, `x=..,y=..` or `present_position`",
                                      "always accepted; ignores a value it cannot read (a warning)"),
          "Move the polygon's centre.", "L4700-4745"),
        P("xcenter_assign", HelmCustom(axis_assign("x"), "number (m)", "always accepted; ignores a value that is not "
                                       "a plain number (a warning)"), "Move the centre along x only.", "L4700-4745"),
        P("ycenter_assign", HelmCustom(axis_assign("y"), "number (m)", "always accepted; ignores a value that is not "
                                       "a plain number (a warning)"), "Move the centre along y only.", "L4700-4745"),
        P("spiral_factor", atof_num(), "Degree of spiralling when activated at the centre.", "L10834"),
        P("post_suffix", var(what="suffix"), "Suffix `_<SUFFIX>` for the LOITER_* variables.", "L4883-4889",
          helm="upper-cased, with a `_` in front"),
        P("visual_hints", HelmCustom(loose_hints(_LOITER_HINTS), "`key=value, ...`",
                                     "always accepted; ignores unknown or bad hints (a warning)"),
          "Rendering hints (colours, sizes, labels).", "L6288-6290", repeatable=True),
        P("patience", strict_range(1, 99), "Course/speed weight ratio (today's helm).", ""),
        P("ipf_type", HelmEnum(("zaic", "zaic_spd"), unknown="ignore"), "How the objective function is built "
          "(today's helm).", "", aliases=("ipf-type",)),
        P("mod_poly_rad", anynum("m"), "Change the polygon radius (today's helm).", ""),
        P("slingshot", nonneg(), "Option of today's helm.", ""),
        P("speed_alt", anynum("m/s"), "Alternative speed (today's helm; negative values are accepted).", ""),
        P("use_alt_speed", SETBOOL, "Use `speed_alt` (today's helm).", ""),
    ),
    doc="Go round a convex polygon again and again, re-acquiring it after leaving.",
    seed="L4575-4889, L10808-10898",
    constraints=(slip_vs_capture(), needs_any(("polygon",), "the behavior has no polygon to loiter on")),
)

PERIODIC_SPEED = Schema(
    "BHV_PeriodicSpeed",
    (
        P("period_busy", positive("s"), "Length of the busy period (0 until set).", "L10900-10930"),
        P("period_lazy", positive("s"), "Length of the lazy period (0 until set).", "L10900-10930"),
        P("period_speed", nonneg("m/s"), "Speed summit while busy.", "L10900-10930", default="0"),
        P("peakwidth", nonneg(), "ZAIC peak width (one-sided, in the decision variable's units).", "L10900-10930",
          default="0", deprecated=("zaic_peakwidth", "period_peakwidth")),
        P("basewidth", nonneg(), "ZAIC base width (one-sided, in the decision variable's units).", "L10900-10930",
          default="0", deprecated=("zaic_basewidth", "period_basewidth")),
        P("summit_delta", nonneg(), "ZAIC summit delta, in utility units.", "L10900-10930", default="25",
          deprecated=("zaic_summit_delta",)),
        P("initially_busy", TRUEFALSE, "Start in busy mode.", "L10900-10930", default="false"),
        P("reset_upon_running", SETBOOL, "Reset the mode and timers on each entry into running.", "L4944-4964",
          default="true"),
    ),
    doc="Push speed toward a value for a busy period, then leave it alone for a lazy period.",
    seed="L4890-4979, L10900-10957",
    retired=(("period_length", "today's helm calls it `period_busy`"),
             ("period_gap", "today's helm calls it `period_lazy`"),
             ("reset_on_idle", "today's helm calls it `reset_upon_running`")),
)

PERIODIC_SURFACE = Schema(
    "BHV_PeriodicSurface",
    (
        P("period", positive("s"), "Length of the WAITING countdown.", "L10970-10990", default="300"),
        P("mark_variable", var(white="ok"), "Variable whose change is the mark that restarts the period.",
          "L5029-5034", default="GPS_UPDATE_RECEIVED"),
        P("acomms_mark_variable", HelmCustom(parse_acomms_mark, "`VAR, interval, max_time`",
                                             "refuses anything but a one-word variable, interval > 0 and max_time "
                                             ">= interval"),
          "Variable that resets the acomms period clock, with its interval and longest extension.", "L10970-10990"),
        P("max_time_at_surface", nonneg("s"), "Longest wait at the surface.", "L10980", default="300"),
        P("ascent_speed", HelmNumber(allowed=NONNEG, words=("current",), words_case=True, unit="m/s"),
          "Starting speed for the ascent; `current` (the default) keeps the current speed.", "L10970-10990",
          aliases=("speed_to_surface",)),
        P("ascent_grade", HelmEnum(("fullspeed", "linear", "quadratic", "quasi")), "How speed falls on the way up.",
          "L5048-5060", default="linear"),
        P("zero_speed_depth", nonneg("m"), "Depth at which the desired speed reaches 0.", "L5048-5060", default="0"),
        P("pending_status_var", var(white="ok"), "Receives the WAITING seconds left.", "L10970-10990",
          aliases=("pending_status_variable",), default="PENDING_SURFACE"),
        P("atsurface_status_var", var(white="ok"), "Receives the seconds spent at the surface.", "L10970-10990",
          aliases=("atsurface_status_variable",), default="TIME_AT_SURFACE"),
    ),
    doc="Bring the vehicle to the surface periodically and wait there for a mark.",
    seed="L4980-5067, L10959-11038",
    retired=(("status_variable", "today's helm calls it `pending_status_var`"),),
)


def _constant(name: str, var_name: str, var_kind: Kind, unit: str, zaic: tuple[str, str, str], seed: str,
              doc: str, extra: tuple[ParamSpec, ...] = ()) -> Schema:
    peak, base, delta = zaic
    return Schema(
        name,
        (
            P(var_name, var_kind, f"Summit: the preferred {var_name} ({unit}).", seed, default="0"),
            P("peakwidth", clip_min0(), "ZAIC peak width (one-sided, in the decision variable's units).", seed,
              default=peak),
            P("basewidth", clip_min0(), "ZAIC base width (one-sided, in the decision variable's units).", seed,
              default=base),
            P("summitdelta", clip_range(0, 100), "ZAIC summit delta, in utility units.", seed, default=delta),
            P(f"{var_name}_mismatch_var", var(empty="ok"), "Variable posting the mismatch to the summit (today's "
              "helm); empty posts none.", ""),
            *extra,
        ),
        doc=doc,
        seed=seed,
        constraints=(constant_duration(),),
    )


CONSTANT_DEPTH = _constant("BHV_ConstantDepth", "depth", clip_min0("m"), "m", ("3", "100", "50"), "L5068-5106",
                           "A preference for one depth.")
CONSTANT_HEADING = _constant(
    "BHV_ConstantHeading", "heading",
    HelmNumber(unit="degrees"), "degrees", ("10", "170", "25"), "L5107-5147", "A preference for one heading.",
    (P("complete_thresh", anynum("degrees"), "Complete when within this of the heading (today's helm).", ""),))
CONSTANT_SPEED = _constant("BHV_ConstantSpeed", "speed", clip_min0("m/s"), "m/s", ("0", "0.2", "0"), "L5148-5190",
                           "A preference for one speed.")

GOTO_DEPTH = Schema(
    "BHV_GoToDepth",
    (
        P("depth", HelmCustom(values.parse_depth_levels, "`depth,seconds:depth,seconds:...`",
                              "refuses a level that is not `depth` or `depth,seconds` with plain numbers >= 0; "
                              "accepts an empty list, then crashes when the behavior runs (an error here)"),
          "Target depths and hold times.", "L5191-5237"),
        P("capture_delta", nonneg("m"), "A depth is achieved within this distance.", "L5191-5237",
          aliases=("arrival_delta",), default="1"),
        P("capture_flag", HelmText(what="name", empty="warn", white="ok",
                                   warn_why="the counter is posted to `GTD_`"),
          "Counter variable (posted with a GTD_ prefix).", "L5191-5237", aliases=("arrival_flag",)),
        P("repeat", HelmNumber(allowed=NONNEG, integer=True), "Extra passes through the list.", "L5191-5237",
          default="0"),
    ),
    doc="Work through a list of (depth, hold time) targets.",
    seed="L5191-5237, L11199-11270",
    constraints=(needs_any(("depth",), "the behavior has no depth targets"),),
    retired=(("depths", "today's helm calls it `depth`"),),
)

MEMORY_TURN_LIMIT = Schema(
    "BHV_MemoryTurnLimit",
    (
        P("memory_time", nonneg("s"), "Length of the heading history.", "L5238-5290"),
        P("turn_range", strict_range(0, 180, "degrees"), "Allowed deviation from the average heading.", "L5238-5290"),
    ),
    doc="Stop turns that would bring the vehicle back across its own recent path.",
    seed="L5238-5290, L11272-11317",
    constraints=(needs("memory_time", "the behavior never produces a function", anchor="name"),
                 needs("turn_range", "the behavior never produces a function", anchor="name")),
)

STATION_KEEP = Schema(
    "BHV_StationKeep",
    (
        P("station_pt", PointKind(), "Fixed station point `x,y`.", "L5323-5341", aliases=("point",)),
        P("center_activate", TRUEFALSE, "Use the vehicle's position on entering running.", "L5323-5341",
          default="false"),
        P("inner_radius", positive("m"), "Inside this radius the preferred speed is 0.", "L5323-5341", default="4"),
        P("outer_radius", positive("m"), "Between inner and outer the speed rises linearly.", "L5323-5341",
          default="15"),
        P("outer_speed", positive("m/s"), "Preferred speed at the outer radius.", "L5323-5341", default="1.2"),
        P("transit_speed", positive("m/s"), "Preferred speed beyond the outer radius.", "L5323-5341",
          aliases=("extra_speed",), default="2.5"),
        P("swing_time", clip_range(0, 60, "s"), "Seconds the station point follows the vehicle after "
          "centre-activation.", "L5323-5341", default="0"),
        P("hibernation_radius", HelmNumber(allowed=POSITIVE, words=("off", "-1"), unit="m"),
          "Drift radius of the passive (hibernation) mode; `off` or -1 turns it off.", "L5341"),
        P("visual_hints", HelmCustom(loose_hints({"vertex_color": "color", "edge_color": "color",
                                                  "label_color": "color", "edge_size": "number",
                                                  "vertex_size": "number"}), "`key=value, ...`",
                                     "always accepted; ignores unknown or bad hints (a warning)"),
          "Rendering hints (colours, sizes).", "", repeatable=True),
    ),
    doc="Hold station at a point, with speed falling with distance.",
    seed="L5291-5507, L11319-11381",
    constraints=(at_most("inner_radius", "outer_radius", "today's helm then sets both radii to the inner value",
                         severity="warning"), station_point(), station_point_ignored()),
    retired=(("center_active", "today's helm calls it `center_activate`"),
             ("station_point", "today's helm calls it `station_pt` (or `point`)"),
             ("passive_station_radius", "today's helm calls it `hibernation_radius`"),
             ("passive_station_variable", "today's helm has no such variable; drop the line")),
)

TIMER = Schema(
    "BHV_Timer",
    (
        P("status_suffix", HelmText(what="suffix", empty="crash", white="refuse",
                                    crash_why="today's helm aborts at start on an empty status_suffix"),
          "Suffix for TIMER_IDLE / TIMER_RUNNING (today's helm).", "", helm="a `_` is put in front when missing"),
        P("var_status_running", var(empty="ok"), "Variable for the running seconds (today's helm).", ""),
        P("var_status_idle", var(empty="ok"), "Variable for the idle seconds (today's helm).", ""),
    ),
    doc="No function: conditions -> duration -> endflags, a timer between two events.",
    seed="L5508-5519, L11383-11422",
)

BEARING_LINE = Schema(
    "BHV_BearingLine",
    (
        P("bearing_point", PointKind(), "Point the line points to.", "L6983-6993"),
        P("line_pct", clip_range(0, 100), "Line length as a percentage of the distance to the point.", "L6983-6993"),
        P("show_pt", SETBOOL, "Also post the point.", "L6983-6993"),
    ),
    doc="No function: posts a line from the vehicle toward a point.",
    seed="L3984-3993, L6934-7167",
)

# ---------------------------------------------------------------------------------------------
# Contact behaviors (seed §9; seed-behaviors.md §11)

AVOID_COLLISION = Schema(
    "BHV_AvoidCollision",
    (
        *CONTACT,
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0.", "L11430-11450", default="200"),
        P("pwt_inner_dist", nonneg("m"), "Inside this range the weight is the full priority.", "L11430-11450",
          default="50"),
        P("pwt_grade", HelmEnum(("linear", "quadratic", "quasi")), "How the weight falls from inner to outer.",
          "L5777-5814", default="linear"),
        P("completed_dist", nonneg("m"), "Beyond this range the behavior completes and dies.", "L11430-11450",
          default="500"),
        P("min_util_cpa_dist", nonneg("m"), "A CPA at or below this is a collision.", "L5818-5823", default="10"),
        P("max_util_cpa_dist", nonneg("m"), "A CPA at or above this gets full utility.", "L5818-5823",
          default="75"),
        P("contact_type_required", HelmText(what="vehicle type", empty="refuse", white="ok"),
          "Only contacts of this type (today's helm; the same as match_type).", ""),
        P("collision_depth", atof_num(POSITIVE, "m"), "Depth below which the contact is no threat (today's helm).",
          "", domain_var="depth", domain_rule="needs+ignore-high",
          helm="refused when the helm has no `depth` domain; ignored at or beyond its upper end"),
        P("no_alert_request", SETBOOL, "Do not ask the contact manager for alerts (today's helm).", ""),
        *(P(n, SETBOOL, "Option of today's helm.", "") for n in (
            "use_refinery", "can_disable", "check_plateaus", "check_validity", "verbose")),
        *(P(n, nonneg(), "Option of today's helm.", "") for n in ("pcheck_thresh", "roc_max_dampen", "roc_max_heighten")),
    ),
    doc="Penalise moves whose closest point of approach to the contact is small.",
    seed="L5701-5841, L11424-11494",
    constraints=(
        pair_adjusts("pwt_inner_dist", "pwt_outer_dist"),
        pair_adjusts("min_util_cpa_dist", "max_util_cpa_dist"),
        completes_before_weight(),
        contact_needed(),
    ),
    retired=(("all_clear_distance", "today's helm calls it `completed_dist`"),),
)

CUT_RANGE = Schema(
    "BHV_CutRange",
    (
        *CONTACT,
        P("giveup_range", nonneg("m"), "At or beyond this range the behavior stops pursuing; 0 = never.",
          "L11510-11525", aliases=("giveup_dist",), default="0"),
        P("patience", strict_range(0, 100), "0: aim at the contact; 100: aim at the CPA point.", "L5900-5913",
          default="0"),
        P("max_patience", strict_range(0, 100), "Upper limit of patience (today's helm).", ""),
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is full (Table 19).", "L5861-5863"),
        P("pwt_inner_dist", nonneg("m"), "Inside this range the weight is 0 (Table 19).", "L5861-5863"),
        _flags("giveupflag", "Posted when the behavior gives up (today's helm).", "", underscore=False),
        _flags("pursueflag", "Posted when the behavior starts pursuing (today's helm).", "", underscore=False),
    ),
    doc="Close the range to a contact.",
    seed="L5842-5913, L11496-11549",
    constraints=(pair_adjusts("pwt_inner_dist", "pwt_outer_dist"), contact_needed()),
    retired=(("dist_priority_interval", "today's helm takes `pwt_inner_dist` and `pwt_outer_dist`"),
             ("giveupdist", "today's helm calls it `giveup_dist` (or `giveup_range`)"),
             ("give_up_range", "today's helm calls it `giveup_range` (or `giveup_dist`)")),
)

SHADOW = Schema(
    "BHV_Shadow",
    (
        *CONTACT,
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0 (Table 21).", "L5922-5926"),
        P("heading_peakwidth", nonneg("degrees"), "Peak width of the course ZAIC.", "L11560-11575",
          aliases=("hdg_peakwidth",), default="20"),
        P("heading_basewidth", nonneg("degrees"), "Base width of the course ZAIC.", "L11560-11575",
          aliases=("hdg_basewidth",), default="160"),
        P("speed_peakwidth", nonneg("m/s"), "Peak width of the speed ZAIC.", "L11560-11575",
          aliases=("spd_peakwidth",), default="0.1"),
        P("speed_basewidth", nonneg("m/s"), "Base width of the speed ZAIC.", "L11560-11575",
          aliases=("spd_basewidth",), default="2.0"),
    ),
    doc="Match the contact's course and speed.",
    seed="L5914-5962, L11551-11600",
    constraints=(contact_needed(),),
    retired=(("max_range", "today's helm has no max_range: use a condition (or pwt_outer_dist) instead"),),
)

TRAIL = Schema(
    "BHV_Trail",
    (
        *CONTACT,
        P("trail_range", nonneg("m"), "Distance from the contact to the trail point.", "L11610-11630", default="50"),
        P("trail_angle", anynum("degrees"), "Angle of the trail point from the contact (180 = behind).",
          "L11610-11630", default="180", helm="folded into (-180, 180]"),
        P("trail_angle_type", HelmEnum(("relative", "absolute")), "Angle measured from the contact's heading, or "
          "true.", "L11610-11630", default="relative"),
        P("radius", nonneg("m"), "Inside this distance from the trail point, shadow the contact.", "L11610-11630",
          default="5"),
        P("nm_radius", nonneg("m"), "Inside this distance, blend toward the contact's speed.", "L11610-11630",
          default="20"),
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0 (Table 22).", "L5983-5985"),
        P("mod_trail_range", atof_num(unit="m"), "Change the trail range (today's helm).", ""),
        P("mod_trail_range_pct", atof_num(POSITIVE), "Change the trail range by a percentage (today's helm).", ""),
        P("post_trail_dist_on_idle", SETBOOL, "Post the trail distance while idle (today's helm).", ""),
        P("no_alert_request", SETBOOL, "Do not ask the contact manager for alerts (today's helm).", ""),
    ),
    doc="Follow the contact at a set offset.",
    seed="L5963-6035, L11602-11692",
    constraints=(at_most("radius", "nm_radius", "the speed blend zone lies inside the shadow zone and never applies",
                         severity="warning"), contact_needed()),
    retired=(("max_range", "today's helm has no max_range: use a condition (or pwt_outer_dist) instead"),),
)

# ---------------------------------------------------------------------------------------------
# Registry

MODELLED: tuple[Schema, ...] = (
    WAYPOINT, OPREGION, LOITER, PERIODIC_SPEED, PERIODIC_SURFACE, CONSTANT_DEPTH, CONSTANT_HEADING,
    CONSTANT_SPEED, GOTO_DEPTH, MEMORY_TURN_LIMIT, STATION_KEEP, TIMER, AVOID_COLLISION, CUT_RANGE, SHADOW,
    TRAIL, BEARING_LINE,
)
# Today's behaviors that the manual does not describe: one module each in ivpc.schemas.bhv, and
# one entry each here.
TODAYS: tuple[Schema, ...] = (
    LEG_RUN,
    ZIG_ZAG,
    FIXED_TURN,
    HS_LINE,
    *avoid_obstacle.SCHEMAS,
    *op_region_v24.SCHEMAS,
    *op_region_recover.SCHEMAS,
    *limits.SCHEMAS,
    *avd_colregs.SCHEMAS,
    *convoy.SCHEMAS,
    *pmodel_view.SCHEMAS,
    *abort_to_point.SCHEMAS,
    *test_failure.SCHEMAS,
)
CONTACT_BEHAVIORS = frozenset({"BHV_AvoidCollision", "BHV_CutRange", "BHV_Shadow", "BHV_Trail",
                               *(s.name for s in (*avd_colregs.SCHEMAS, *convoy.SCHEMAS))})


def with_general(schema: Schema) -> Schema:
    """The schema with the general IvPBehavior parameters it does not define itself."""
    own = {spec.name for spec in schema.params}
    general = tuple(spec for spec in GENERAL if spec.name not in own)
    return Schema(schema.name, (*general, *schema.params), doc=schema.doc, seed=schema.seed,
                  constraints=schema.constraints, retired=schema.retired, retired_from=schema.retired_from)


BEHAVIOR_SCHEMAS: dict[str, Schema] = {schema.name: with_general(schema) for schema in (*MODELLED, *TODAYS)}
# The general parameters alone: what the helm checks for every behavior type.
GENERAL_SCHEMA = Schema("IvPBehavior", GENERAL, doc="The parameters every behavior takes.")

# Behavior types of today's MOOS-IvP (static factory, 46 kinds, plus the dynamically loaded ones
# found in the corpus; upstream-parsing.md §3.5, §8.4) whose parameters are not modelled yet.
KNOWN_UNMODELLED: frozenset[str] = frozenset(
    "BHV_" + n for n in (
        "LegRun", "ZigZag", "FullStop", "FixTurn", "FixedTurn",
        "MaintainHeading", "RStationKeep", "HSLine", "HeadingChange",
        "Hysteresis", "Attractor", "RubberBand", "HeadingBias", "AvdColregsV26",
        # Built from source but only loadable dynamically (IVP_BEHAVIOR_DIRS).
        "HeadingHysteresis", "RangePulse", "TimeOut", "HAttractor",
    )
) - BEHAVIOR_SCHEMAS.keys()

_BUILTIN = frozenset(BEHAVIOR_SCHEMAS) | KNOWN_UNMODELLED


def installed_plugins() -> plugins.Plugins:
    """The behavior plugins installed (ivpc.schemas.plugins); none may replace a known type."""
    return plugins.plugins(_BUILTIN)


def behavior_schema(behavior_type: str) -> Schema | None:
    """The schema of a behavior type: a built-in one, else an installed plugin's (with the general
    parameters added), else None."""
    schema = BEHAVIOR_SCHEMAS.get(behavior_type)
    if schema is not None:
        return schema
    found = installed_plugins().loaded.get(behavior_type)
    if found is None:
        return None
    wrapped = _PLUGIN_SCHEMAS.get(id(found.plugin))
    if wrapped is None or wrapped[0] is not found.plugin:
        wrapped = _PLUGIN_SCHEMAS[id(found.plugin)] = (found.plugin, with_general(found.plugin.schema))
    return wrapped[1]


_PLUGIN_SCHEMAS: dict[int, tuple[plugins.BehaviorPlugin, Schema]] = {}


def parse_behavior_param(behavior_type: str, name: str, value: str) -> tuple[object | None, str | None]:
    """Parse and validate one parameter of one behavior, as the helm does for `updates` posts.

    Returns (typed value, None) on success and (None, message) on failure; the typed value is what
    today's helm uses (a clipped number, a keyword, `IGNORED` for a line it accepts and ignores).
    For behavior types whose parameters are not modelled only the general IvPBehavior parameters
    are checked (the raw text is returned for the others); `condition` values are not checked here.
    """
    schema = behavior_schema(behavior_type)
    if schema is None:
        if GENERAL_SCHEMA.lookup(name.strip().removeprefix("_")) is None:
            return value.strip(), None
        schema = GENERAL_SCHEMA
    spec = schema.lookup(name.strip().removeprefix("_"))
    if spec is None:
        return None, f"`{name.strip()}` is not a parameter of {behavior_type}"
    parsed: ParseResult[object] = spec.kind.parse(value)
    if isinstance(parsed, Invalid):
        if parsed.warning_only:
            return (parsed.value if parsed.value is not None else value.strip()), None
        return None, f"`{spec.name}`: {parsed.message}"
    return parsed.value, None


def parse_behavior_update(behavior_type: str, text: str) -> tuple[list[tuple[str, object]], list[str]]:
    """An `updates` post for one behavior: the (name, typed value) pairs that apply and the
    messages of those that do not, in order. The helm applies the good pairs and reports the bad
    ones in one BHV_WARNING (seed L3541)."""
    split = values.split_updates(text)
    if isinstance(split, Invalid):
        return [], [split.message]
    good: list[tuple[str, object]] = []
    bad: list[str] = []
    for name, value in split.value:
        typed, error = parse_behavior_param(behavior_type, name, value)
        if error is not None:
            bad.append(error)
        else:
            good.append((name, typed))
    return good, bad
