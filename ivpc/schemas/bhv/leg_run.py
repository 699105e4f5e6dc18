"""BHV_LegRun: run back and forth along a leg between two points, turning at each end.

Facts from today's source (read, not copied): `BHV_LegRun::setParam` handles the speed, patience,
flag, engine and visual-hint parameters itself; the engine ones (`capture_radius`, `slip_radius`,
`capture_line`, `lead`, `lead_damper`, `repeat`) go to a WaypointEngineX (`lib_bhvutil`), and every
other name to the LegRun object (`lib_bhvutil/LegRun.cpp`), which refuses names it does not know
(`legflag`, `mid_pct`, `nm_radius` are refused: MALCONFIG). The behavior is perpetual unless
configured otherwise; `repeat` > 0 makes it perpetual again. Without both end points and both turn
radii the LegRun is invalid: the behavior posts "Invalid or unset legrun" and builds nothing.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.values import Invalid, NumberRange, Parsed, ParseResult, helm_split
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import IGNORED, HelmCustom, HelmEnum, HelmFlag, HelmNumber, PointKind, parse_hint_list
from ivpc.schemas.readers import (
    NONNEG,
    SETBOOL,
    anynum,
    anytext,
    atof_num,
    clip_range,
    nonneg,
    positive,
    strict_range,
)

P = ParamSpec


def bite(text: str, sep: str) -> tuple[str, str]:
    """The helm's `biteStringX`: the trimmed text before the first `sep`, and the trimmed rest."""
    left, _, rest = text.partition(sep)
    return condition.helm_trim(left), condition.helm_trim(rest)


def parse_leg(text: str) -> ParseResult[object]:
    """`leg = x=4,y=6,ang=64,len=80` or `leg = 4:6:64:80` (centre, compass angle, length > 0)."""
    raw = condition.helm_trim(text)
    hint = "write `leg = x=0,y=-50,ang=90,len=100` (centre, angle, length)"
    fields: dict[str, str] = {}
    if "x=" in raw:
        for part in helm_split(raw.lower(), ","):
            key, value = bite(part, "=")
            if key not in ("x", "y", "ang", "len"):
                return Invalid(f"`{part.strip()}` in `{raw}` is not one of x=, y=, ang=, len=", "leg", hint=hint)
            fields[key] = value
    else:
        parts = [condition.helm_trim(p) for p in helm_split(raw, ":")]
        if len(parts) != 4:
            return Invalid(f"`{raw}` is not `x:y:ang:len` or `x=..,y=..,ang=..,len=..`", "leg", hint=hint)
        fields = dict(zip(("x", "y", "ang", "len"), parts, strict=True))
    if not all(condition.is_number(fields.get(k, "")) for k in ("x", "y", "ang", "len")):
        return Invalid(f"`{raw}` needs four plain numbers: x, y, ang and len", "leg", hint=hint)
    centre_x, centre_y, angle, length = (condition.atof(fields[k]) for k in ("x", "y", "ang", "len"))
    if length <= 0:
        return Invalid(f"`{raw}`: the leg length must be > 0", "leg", hint=hint)
    return Parsed((centre_x, centre_y, angle, length))


def parse_shift_pt(text: str) -> ParseResult[object]:
    """`shift_pt = x=4,y=6`, `4,6` or `4:6`: the new centre of the leg."""
    raw = condition.helm_trim(text)
    keyed = {bite(part, "=")[0]: bite(part, "=")[1] for part in helm_split(raw, ",") if "=" in part}
    if condition.is_number(keyed.get("x", "")) and condition.is_number(keyed.get("y", "")):
        return Parsed((condition.atof(keyed["x"]), condition.atof(keyed["y"])))
    parts = [condition.helm_trim(p) for p in helm_split(raw.replace(",", ":"), ":")]
    if len(parts) != 2 or not all(condition.is_number(p) for p in parts):
        return Invalid(f"`{raw}` is not a point `x,y`, `x:y` or `x=..,y=..`", "point", hint="write e.g. `shift_pt = 50,-50`")
    return Parsed((condition.atof(parts[0]), condition.atof(parts[1])))


def parse_leg_speeds(text: str) -> ParseResult[object]:
    """`leg_spds`: `clear`, `reset`, or speeds (`N:speed` repeats one N times) to append, after
    `replace,` to replace the schedule. Parsed as (action, speeds)."""
    raw = "".join(condition.helm_trim(text).lower().split())
    if raw in ("clear", "reset"):
        return Parsed((raw, ()))
    action = "append"
    if raw.startswith("replace,"):
        action, raw = "replace", raw[len("replace,"):]
    speeds: list[float] = []
    hint = "write speeds >= 0 separated by commas, `N:speed` to repeat one, e.g. `leg_spds = 1.5, 2:2.5`"
    for item in helm_split(raw, ","):
        count_text, colon, speed_text = item.partition(":")
        if not colon:
            count_text, speed_text = "1", item
        if not condition.is_number(count_text) or not condition.is_number(speed_text):
            return Invalid(f"`{item}` in `{condition.helm_trim(text)}` is not a speed or `N:speed`", "list", hint=hint)
        count, speed = int(condition.atof(count_text)), condition.atof(speed_text)
        if count <= 0 or speed < 0:
            return Invalid(f"`{item}`: the count must be > 0 and the speed >= 0", "list", hint=hint)
        speeds.extend([speed] * count)
    return Parsed((action, tuple(speeds)))


def parse_repeat(text: str) -> ParseResult[object]:
    """WaypointEngineX `repeat`: `forever` (any case), or `atoi` of a plain number >= 0; other text
    is accepted and ignored."""
    raw = condition.helm_trim(text)
    if raw.lower() == "forever":
        return Parsed("forever")
    if not condition.is_number(raw):
        shown = f"`{raw}` is not a number" if raw else "an empty value"
        return Invalid(f"{shown}: today's helm ignores the line", "number", hint="write a whole number >= 0 or `forever`",
                       warning_only=True, value=IGNORED)
    number = int(condition.atof(raw))
    if number < 0:
        return Invalid(f"{raw} is out of range: allowed >= 0 (or `forever`)", "range", hint="write a whole number >= 0")
    return Parsed(number)


def _flag(name: str, doc: str, *aliases: str) -> ParamSpec:
    return P(name, HelmFlag(), doc, "", aliases=aliases, repeatable=True)


TURN_DIR = HelmEnum(("port", "star", "starboard", "toggle"))
_DIRS = "`port` or `star`/`starboard` (any case), or `toggle`"

# ---------------------------------------------------------------------------------------------
# Constraints


def _legrun_set(v: Values, configured: frozenset[str]) -> str | None:
    if "updates" in configured:
        return None
    points = ({"p1", "p2"} <= configured) or "leg" in configured
    radii = "turn_rad" in configured or {"turn1_rad", "turn2_rad"} <= configured
    missing = [what for what, ok in (("the two end points (`p1`, `p2` or `leg`)", points),
                                     ("both turn radii (`turn_rad`, or `turn1_rad` and `turn2_rad`)", radii)) if not ok]
    if not missing:
        return None
    return (f"no {' and no '.join(missing)}: today's LegRun is invalid, posts \"Invalid or unset legrun\" and "
            f"builds no objective function")


def _resume_mode(v: Values, _configured: frozenset[str]) -> str | None:
    if v.get("init_leg_mode") != "resume":
        return None
    return ("`init_leg_mode = resume` is accepted, but today's LegRun has no resume mode: it posts BHV_ERROR \"Bad "
            "init leg direction, check init_leg_mode param.\" when it starts, and the helm halts")


# Changes of the leg or of a radius that today's LegRun refuses while there is nothing to change.
_NEEDS_LEG = ("shift_pt", "leg_ang", "leg_ang_mod", "leg_len_mod")
_NEEDS_RADIUS = {"turn1_rad_mod": ("turn1_rad",), "turn2_rad_mod": ("turn2_rad",),
                 "turn_rad_mod": ("turn1_rad", "turn2_rad")}


def _change_without_base(v: Values, configured: frozenset[str]) -> str | None:
    leg = ({"p1", "p2"} <= configured) or "leg" in configured
    for name in _NEEDS_LEG:
        if name in configured and not leg:
            return f"`{name}` changes the leg, but no leg is set: today's helm refuses the line (MALCONFIG)"
    for name, radii in _NEEDS_RADIUS.items():
        if name in configured and "turn_rad" not in configured and not set(radii) <= configured:
            return f"`{name}` changes a turn radius that is not set: today's helm refuses the line (MALCONFIG)"
    return None


def _no_speed(v: Values, configured: frozenset[str]) -> str | None:
    if configured & {"speed", "leg_spds", "updates"}:
        return None
    return "no `speed` is set: the speed defaults to 0 and the vehicle does not move"


CONSTRAINTS = (
    Constraint("missing", _legrun_set, anchor="name", hint="set `p1`, `p2` and `turn_rad`",
               doc="Both end points and both turn radii must be set, else the behavior does nothing."),
    Constraint("no-effect", _resume_mode, anchor="init_leg_mode", hint="use fixed, close_turn or far_turn",
               severity="warning", doc="`init_leg_mode = resume` makes today's LegRun post BHV_ERROR."),
    Constraint("missing", _change_without_base, anchor="name", hint="set `p1` and `p2` (or `leg`) and the turn radii first",
               severity="error", doc="`shift_pt`, `leg_ang`, `leg_ang_mod` and `leg_len_mod` need the leg set first, "
               "`turn*_rad_mod` the radius (the helm refuses them otherwise; an `updates` post is judged when it "
               "arrives)."),
    Constraint("missing", _no_speed, anchor="name", hint="set `speed`",
               doc="Without `speed` (or `leg_spds`) the vehicle does not move."),
)

# ---------------------------------------------------------------------------------------------

LEG_RUN = Schema(
    "BHV_LegRun",
    (
        P("p1", PointKind(), "First end point of the leg.", "", deprecated=("vx1",)),
        P("p2", PointKind(), "Second end point of the leg.", "", deprecated=("vx2",)),
        P("leg", HelmCustom(parse_leg, "`x=..,y=..,ang=..,len=..` or `x:y:ang:len`",
                            "refuses other fields, values that are not plain numbers and a length <= 0"),
          "The leg by its centre, compass angle and length.", ""),
        P("leg_len", positive("m"), "Change the leg's length about its centre.", ""),
        P("leg_len_mod", anynum("m"), "Add to the leg's length.", "", helm="refused when the length would be <= 0"),
        P("leg_ang", anynum("degrees"), "Change the leg's compass angle about its centre.", ""),
        P("leg_ang_mod", anynum("degrees"), "Add to the leg's angle.", ""),
        P("shift_pt", HelmCustom(parse_shift_pt, "point `x,y`, `x:y` or `x=..,y=..`",
                                 "refuses anything but two plain numbers; refused before the leg is set"),
          "Move the leg's centre to this point.", ""),
        *(P(f"turn{n}_rad", positive("m"), f"Radius of the turn at p{n}.", "",
            helm="a radius below `turn_rad_min` is raised to it") for n in ("1", "2")),
        P("turn_rad", positive("m"), "Radius of both turns.", "", helm="a radius below `turn_rad_min` is raised to it"),
        P("turn_rad_min", positive("m"), "Smallest turn radius.", "", default="2"),
        *(P(f"turn{n}_rad_mod", anynum("m"), f"Add to the radius of turn {n or '1 and 2'}.", "",
            helm="refused when a radius would be <= 0") for n in ("1", "2", "")),
        *(P(f"turn{n}_ext", nonneg("m"), f"Distance the leg runs past p{n} before the turn.", "", default="0")
          for n in ("1", "2")),
        P("turn_ext", nonneg("m"), "Extension of both turns.", ""),
        *(P(f"turn{n}_ext_mod", anynum("m"), f"Add to the extension of turn {n or '1 and 2'}.", "",
            helm="refused when an extension would be < 0") for n in ("1", "2", "")),
        *(P(f"turn{n}_bias", clip_range(-100, 100), f"Bias of turn {n or '1 and 2'} in percent (widens one lobe).",
            "", default="0" if n else None) for n in ("1", "2", "")),
        *(P(f"turn{n}_bias_mod", anynum(), f"Add to the bias of turn {n or '1 and 2'}.", "",
            helm="the result is clipped into [-100, 100]") for n in ("1", "2", "")),
        *(P(f"turn{n}_dir", TURN_DIR, f"Direction of turn {n}: {_DIRS}.", "", default="port") for n in ("1", "2")),
        P("turn_dir", TURN_DIR, f"Direction of both turns: {_DIRS}.", ""),
        P("turn_pt_gap", HelmNumber(clip=NumberRange(low=0.5)), "Degrees between the turn's path points.", "",
          default="20"),
        P("id", anytext(), "An identifier of the leg (today's helm keeps it).", ""),
        P("speed", nonneg("m/s"), "Transit speed.", "", default="0", domain_var="speed", domain_rule="refuse-high",
          helm="refuses a speed above the helm's `speed` domain"),
        P("leg_spds", HelmCustom(parse_leg_speeds, "`clear`, `reset`, or `[replace,] speed, N:speed, ...`",
                                 "refuses an item that is not a number >= 0 or `N:speed` with N > 0; (a speed above "
                                 "the helm's domain is refused too, not checked by ivpc)"),
          "A schedule of leg speeds, one per leg; exhausted, the behavior returns to `speed`.", "", repeatable=True),
        P("leg_spds_repeat", SETBOOL, "Start the speed schedule over when it is exhausted.", "", default="false"),
        P("leg_spds_onturn", SETBOOL, "Keep the leg's speed in the turn that follows it.", "", default="false"),
        P("patience", clip_range(1, 99), "Course weight of the course/speed coupling, in percent.", "", default="50"),
        P("init_leg_mode", HelmEnum(("fixed", "close_turn", "far_turn", "resume"), case_sensitive=True),
          "First leg: `fixed` (leg 1, towards p1), `close_turn` (towards the nearer end), `far_turn` (towards the "
          "farther end).", "", default="fixed"),
        P("capture_radius", atof_num(NONNEG, "m"), "Arrival radius at the leg ends and the turn points.", "",
          aliases=("radius",), default="3"),
        P("slip_radius", atof_num(NONNEG, "m"), "Non-monotonic arrival radius.", "", default="15"),
        P("capture_line", HelmEnum(("true", "false", "absolute")), "Also arrive on crossing the line through the "
          "point, square to the leg.", "", default="false",
          helm="`absolute` also sets capture_radius and slip_radius to 0"),
        P("lead", nonneg("m"), "Track-line following lead distance (with `lead_damper` > 0).", "", default="0"),
        P("lead_damper", nonneg("m"), "Cross-track distance inside which the lead is stretched.", "", default="0"),
        P("repeat", HelmCustom(parse_repeat, "integer >= 0, or `forever`",
                               "refuses a number < 0; ignores text that is not a number (a warning)"),
          "Laps after the first before the endflags are posted; > 0 makes the behavior perpetual.", "",
          default="0"),
        P("mid_leg_pct", strict_range(0, 100), "Percent of a leg at which the mid-leg flags are posted.", "",
          default="25"),
        P("mid_turn_pct", strict_range(0, 100), "Percent of a turn at which the mid-turn flags are posted.", "",
          default="25"),
        _flag("leg_endflag", "Posted at the end of every leg.", "leg_end_flag"),
        _flag("leg1_endflag", "Posted at the end of leg 1 (the leg towards p1).", "leg1_end_flag"),
        _flag("leg2_endflag", "Posted at the end of leg 2 (the leg towards p2).", "leg2_end_flag"),
        _flag("turn_endflag", "Posted at the end of every turn.", "turn_end_flag"),
        _flag("turn1_endflag", "Posted at the end of turn 1.", "turn1_end_flag"),
        _flag("turn2_endflag", "Posted at the end of turn 2.", "turn2_end_flag"),
        _flag("midlegflag", "Posted once per leg at `mid_leg_pct`.", "mid_leg_flag"),
        _flag("midturnflag", "Posted once per turn at `mid_turn_pct`.", "mid_turn_flag"),
        P("visual_hints", HelmCustom(parse_hint_list, "`key=value, ...`",
                                     "refuses a hint whose key contains `color` and whose value is not a colour, "
                                     "or whose value is not a number >= 0"),
          "Rendering hints of the leg, turn, next-point and leg-point markers.", "", repeatable=True),
    ),
    doc="Run a leg back and forth between p1 and p2, turning at each end on a generated turn path.",
    constraints=CONSTRAINTS,
    retired=(("legflag", "today's LegRun calls it `leg_endflag` (or `midlegflag`)"),
             ("mid_pct", "today's LegRun calls it `mid_leg_pct`"),
             ("nm_radius", "today's LegRun calls it `slip_radius`")),
)
