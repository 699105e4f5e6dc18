"""Parameter schemas of the IvP behaviors in the manual (seed §7-§9, Appendix B).

Sources: shared/notes/seed-behaviors.md (§2 general parameters, §10-§11 behaviors, §12 defaults,
§14 conflicts) with the seed line numbers in `seed=`, and, where the manual is silent or today's
helm accepts more names, upstream-parsing.md §3.5 / upstream-runtime.md §4 and the parameter
inventory of today's behaviors in shared/corpus/language-server-examples/all_behaviors.bhv.

Parameter names are case-insensitive and one leading `_` is ignored (today's `IvPBehavior::
setParam`). Values are checked by kind; `condition` values are left to the logic rules.
"""

from __future__ import annotations

from collections.abc import Callable

from ivpc.ir import values
from ivpc.ir.values import Invalid, NumberRange, ParseResult
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import (
    Bool,
    ConditionText,
    Custom,
    Duration,
    Enum,
    FlagKind,
    Integer,
    Kind,
    Number,
    NumberOrToken,
    OneOf,
    Pair,
    PointKind,
    PolygonKind,
    SegListKind,
    StrictBool,
    Templating,
    Text,
    VarName,
    between,
    nonneg,
    positive,
)

P = ParamSpec


def _flags(name: str, doc: str, seed: str, extra: tuple[str, ...] = ()) -> ParamSpec:
    """A flag parameter; today's helm also takes the `_flag` spelling (`end_flag`, seed L11422)."""
    base = name[: -len("flag")]
    # `breached_poly_flag` is already the `_flag` spelling: no `breached_poly__flag` alias.
    spelling = () if "_flag" in name else (f"{base}_flag",)
    return P(name, FlagKind(), doc, seed, aliases=(*spelling, *extra), repeatable=True)


# ---------------------------------------------------------------------------------------------
# General IvPBehavior parameters (seed-behaviors.md §2; Table 6 L4095-4129)

GENERAL: tuple[ParamSpec, ...] = (
    # The characters and uniqueness of names are checked by the structural rules (S201/S202);
    # the runtime validates spawned names with ivpc.ir.values.parse_behavior_name.
    P("name", Text("behavior name (letters, digits, `_-[]()#@+`)"),
      "Unique instance name; keys posts, life events and spawning.", "L3399-3410", aliases=("descriptor",)),
    P("priority", nonneg(), "Priority weight of the objective function.", "L3417-3422",
      aliases=("pwt", "priwt"), default="100"),
    P("duration", Duration(), "Seconds until the behavior completes; none by default.", "L3411-3416, L3547-3576"),
    P("duration_status", VarName(), "Variable that receives the seconds remaining while running.", "L3469-3472"),
    P("duration_reset", FlagKind(), "`VAR=value` that restarts the duration clock when posted.", "L3571-3576"),
    P("duration_idle_decay", Bool(), "If false the duration clock stops while idle.", "L3565-3569", default="true"),
    P("post_mapping", Custom(values.parse_post_mapping, "`VAR,NEWVAR` (or `VAR,SILENT`)"),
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
    P("updates", VarName(lenient=True), "Variable carrying runtime parameter updates and spawn requests.",
      "L3495-3545"),
    P("nostarve", Custom(values.parse_nostarve, "`VAR, ..., seconds`"),
      "Staleness limit on variables; a stale one makes the helm halt.", "L3594-3606", aliases=("no_starve",)),
    P("perpetual", StrictBool(), "If true the behavior survives completion.", "L3578-3592", default="false"),
    P("templating", Templating(), "`disallow` (static), `clone` or `spawn` (dynamic instances).", "L3945-3972",
      default="disallow"),
    P("max_spawnings", Integer(NumberRange(low=0.0)), "Maximum number of spawned instances; 0 = no limit (today's helm).", ""),
    P("comms_policy", Enum(("open", "lean", "dire")), "Comms policy under which the behavior posts (today's helm).", ""),
    P("build_info", Text(), "IvP build options for the behavior's function (today's helm).", ""),
    P("precision", Text(), "Precision hint of the IvP build (today's helm).", ""),
)

# Shared by the contact behaviors (IvPContactBehavior; seed-behaviors.md §11.1, Table 16).
CONTACT: tuple[ParamSpec, ...] = (
    P("contact", Text("contact name"), "Name of the contact, as in NODE_REPORT NAME.", "L5570-5588"),
    P("extrapolate", Bool(), "Extrapolate the contact's position from its last report.", "L5589-5592",
      default="true"),
    P("decay", OneOf((Pair(ordered=True, allowed=NumberRange(low=0.0), what="start,end"), nonneg("s"))),
      "Seconds after the last report at which extrapolation speed starts to fall, and reaches 0.",
      "L5593-5606", default="0,0"),
    P("decay_end", nonneg("s"), "End of the extrapolation decay (today's helm).", ""),
    P("on_no_contact_ok", Bool(), "If false, a missing contact is an error (all-stop).", "L5607-5615",
      default="true"),
    P("time_on_leg", positive("s"), "Leg length of the CPA calculation.", "L5616-5625", default="60"),
    P("bearing_lines", Text("colour spec"), "Turns on the rendered bearing line and its colours.", "L5722, L11445",
      aliases=("bearing_line_config",), repeatable=True),
    P("bearing_line_show", Bool(), "Show the bearing line (today's helm).", ""),
    P("bearing_line_label_show", Text(), "Show the bearing-line label (today's helm).", ""),
    P("match_region", PolygonKind(), "Only contacts inside this convex region count (today's helm).", "",
      repeatable=True),
    P("ignore_region", PolygonKind(), "Contacts inside this convex region are ignored (today's helm).", "",
      repeatable=True),
    *(P(f"{side}_{what}", Text(), f"Contact filter on the {what} (today's helm).", "", repeatable=True)
      for side in ("match", "ignore") for what in ("name", "group", "type")),
    P("strict_ignore", Text(), "Contact filter strictness (today's helm).", ""),
    *(P(f"exit_on_filter_{what}", Bool(), f"Complete when the contact's {what} filter fails (today's helm).", "")
      for what in ("group", "region", "vtype")),
    P("post_per_contact_info", Bool(), "Post per-contact status (today's helm).", ""),
    P("cnflag", Text(), "Flag posted on contact events, e.g. CPA (today's helm).", "", repeatable=True),
    P("no_alert_request", Bool(), "Do not ask the contact manager for alerts (today's helm).", ""),
    P("use_plat_model", Bool(), "Use the platform-model CPA engine (today's helm).", ""),
    P("contact_type_required", Text(), "Contact type the behavior needs (today's helm).", ""),
)

_ZAIC = {
    "peakwidth": "ZAIC peak width (one-sided, in the decision variable's units).",
    "basewidth": "ZAIC base width (one-sided, in the decision variable's units).",
    "summitdelta": "ZAIC summit delta, in utility units [0, 100].",
}


def _zaic(peak: str, base: str, delta: str, seed: str, delta_name: str = "summitdelta",
          aliases: dict[str, tuple[str, ...]] | None = None) -> tuple[ParamSpec, ...]:
    extra = aliases or {}
    return (
        P("peakwidth", nonneg(), _ZAIC["peakwidth"], seed, default=peak, aliases=extra.get("peakwidth", ())),
        P("basewidth", nonneg(), _ZAIC["basewidth"], seed, default=base, aliases=extra.get("basewidth", ())),
        P(delta_name, between(0, 100), _ZAIC["summitdelta"], seed, default=delta, aliases=extra.get(delta_name, ())),
    )


def _visual_hints(seed: str = "") -> ParamSpec:
    return P("visual_hints", Custom(values.parse_key_values, "`key=value, ...`"),
             "Rendering hints (colours, sizes, labels).", seed, repeatable=True)


# ---------------------------------------------------------------------------------------------
# Constraints


def _num(v: Values, name: str) -> float | None:
    value = v.get(name)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def _fmt(x: float) -> str:
    return str(int(x)) if x.is_integer() else str(x)


def at_most(low: str, high: str, why: str, *, severity: str = "error", kind: str = "order") -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        a, b = _num(v, low), _num(v, high)
        if a is None or b is None or a <= b:
            return None
        a_note = "" if low in configured else ", the default"
        b_note = "" if high in configured else ", the default"
        return f"`{low}` ({_fmt(a)}{a_note}) is larger than `{high}` ({_fmt(b)}{b_note}): {why}"

    return Constraint(kind, check, anchor=low, hint=f"make {low} <= {high}", severity=severity,
                      doc=f"`{low}` <= `{high}`: {why}")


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


def needs(name: str, why: str, *, unless: Callable[[Values, frozenset[str]], bool] | None = None,
          anchor: str = "name") -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        if name in configured or (unless is not None and unless(v, configured)):
            return None
        return f"no `{name}` is set: {why}"

    return Constraint("missing", check, anchor=anchor, hint=f"set `{name}`", doc=f"`{name}` should be set: {why}")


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


def _spawned(v: Values, _configured: frozenset[str]) -> bool:
    return v.get("templating") in ("spawn", "clone") or "updates" in _configured


def contact_needed() -> Constraint:
    return needs("contact", "the behavior has no contact to act on and is neither a spawn template nor updatable",
                 unless=_spawned)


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
    return NumberOrToken(("forever",), Integer(NumberRange(low=0.0)))


# ---------------------------------------------------------------------------------------------
# Single-vehicle behaviors (seed §8; seed-behaviors.md §10)

WAYPOINT = Schema(
    "BHV_Waypoint",
    (
        P("points", SegListKind(specials=("empty",)), "Waypoints to visit in order.", "L4186-4221",
          aliases=("polygon",)),
        P("point", PointKind(), "A single waypoint `x,y`.", "L4186-4221"),
        P("order", Enum(("normal", "reverse", "toggle")), "Visit the list forwards or backwards.", "L4186-4221",
          default="normal"),
        P("repeat", rep_repeat(), "Extra passes over the list, or `forever`.", "L4273-4283", default="0"),
        P("speed", nonneg("m/s"), "Transit speed.", "L4186-4221", default="0"),
        P("capture_radius", nonneg("m"), "Arrival radius.", "L4287-4306", aliases=("radius",), default="0"),
        P("slip_radius", nonneg("m"), "Non-monotonic arrival radius.", "L4287-4306", aliases=("nm_radius",),
          default="0"),
        P("lead", Number(unit="m"), "Track-line following lead distance; -1 turns it off.", "L4308-4336",
          default="-1"),
        P("lead_damper", Number(unit="m"), "Cross-track distance inside which the lead is stretched.", "L4308-4336",
          default="-1"),
        P("lead_to_start", Bool(), "Track-line following on the first leg too.", "L4308-4336",
          deprecated=("lead_on_start",), default="false"),
        P("lead_condition", ConditionText(), "Condition under which the lead applies (today's helm).", ""),
        _flags("cycleflag", "Posted at the end of every pass through the list.", "L4186-4221"),
        _flags("wptflag", "Posted at every waypoint arrival (today's helm).", ""),
        P("post_suffix", Text(), "Suffix for WPT_STAT, WPT_INDEX and CYCLE_INDEX.", "L4207"),
        _visual_hints("L4186-4221"),
        P("capture_line", Enum(("true", "false", "absolute")), "Arrive when crossing the line through the waypoint "
          "(today's helm).", ""),
        P("speed_alt", Number(unit="m/s"), "Alternative speed (today's helm).", ""),
        P("use_alt_speed", Bool(), "Use `speed_alt` (today's helm).", ""),
        P("crs_spd_zaic_ratio", Number(), "Course/speed weight ratio, 1..99 (today's helm).", "",
          aliases=("patience",)),
        P("ipf_type", Enum(("zaic", "zaic_spd", "roc")), "How the objective function is built (today's helm).", "",
          aliases=("ipf-type",)),
        P("end_spd", Text(), "Slow-down near the final waypoint (today's helm).", ""),
        P("efficiency_measure", Text(), "Path efficiency measure (today's helm).", ""),
        P("xpoints", Text(), "Points to remove or special value (today's helm).", ""),
        P("newpt", PointKind(), "Add a waypoint (today's helm).", ""),
        P("currix", Integer(NumberRange(low=0.0)), "Set the current waypoint index (today's helm).", ""),
        *(P(n, Bool(), "Option of today's helm.", "") for n in (
            "wptflag_on_start", "eager_prev_index_flag", "reset_on_idle", "draw_path_loop")),
        *(P(n, Text(), "Option of today's helm.", "") for n in ("greedy_tour", "shortest_tour")),
        *(P(n, VarName(), "Status variable name (today's helm).", "") for n in (
            "cycle_index_var", "wpt_index_var", "wpt_status_var", "wpt_dist_to_next", "wpt_dist_to_prev",
            "wpt_index", "wpt_status")),
    ),
    doc="Visit a list of waypoints in order, optionally following the track-line between them.",
    seed="L4156-4425, L10648-10750",
    constraints=(slip_vs_capture(), needs_any(("points", "point"), "the behavior has nothing to visit"),
                 repeat_makes_perpetual()),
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
        _visual_hints("L4486-4504"),
        P("reset_var", VarName(), "Variable that resets the monitor (today's helm).", ""),
        P("soft_poly_breach", Bool(), "On a breach, post manual override instead of an error (today's helm).", ""),
        *(_flags(f"breached_{what}_flag", f"Posted on a {what} breach (today's helm).", "")
          for what in ("poly", "time", "depth", "altitude")),
    ),
    doc="Safety monitor: region, time, depth and altitude limits; errors (all-stop) on a breach.",
    seed="L4426-4574, L10751-10807",
)

LOITER = Schema(
    "BHV_Loiter",
    (
        P("polygon", PolygonKind(), "Convex polygon to go round.", "L4600-4628"),
        P("speed", nonneg("m/s"), "Desired speed.", "L4600-4628", default="0"),
        P("capture_radius", nonneg("m"), "Arrival radius.", "L4600-4628", aliases=("radius",), default="0"),
        P("slip_radius", nonneg("m"), "Non-monotonic arrival radius.", "L4600-4628", aliases=("nm_radius",),
          default="0"),
        P("clockwise", Enum(("true", "false", "best")), "Direction round the polygon.", "L4749-4778", default="true"),
        P("acquire_dist", nonneg("m"), "Width of the stable zone around the polygon edge.", "L4780-4851",
          aliases=("acquire_distance",), default="10"),
        P("center_activate", Bool(), "Re-centre the polygon on the vehicle at each idle->running.", "L4700-4745",
          default="false"),
        P("center_assign", PointKind(specials=("present_position",)), "Move the polygon's centre.", "L4700-4745"),
        P("xcenter_assign", Number(unit="m"), "Move the centre along x only.", "L4700-4745"),
        P("ycenter_assign", Number(unit="m"), "Move the centre along y only.", "L4700-4745"),
        P("spiral_factor", Number(), "Degree of spiralling when activated at the centre.", "L10834"),
        P("post_suffix", Text(), "Suffix `_<SUFFIX>` for the LOITER_* variables.", "L4883-4889"),
        _visual_hints("L6288-6290"),
        P("patience", Number(), "Course/speed weight ratio (today's helm).", ""),
        P("ipf_type", Enum(("zaic", "zaic_spd")), "How the objective function is built (today's helm).", "",
          aliases=("ipf-type",)),
        P("mod_poly_rad", Number(), "Change the polygon radius (today's helm).", ""),
        P("slingshot", Number(), "Option of today's helm.", ""),
        P("speed_alt", Number(unit="m/s"), "Alternative speed (today's helm).", ""),
        P("use_alt_speed", Bool(), "Use `speed_alt` (today's helm).", ""),
    ),
    doc="Go round a convex polygon again and again, re-acquiring it after leaving.",
    seed="L4575-4889, L10808-10898",
    constraints=(slip_vs_capture(), needs_any(("polygon",), "the behavior has no polygon to loiter on")),
)

PERIODIC_SPEED = Schema(
    "BHV_PeriodicSpeed",
    (
        P("period_busy", nonneg("s"), "Length of the busy period.", "L10900-10930", default="0",
          deprecated=("period_length",)),
        P("period_lazy", nonneg("s"), "Length of the lazy period.", "L10900-10930", default="0",
          deprecated=("period_gap",)),
        P("period_speed", nonneg("m/s"), "Speed summit while busy.", "L10900-10930", default="0"),
        *_zaic("0", "0", "25", "L10900-10930", delta_name="summit_delta",
               aliases={"peakwidth": ("zaic_peakwidth", "period_peakwidth"),
                        "basewidth": ("zaic_basewidth", "period_basewidth"),
                        "summit_delta": ("zaic_summit_delta",)}),
        P("initially_busy", Bool(), "Start in busy mode.", "L10900-10930", default="false"),
        P("reset_upon_running", Bool(), "Reset the mode and timers on each entry into running.", "L4944-4964",
          default="true", deprecated=("reset_on_idle",)),
    ),
    doc="Push speed toward a value for a busy period, then leave it alone for a lazy period.",
    seed="L4890-4979, L10900-10957",
)

PERIODIC_SURFACE = Schema(
    "BHV_PeriodicSurface",
    (
        P("period", positive("s"), "Length of the WAITING countdown.", "L10970-10990", default="300"),
        P("mark_variable", VarName(), "Variable whose change is the mark that restarts the period.", "L5029-5034",
          default="GPS_UPDATE_RECEIVED"),
        P("acomms_mark_variable", VarName(), "Variable that resets the acomms period clock.", "L10970-10990"),
        P("max_time_at_surface", nonneg("s"), "Longest wait at the surface.", "L10980", default="300"),
        P("ascent_speed", Number(unit="m/s"), "Starting speed for the ascent; default the current speed.",
          "L10970-10990"),
        P("ascent_grade", Enum(("fullspeed", "linear", "quadratic", "quasi")), "How speed falls on the way up.",
          "L5048-5060", default="linear"),
        P("zero_speed_depth", nonneg("m"), "Depth at which the desired speed reaches 0.", "L5048-5060", default="0"),
        P("pending_status_var", VarName(), "Receives the WAITING seconds left.", "L10970-10990",
          aliases=("pending_status_variable",), deprecated=("status_variable",), default="PENDING_SURFACE"),
        P("atsurface_status_var", VarName(), "Receives the seconds spent at the surface.", "L10970-10990",
          aliases=("atsurface_status_variable",), default="TIME_AT_SURFACE"),
        P("speed_to_surface", nonneg("m/s"), "Ascent speed (today's helm).", ""),
    ),
    doc="Bring the vehicle to the surface periodically and wait there for a mark.",
    seed="L4980-5067, L10959-11038",
)


def _constant(name: str, var: str, var_kind: Kind, unit: str, zaic: tuple[str, str, str], seed: str,
              doc: str, extra: tuple[ParamSpec, ...] = ()) -> Schema:
    return Schema(
        name,
        (
            P(var, var_kind, f"Summit: the preferred {var} ({unit}).", seed, default="0"),
            *_zaic(*zaic, seed),
            P(f"{var}_mismatch_var", VarName(), "Variable posting the mismatch to the summit (today's helm).", ""),
            *extra,
        ),
        doc=doc,
        seed=seed,
        constraints=(constant_duration(),),
    )


CONSTANT_DEPTH = _constant("BHV_ConstantDepth", "depth", nonneg("m"), "m", ("3", "100", "50"), "L5068-5106",
                           "A preference for one depth.")
CONSTANT_HEADING = _constant("BHV_ConstantHeading", "heading", Number(unit="degrees"), "degrees", ("10", "170", "25"),
                             "L5107-5147", "A preference for one heading.",
                             (P("complete_thresh", nonneg("degrees"), "Complete when within this of the heading "
                                "(today's helm).", ""),))
CONSTANT_SPEED = _constant("BHV_ConstantSpeed", "speed", nonneg("m/s"), "m/s", ("0", "0.2", "0"), "L5148-5190",
                           "A preference for one speed.")

GOTO_DEPTH = Schema(
    "BHV_GoToDepth",
    (
        P("depth", Custom(values.parse_depth_levels, "`depth,seconds:depth,seconds:...`"),
          "Target depths and hold times.", "L5191-5237", aliases=("depths",)),
        P("capture_delta", positive("m"), "A depth is achieved within this distance.", "L5191-5237",
          aliases=("arrival_delta",), default="1"),
        P("capture_flag", OneOf((VarName(), FlagKind())), "Counter variable (posted with a GTD_ prefix).",
          "L5191-5237", aliases=("arrival_flag",)),
        P("repeat", Integer(NumberRange(low=0.0)), "Extra passes through the list.", "L5191-5237", default="0"),
        P("basewidth", nonneg("m"), "ZAIC base width (today's helm).", ""),
        P("peakwidth", nonneg("m"), "ZAIC peak width (today's helm).", ""),
    ),
    doc="Work through a list of (depth, hold time) targets.",
    seed="L5191-5237, L11199-11270",
    constraints=(needs_any(("depth",), "the behavior has no depth targets"),),
)

MEMORY_TURN_LIMIT = Schema(
    "BHV_MemoryTurnLimit",
    (
        P("memory_time", positive("s"), "Length of the heading history.", "L5238-5290"),
        P("turn_range", between(0, 180, "degrees"), "Allowed deviation from the average heading.", "L5238-5290"),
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
        P("center_activate", Bool(), "Use the vehicle's position on entering running.", "L5323-5341",
          default="false", deprecated=("center_active",)),
        P("inner_radius", nonneg("m"), "Inside this radius the preferred speed is 0.", "L5323-5341", default="4"),
        P("outer_radius", nonneg("m"), "Between inner and outer the speed rises linearly.", "L5323-5341",
          default="15"),
        P("outer_speed", nonneg("m/s"), "Preferred speed at the outer radius.", "L5323-5341", default="1.2"),
        P("transit_speed", nonneg("m/s"), "Preferred speed beyond the outer radius.", "L5323-5341",
          aliases=("extra_speed",), default="2.5"),
        P("swing_time", between(0, 60, "s", clipped=True), "Seconds the station point follows the vehicle after "
          "centre-activation.", "L5323-5341", default="0"),
        P("hibernation_radius", Number(unit="m"), "Drift radius of the passive (hibernation) mode.", "L5341",
          deprecated=("passive_station_radius",)),
        P("passive_station_variable", VarName(), "Variable receiving the passive-mode state.", "L11342",
          default="PSKEEP_MODE"),
        _visual_hints(),
    ),
    doc="Hold station at a point, with speed falling with distance.",
    seed="L5291-5507, L11319-11381",
    constraints=(at_most("inner_radius", "outer_radius", "today's helm then sets both radii to the inner value",
                         severity="warning"), station_point(), station_point_ignored()),
)

TIMER = Schema(
    "BHV_Timer",
    (
        P("status_suffix", Text(), "Suffix for TIMER_IDLE / TIMER_RUNNING (today's helm).", ""),
        P("var_status_running", VarName(), "Variable for the running seconds (today's helm).", ""),
        P("var_status_idle", VarName(), "Variable for the idle seconds (today's helm).", ""),
    ),
    doc="No function: conditions -> duration -> endflags, a timer between two events.",
    seed="L5508-5519, L11383-11422",
)

BEARING_LINE = Schema(
    "BHV_BearingLine",
    (
        P("bearing_point", PointKind(), "Point the line points to.", "L6983-6993"),
        P("line_pct", between(0, 100), "Line length as a percentage of the distance to the point.", "L6983-6993"),
        P("show_pt", Bool(), "Also post the point.", "L6983-6993"),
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
        P("pwt_grade", Enum(("linear", "quadratic", "quasi")), "How the weight falls from inner to outer.",
          "L5777-5814", default="linear"),
        P("completed_dist", nonneg("m"), "Beyond this range the behavior completes and dies.", "L11430-11450",
          default="500"),
        P("min_util_cpa_dist", nonneg("m"), "A CPA at or below this is a collision.", "L5818-5823", default="10"),
        P("max_util_cpa_dist", nonneg("m"), "A CPA at or above this gets full utility.", "L5818-5823",
          default="75"),
        *(P(n, Bool(), "Option of today's helm.", "") for n in (
            "use_refinery", "can_disable", "check_plateaus", "check_validity", "verbose")),
        *(P(n, Number(), "Option of today's helm.", "") for n in (
            "pcheck_thresh", "roc_max_dampen", "roc_max_heighten", "collision_depth")),
    ),
    doc="Penalise moves whose closest point of approach to the contact is small.",
    seed="L5701-5841, L11424-11494",
    constraints=(
        at_most("pwt_inner_dist", "pwt_outer_dist", "the weight ramp from inner to outer range is reversed"),
        at_most("min_util_cpa_dist", "max_util_cpa_dist", "utility would rise over a negative CPA interval"),
        completes_before_weight(),
        contact_needed(),
    ),
)

CUT_RANGE = Schema(
    "BHV_CutRange",
    (
        *CONTACT,
        P("dist_priority_interval", Pair(ordered=True, allowed=NumberRange(low=0.0)),
          "Weight 0 at or inside min, full priority at or beyond max.", "L5890-5899", default="0,0"),
        P("give_up_range", nonneg("m"), "At or beyond this range the behavior stops pursuing; 0 = never.",
          "L11510-11525", aliases=("giveup_range", "giveup_dist", "giveupdist"), default="0"),
        P("patience", between(0, 100, clipped=True), "0: aim at the contact; 100: aim at the CPA point.",
          "L5900-5913", default="0"),
        P("max_patience", between(0, 100, clipped=True), "Upper limit of patience (today's helm).", ""),
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is full (Table 19).", "L5861-5863"),
        P("pwt_inner_dist", nonneg("m"), "Inside this range the weight is 0 (Table 19).", "L5861-5863"),
        _flags("giveupflag", "Posted when the behavior gives up (today's helm).", ""),
        _flags("pursueflag", "Posted when the behavior starts pursuing (today's helm).", ""),
    ),
    doc="Close the range to a contact.",
    seed="L5842-5913, L11496-11549",
    constraints=(at_most("pwt_inner_dist", "pwt_outer_dist", "the weight ramp would be reversed", severity="warning"),
                 contact_needed()),
)

SHADOW = Schema(
    "BHV_Shadow",
    (
        *CONTACT,
        P("max_range", nonneg("m"), "Only produce a function with the contact within this range; 0 = always.",
          "L5938", default="0"),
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
)

TRAIL = Schema(
    "BHV_Trail",
    (
        *CONTACT,
        P("trail_range", nonneg("m"), "Distance from the contact to the trail point.", "L11610-11630", default="50"),
        P("trail_angle", Number(unit="degrees"), "Angle of the trail point from the contact (180 = behind).",
          "L11610-11630", default="180"),
        P("trail_angle_type", Enum(("relative", "absolute")), "Angle measured from the contact's heading, or true.",
          "L11610-11630", default="relative"),
        P("radius", nonneg("m"), "Inside this distance from the trail point, shadow the contact.", "L11610-11630",
          default="5"),
        P("nm_radius", nonneg("m"), "Inside this distance, blend toward the contact's speed.", "L11610-11630",
          default="20"),
        P("max_range", nonneg("m"), "Only produce a function with the contact within this range; 0 = always.",
          "L11610-11630", default="0"),
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0 (Table 22).", "L5983-5985"),
        P("mod_trail_range", Number(unit="m"), "Change the trail range (today's helm).", ""),
        P("mod_trail_range_pct", Number(), "Change the trail range by a percentage (today's helm).", ""),
        P("post_trail_dist_on_idle", Bool(), "Post the trail distance while idle (today's helm).", ""),
    ),
    doc="Follow the contact at a set offset.",
    seed="L5963-6035, L11602-11692",
    constraints=(at_most("radius", "nm_radius", "the speed blend zone lies inside the shadow zone and never applies",
                         severity="warning"), contact_needed()),
)

# ---------------------------------------------------------------------------------------------
# Registry

MODELLED: tuple[Schema, ...] = (
    WAYPOINT, OPREGION, LOITER, PERIODIC_SPEED, PERIODIC_SURFACE, CONSTANT_DEPTH, CONSTANT_HEADING,
    CONSTANT_SPEED, GOTO_DEPTH, MEMORY_TURN_LIMIT, STATION_KEEP, TIMER, AVOID_COLLISION, CUT_RANGE, SHADOW,
    TRAIL, BEARING_LINE,
)
CONTACT_BEHAVIORS = frozenset({"BHV_AvoidCollision", "BHV_CutRange", "BHV_Shadow", "BHV_Trail"})


def _with_general(schema: Schema) -> Schema:
    own = {spec.name for spec in schema.params}
    general = tuple(spec for spec in GENERAL if spec.name not in own)
    return Schema(schema.name, (*general, *schema.params), doc=schema.doc, seed=schema.seed,
                  constraints=schema.constraints)


BEHAVIOR_SCHEMAS: dict[str, Schema] = {schema.name: _with_general(schema) for schema in MODELLED}

# Behavior types of today's MOOS-IvP that the manual does not describe (static factory, 46 kinds,
# plus the dynamically loaded ones found in the corpus; upstream-parsing.md §3.5, §8.4): known
# types whose parameters are not modelled.
KNOWN_UNMODELLED: frozenset[str] = frozenset(
    "BHV_" + n for n in (
        "OpRegionRecover", "OpRegionV24", "LegRun", "ZigZag", "FullStop", "FixTurn", "FixedTurn", "Convoy",
        "MaxDepth", "MaxSpeed", "MaintainHeading", "RStationKeep", "TestFailure", "HSLine", "HeadingChange",
        "AvoidObstacle", "AvoidObstacleX", "AvoidObstacleV21", "Hysteresis", "Attractor", "RubberBand",
        "HeadingBias", "MinAltitudeX", "AvdColregsV17", "AvdColregsV19", "AvdColregsV22", "AvdColregsV26",
        "AvoidObstacleV24", "PModelView",
        # Built from source but only loadable dynamically (IVP_BEHAVIOR_DIRS).
        "HeadingHysteresis", "AbortToPoint", "RangePulse", "TimeOut", "HAttractor",
    )
)


def parse_behavior_param(behavior_type: str, name: str, value: str) -> tuple[object | None, str | None]:
    """Parse and validate one parameter of one behavior, as the helm does for `updates` posts.

    Returns (typed value, None) on success and (None, message) on failure. For behavior types whose
    parameters are not modelled, and for `condition` values, the raw text is returned unchecked.
    """
    schema = BEHAVIOR_SCHEMAS.get(behavior_type)
    if schema is None:
        return value.strip(), None
    spec = schema.lookup(name.strip().removeprefix("_"))
    if spec is None:
        return None, f"`{name.strip()}` is not a parameter of {behavior_type}"
    parsed: ParseResult[object] = spec.kind.parse(value)
    if isinstance(parsed, Invalid):
        if parsed.warning_only:
            return value.strip(), None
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
