"""Parameter schemas of the manual's MOOS apps and of the mission globals.

Sources: shared/notes/seed-platform.md §4 (globals, ANTLER), §9.3 (pHelmIvP), §11 (uSimMarine,
pMarinePID, pNodeReporter), §15 (uTimerScript), §16 (pBasicContactMgr); upstream-parsing.md §2.4
(what every AppCasting app accepts, pHelmIvP's parameter list); and the inventory of today's apps in
shared/corpus/language-server-examples/all_apps.moos. App and parameter names are
case-insensitive. pHelmIvP's `Domain` lines are parsed into the IR's Domain model elsewhere; here
they are only required.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from ivpc.ir import values
from ivpc.ir.values import Invalid, NumberRange, Parsed, ParseResult
from ivpc.schemas import Combine, Constraint, Line, ParamSpec, Problem, Schema, Values
from ivpc.schemas.kinds import (
    Bool,
    ConditionText,
    Custom,
    Enum,
    FileRef,
    HelmFlag,
    Integer,
    Kind,
    MoosBool,
    Number,
    NumberOrToken,
    Pair,
    PolygonKind,
    Text,
    VarName,
    between,
    nonneg,
    positive,
)

P = ParamSpec

# Parameters every AppCasting app handles itself (upstream-parsing.md §2.4), plus the MOOS ones.
COMMON: tuple[ParamSpec, ...] = (
    # CMOOSApp reads these with GetConfigurationParam: the first line in the file wins.
    P("AppTick", positive("Hz"), "Iterate rate.", "L795-797", winner="first", default="4"),
    P("CommsTick", positive("Hz"), "Mail rate.", "L795-797", winner="first"),
    P("MaxAppTick", nonneg("Hz"), "Upper limit of the iterate rate.", "", winner="first"),
    P("IterateMode", Text(), "MOOS iterate mode.", "", winner="first"),
    P("APP_LOGGING", Text(), "`true`/`file`/`off`: the app's own log.", ""),
    P("TERM_REPORT_INTERVAL", between(0, 10, "s", clipped=True), "Console report interval.", ""),
    P("MAX_APPCAST_EVENTS", between(0, 50, clipped=True), "Events kept in the appcast.", ""),
    P("MAX_APPCAST_RUN_WARNINGS", nonneg(), "Run warnings kept in the appcast.", ""),
    P("COMMS_POLICY", Enum(("open", "lean", "dire")), "Comms policy.", ""),
    P("DEPRECATED_OK", Bool(), "Accept deprecated parameters quietly.", ""),
)


def _app(name: str, params: tuple[ParamSpec, ...], doc: str, seed: str, *, aliases: tuple[str, ...] = (),
         constraints: tuple[Constraint, ...] = (), common: bool = True, unknown_is_fatal: str | None = None,
         winner: Literal["first", "last"] = "first", combine: Mapping[str, Combine] | None = None) -> Schema:
    """An app's schema. `winner`: most apps walk their block last line first, so the first line of a
    parameter set twice wins (upstream-parsing.md §2.3); uTimerScript and pBasicContactMgr walk it
    in file order. Every app gets its block through MOOS, which drops lines with no value."""
    own = {p.name.lower() for p in params}
    shared = tuple(p for p in COMMON if p.name.lower() not in own) if common else ()
    return Schema(name, (*shared, *params), doc=doc, seed=seed, constraints=constraints, aliases=aliases,
                  unknown_is_fatal=unknown_is_fatal, winner=winner, drops_empty=True, combine=combine or {})


def _gains(prefix: str, mandatory: str | None, why: str) -> tuple[ParamSpec, ...]:
    return (
        P(f"{prefix}_PID_KP", Number(), f"{prefix} proportional gain.", "", mandatory=mandatory, missing_why=why),
        P(f"{prefix}_PID_KD", Number(), f"{prefix} derivative gain.", "", mandatory=mandatory, missing_why=why),
        P(f"{prefix}_PID_KI", Number(), f"{prefix} integral gain.", "", mandatory=mandatory, missing_why=why),
        # Not mandatory: today's pMarinePIDV22 runs without it (corpus meta_vehicle.moos).
        P(f"{prefix}_PID_INTEGRAL_LIMIT", nonneg(), f"{prefix} integral limit.", "", aliases=(f"{prefix}_PID_KI_LIMIT",)),
    )


def _time_or_range(positive_only: bool = False) -> Kind:
    """`t` or `lo:hi` seconds (uTimerScript times and delays)."""
    low = NumberRange(low=0.0, low_inclusive=not positive_only)

    def parse(text: str) -> ParseResult[object]:
        raw = values.strip_quotes(text)
        parts = [p.strip() for p in raw.split(":")]
        if len(parts) > 2:
            return Invalid(f"`{raw}` is not `t` or `lo:hi`", "list", hint="write a number or `lo:hi`")
        numbers: list[float] = []
        for part in parts:
            number = values.parse_number_in(part, low)
            if isinstance(number, Invalid):
                return number
            numbers.append(number.value)
        if len(numbers) == 2 and numbers[0] > numbers[1]:
            return Invalid(f"`{raw}`: low {parts[0]} is above high {parts[1]}", "order", hint=f"write `{parts[1]}:{parts[0]}`")
        return Parsed(tuple(numbers))

    return Custom(parse, "seconds `t` or random range `lo:hi`")


@dataclass(frozen=True)
class TimerEvent:
    """One uTimerScript `EVENT`: post `var = value` at script time `time` (a `(lo, hi)` range to
    draw from; `lo == hi` for a fixed time). `quoted`: the value was in quotes, so it is always
    posted as a string."""

    var: str
    value: str
    quoted: bool
    time: tuple[float, float]


@dataclass(frozen=True)
class RandomVar:
    """One uTimerScript `RAND_VAR`: the macro `$[name]`, drawn in [low, high] at `key` (at_start,
    at_reset or at_post)."""

    name: str
    low: float
    high: float
    key: str


def _parse_event(text: str) -> ParseResult[object]:
    """uTimerScript `EVENT = var=<VAR>, val=<value>, time=<t>|<lo:hi>` (seed L9608-9633)."""
    fields: dict[str, str] = {}
    for part in values.split_quoted(text):
        if not part.strip():
            continue
        if "=" not in part:
            return Invalid(f"`{part.strip()}` in the event is not `key=value`", "list",
                           hint="write `var=<VAR>, val=<value>, time=<t>`; quote values that contain commas")
        field_name, value = values.split_key_value(part)
        fields[field_name] = value
    for key in ("var", "time"):
        if key not in fields:
            return Invalid(f"the event has no `{key}=`", "list", hint="write `var=<VAR>, val=<value>, time=<t>`")
    name = values.parse_var_name(fields["var"])
    if isinstance(name, Invalid):
        return Invalid(name.message, "var", hint=name.hint)
    when = _time_or_range().parse(fields["time"])
    if isinstance(when, Invalid):
        return when
    raw_value = fields.get("val", "")
    quoted = len(raw_value) >= 2 and raw_value[0] == raw_value[-1] == '"'
    return Parsed(TimerEvent(fields["var"], raw_value[1:-1] if quoted else raw_value, quoted, time_span(when.value)))


def time_span(numbers: object) -> tuple[float, float]:
    """A uTimerScript time as read by its schema kind, `(t,)` or `(lo, hi)`, as `(lo, hi)`."""
    assert isinstance(numbers, tuple)
    return float(numbers[0]), float(numbers[-1])


def _parse_randvar(text: str) -> ParseResult[object]:
    """uTimerScript `RAND_VAR = varname=<M>, min=<lo>, max=<hi>, key=at_start|at_reset|at_post` (L9782-9797)."""
    fields: dict[str, str] = {}
    for part in values.split_quoted(text):
        if part.strip() and "=" not in part:
            return Invalid(f"`{part.strip()}` in the random variable is not `key=value`", "list",
                           hint="write `varname=ANG, min=0, max=359, key=at_reset`")
        if "=" in part:
            name, value = values.split_key_value(part)
            fields[name] = value
    for key in ("varname", "min", "max"):
        if key not in fields:
            return Invalid(f"the random variable has no `{key}=`", "list",
                           hint="write `varname=ANG, min=0, max=359, key=at_reset`")
    low, high = values.parse_number(fields["min"]), values.parse_number(fields["max"])
    if isinstance(low, Invalid) or isinstance(high, Invalid):
        return Invalid("the random variable's min and max must be numbers", "list", hint="e.g. `min=0, max=359`")
    if low.value > high.value:
        return Invalid(f"the random variable's min ({fields['min']}) is above its max ({fields['max']})", "order",
                       hint="swap min and max")
    when = values.parse_enum(fields.get("key", "at_start"), ("at_start", "at_reset", "at_post"))
    if isinstance(when, Invalid):
        return Invalid(f"random variable `key={fields['key']}`: {when.message}", "enum", hint=when.hint)
    return Parsed(RandomVar(fields["varname"], low.value, high.value, when.value))


# pBasicContactMgr `alert` components (today's BasicContactMgr::handleConfigAlert): the ones the
# runtime models, and the ones it accepts without modelling.
_ALERT_MODELLED = frozenset({"id", "var", "val", "pattern", "on_flag", "onflag", "alert_range", "cpa_range"})
_ALERT_ACCEPTED = frozenset({"off_flag", "offflag", "region", "alert_range_color", "cpa_range_color", "match_type",
                             "ignore_type", "match_group", "ignore_group"})
_ALERT_HINT = 'write `ALERT = id=avd, var=CONTACT_INFO, val="name=avd_$[VNAME] # contact=$[VNAME]"`'


@dataclass(frozen=True)
class AlertSpec:
    """One pBasicContactMgr alert, its `alert` lines merged by `id` as the app merges them.

    `flags` are the (var, value) posts made when the alert fires for a contact (a line's
    `var=`/`val=` pair, and each `on_flag=VAR=value`); `alert_range` / `cpa_range` are the alert's
    own ranges (None: the block's ALERT_RANGE / ALERT_CPA_RANGE); `lines` the lines that made it.
    """

    id: str
    flags: tuple[tuple[str, str], ...] = ()
    alert_range: float | None = None
    cpa_range: float | None = None
    lines: tuple[Line, ...] = ()


def read_alerts(lines: Sequence[Line]) -> tuple[tuple[AlertSpec, ...], list[Problem]]:
    """The alerts of a pBasicContactMgr block (seed L10213-10225; today's handleConfigAlert).

    Lines with the same `id` (none: `no_id`) make one alert. A line's `var=` and `val=` (or
    `pattern=`) give one post only together, on that line. A component the app does not handle
    makes it drop the rest of the line (`Failed alert config`); an alert none of whose lines gives
    a post posts nothing. Both are warnings: the app runs.
    """
    merged: dict[str, dict[str, object]] = {}
    problems: list[Problem] = []
    spec = CONTACT_MGR_ALERT
    for line in lines:
        parts = [values.split_key_value(part) for part in values.split_quoted(line.value) if part.strip()]
        alert_id = next((v for k, v in parts if k == "id" and v), "no_id")
        entry = merged.setdefault(alert_id, {"flags": [], "alert_range": None, "cpa_range": None, "lines": []})
        flags: list[tuple[str, str]] = entry["flags"]  # type: ignore[assignment]
        entry_lines: list[Line] = entry["lines"]  # type: ignore[assignment]
        entry_lines.append(line)
        var = pattern = ""
        failed = False
        for key, value in parts:
            text = values.strip_quotes(value)
            ok = True
            if key == "var":
                var = text
            elif key in ("val", "pattern"):
                pattern = text
            elif key in ("on_flag", "onflag"):
                flag_var, eq, flag_value = text.partition("=")
                ok = bool(eq and flag_var.strip() and flag_value.strip())
                if ok:
                    flags.append((flag_var.strip(), values.strip_quotes(flag_value)))
            elif key in ("alert_range", "cpa_range"):
                ok = values.is_number_literal(text)
                if ok:
                    entry[key] = float(text)
            elif key not in _ALERT_ACCEPTED and key != "id":
                ok = False
            if not ok:
                problems.append(Problem(
                    line, spec, f"pBasicContactMgr does not handle the alert component `{key}={value}` and drops the "
                    f"rest of the line (`Failed alert config`)", "list", hint=_ALERT_HINT, warning_only=True))
                failed = True
                break
        if var and pattern and not failed:
            flags.append((var, pattern))
    alerts: list[AlertSpec] = []
    for alert_id, entry in merged.items():
        flags = entry["flags"]  # type: ignore[assignment]
        entry_lines = entry["lines"]  # type: ignore[assignment]
        if not flags:
            problems.append(Problem(
                entry_lines[0], spec, f"alert `{alert_id}` posts nothing: none of its lines gives both `var=` and "
                f"`val=` (or an `on_flag=VAR=value`)", "list", hint=_ALERT_HINT, warning_only=True))
        alert_range, cpa_range = entry["alert_range"], entry["cpa_range"]
        alerts.append(AlertSpec(alert_id, tuple(flags), alert_range if isinstance(alert_range, float) else None,
                                cpa_range if isinstance(cpa_range, float) else None, tuple(entry_lines)))
    return tuple(alerts), problems


def _read_alerts(lines: Sequence[Line]) -> tuple[object, list[Problem]]:
    return read_alerts(lines)


def _parse_run(text: str) -> ParseResult[object]:
    """ANTLER `Run = procname [@ LaunchConfiguration] [~ MOOSName]` (seed L818)."""
    body, _, alias = text.partition("~")
    proc, _, launch = body.partition("@")
    if not proc.strip() or re.search(r"\s", proc.strip()):
        return Invalid(f"`{text.strip()}` does not start with one process name", "list",
                       hint="write `Run = pHelmIvP @ NewConsole = false`")
    if "~" in text and not alias.strip():
        return Invalid(f"`{text.strip()}` has `~` but no MOOS name after it", "list", hint="write `~ <alias>` or drop the `~`")
    return Parsed((proc.strip(), launch.strip(), alias.strip()))


def _thrust_map(text: str) -> ParseResult[object]:
    points: list[tuple[float, float]] = []
    for part in values.split_list(text):
        if not part:
            continue
        fields = part.split(":")
        if len(fields) != 2 or not all(values.is_number_literal(f) for f in fields):
            return Invalid(f"`{part}` in the thrust map is not `thrust:speed`", "list", hint="write `0:0, 20:1, 40:2, ...`")
        points.append((float(fields[0]), float(fields[1])))
    return Parsed(tuple(points))


def _depth_control_gains(v: Values, configured: frozenset[str]) -> str | None:
    if v.get("DEPTH_CONTROL") is not True:
        return None
    missing = [n for n in ("Z_TO_PITCH_PID_KP", "PITCH_PID_KP", "MAXPITCH", "MAXELEVATOR") if n not in configured]
    if not missing:
        return None
    return "DEPTH_CONTROL is on but " + ", ".join(f"`{n}`" for n in missing) + " is not set"


def _cpa_range(v: Values, configured: frozenset[str]) -> str | None:
    alert, cpa = v.get("ALERT_RANGE"), v.get("ALERT_CPA_RANGE")
    if "ALERT_CPA_RANGE" not in configured or not isinstance(alert, float) or not isinstance(cpa, float) or cpa > alert:
        return None
    return (f"ALERT_CPA_RANGE ({cpa:g}) is not larger than ALERT_RANGE ({alert:g}): the CPA alert test never adds "
            f"an alert")


HELM = _app(
    "pHelmIvP",
    (
        P("Behaviors", FileRef(), "A .bhv file; may be repeated (all are read as one).", "L1873-1881",
          repeatable=True),
        P("Domain", Text("`name:low:high:npoints[:optional]`"), "One decision variable of the IvP domain.",
          "L1894-1904", repeatable=True, mandatory="error",
          missing_why="the helm has no decision variables and builds no behaviors"),
        P("Verbose", Enum(("verbose", "terse", "quiet", "true", "false")), "Console verbosity.", "L1925-1933",
          default="terse"),
        P("OK_SKEW", NumberOrToken(("ANY",), nonneg("s")), "Maximum clock skew of incoming mail.", "L1906-1910",
          default="60"),
        P("START_ENGAGED", Bool(), "Start engaged.", "L1917-1923", aliases=("ACTIVE_START", "START_IN_DRIVE",
                                                                             "START_INDRIVE"), default="false"),
        P("ALLOW_DISENGAGE", Bool(), "If false, the helm cannot be disengaged once engaged.", "L1852, L1864-1871",
          aliases=("ALLOW_DISENGAGED",), default="true"),
        P("DISENGAGE_ON_ALLSTOP", Bool(), "Disengage on all-stop.", "L1855, L1889-1892",
          aliases=("DISENGAGED_ON_ALLSTOP",), default="false"),
        P("OTHER_OVERRIDE_VAR", VarName(), "Extra variable acting like MOOS_MANUAL_OVERIDE.", "L1858, L1911-1915"),
        P("NODE_SKEW", Text("`vname, secs`"), "Timestamp correction for one vehicle's node reports.", ""),
        P("SEED_RANDOM", Bool(), "Seed the random generator (today's helm).", ""),
        P("GOALS_MANDATORY", Bool(), "Today's helm option.", ""),
        P("HELM_ALIAS", Text(), "Today's helm option.", ""),
        P("STANDBY", Text(), "Today's helm option.", ""),
        P("ALLOW_PARK", Bool(), "Today's helm option.", ""),
        P("PARK_ON_ALLSTOP", Bool(), "Today's helm option.", ""),
        P("HELM_PREFIX", Text(), "Today's helm option.", ""),
        P("HOLD_ON_APPS", Text(), "Apps the helm waits for (today's helm).", "", aliases=("HOLD_ON_APP",),
          repeatable=True),
        P("NAV_GRACE", nonneg("s"), "Today's helm option.", ""),
        P("CONTACT_MAX_AGE", between(10, 1800, "s", clipped=True), "Age at which contacts are dropped.", ""),
        P("BHV_DIR_NOT_FOUND_OK", Bool(), "Do not fail on a missing behavior directory.", "",
          aliases=("BHV_DIRS_NOT_FOUND_OK",)),
        P("IVP_BEHAVIOR_DIR", Text("directory"), "Directory of dynamic behavior libraries.", "",
          aliases=("IVP_BEHAVIOR_DIRS",), repeatable=True),
        P("PMGEN", Text(), "Today's helm option.", ""),
        P("KCACHE", Text(), "Today's helm option.", ""),
    ),
    "The IvP helm.", "L1846-1978",
    # pHelmIvP walks its block last line first (HelmIvP.cpp:1273): the first line of the file wins.
    # upstream-parsing.md §2.4 (HelmIvP.cpp:1338-1342).
    unknown_is_fatal="pHelmIvP turns any config warning into MALCONFIG and builds no behaviors",
)

SIM = _app(
    "uSimMarine",
    (
        *(P(f"START_{k}", Number(), f"Initial {k.lower()}.", "L1577-1607") for k in ("X", "Y", "HEADING", "SPEED")),
        P("START_DEPTH", nonneg("m"), "Initial depth.", ""),
        P("START_POS", Text("`x=..,y=..,heading=..,speed=..,depth=..` or `x,y,hdg,spd,dep`"), "Initial pose.", ""),
        P("PREFIX", VarName(), "Prefix of the published navigation variables.", "L1577-1607", default="USM"),
        P("TURN_RATE", between(0, 100, clipped=True), "Turn rate.", "", default="70"),
        P("TURN_SPD_LOSS", between(0, 1), "Fraction of speed lost at full rudder.", "", default="0.85"),
        P("THRUST_FACTOR", nonneg(), "Thrust to speed factor without a thrust map.", "", default="20"),
        P("THRUST_MAP", Custom(_thrust_map, "`thrust:speed, ...`"), "Thrust to speed map.", ""),
        P("THRUST_REFLECT", Bool(), "Mirror the map for negative thrust.", "", default="false"),
        P("MAX_ACCELERATION", nonneg("m/s^2"), "Acceleration limit; 0 = none.", "", default="0"),
        P("MAX_DECELERATION", nonneg("m/s^2"), "Deceleration limit.", "L6447-6450", aliases=("DECELERATION",),
          default="0.5"),
        P("MAX_DEPTH_RATE", nonneg("m/s"), "Maximum depth rate.", "", default="0.5"),
        P("MAX_DEPTH_RATE_SPEED", positive("m/s"), "Speed at which the maximum depth rate is reached.", "",
          default="2"),
        P("BUOYANCY_RATE", Number(), "Rise rate at zero speed.", "", default="0.025"),
        *(P(n, Number(), "External force component.", "", default="0", aliases=(alias,))
          for n, alias in (("FORCE_X", "DRIFT_X"), ("FORCE_Y", "DRIFT_Y"), ("FORCE_THETA", "ROTATE_SPEED"))),
        P("FORCE_VECTOR", Text("`ang,mag`"), "External force as a vector.", "", aliases=("DRIFT_VECTOR",)),
        P("SIM_PAUSE", Bool(), "Start paused.", "", default="false"),
        P("DUAL_STATE", Bool(), "Also publish ground truth under PREFIX_GT.", "", default="false"),
        P("MAX_SPEED", nonneg("m/s"), "Speed limit of the published speed (uSimMarineV22).", "", default="5"),
        P("MAX_RUDDER_DEGS_PER_SEC", nonneg(), "Rudder change limit per second; 0 = none (uSimMarineV22).", "",
          default="0"),
        P("DEFAULT_WATER_DEPTH", nonneg("m"), "Water depth for altitude.", ""),
        *(P(n, Number(), "Legacy start pose.", "") for n in ("StartLon", "StartLat", "StartHeading", "StartDepth",
                                                           "StartSpeed")),
        # uSimMarineV22 parameters (inventory of today's apps).
        *(P(n, Text(), "Parameter of uSimMarineV22.", "") for n in (
            "DEPTH_CONTROL",
            "MAX_TRIM_DELAY", "MAXRUDDER", "MAXTHRUST", "POLAR_PLOT", "POST_DES_RUDDER", "POST_DES_THRUST",
            "POST_NAVPOS_SUMMARY", "SPEED_FACTOR", "TRIM_TOLERANCE",
            "TURN_SPD_MAP_FULL_RATE", "TURN_SPD_MAP_FULL_SPEED", "TURN_SPD_MAP_NULL_RATE",
            "TURN_SPD_MAP_NULL_SPEED", "WIND_CONDITIONS", "WORMHOLE", "SPEED_PID_KP", "SPEED_PID_KD",
            "SPEED_PID_KI", "SPEED_PID_INTEGRAL_LIMIT", "YAW_PID_KP", "YAW_PID_KD", "YAW_PID_KI",
            "YAW_PID_INTEGRAL_LIMIT")),
    ),
    "The marine vehicle simulator.", "L1571-1614",
    aliases=("uSimMarineV22", "uSimMarineV23"),
)

_PID_WHY = "the controller refuses to start without its gains"
PID = _app(
    "pMarinePID",
    (
        *_gains("YAW", "error", _PID_WHY),
        P("MAXRUDDER", nonneg(), "Rudder limit.", "", mandatory="error", missing_why=_PID_WHY, default="100"),
        *_gains("SPEED", "error", _PID_WHY),
        P("MAXTHRUST", nonneg(), "Thrust limit.", "", mandatory="error", missing_why=_PID_WHY, default="100"),
        P("SPEED_FACTOR", nonneg(), "Open-loop thrust = factor x speed; 0 = closed loop.", "", default="0"),
        # No default: pMarinePIDV22's engine starts with depth control on (upstream-runtime.md §7.4),
        # the older pMarinePID reads a missing DEPTH_CONTROL as false; the runtime models V22.
        P("DEPTH_CONTROL", Bool(), "Control depth too (on unless set, in pMarinePIDV22).", ""),
        *_gains("Z_TO_PITCH", None, ""),
        *_gains("PITCH", None, ""),
        P("MAXPITCH", nonneg("degrees"), "Pitch limit.", "", default="15"),
        P("MAXELEVATOR", nonneg(), "Elevator limit.", "", default="13"),
        P("VERBOSE", Text(), "Console output.", ""),
        P("ACTIVE_START", Bool(), "Start with control on.", "", default="false"),
        P("TARDY_HELM_THRESHOLD", nonneg("s"), "Stale-helm limit.", "", default="2"),
        P("TARDY_NAV_THRESHOLD", nonneg("s"), "Stale-navigation limit.", "", default="2"),
        P("SIM_INSTABILITY", Number(NumberRange(low=0.0, high=100.0), clipped=True, atof_by="pMarinePID"),
          "Injected rudder bias.", "", default="0"),
        P("LOGPATH", Text(), "Log directory.", ""),
        *(P(n, Text(), "Parameter of pMarinePIDV22.", "") for n in (
            "DEPRECATED", "MAX_SAT_DEP_DEBUG", "MAX_SAT_HDG_DEBUG", "MAX_SAT_SPD_DEBUG", "OUTPUT_SUFFIX")),
    ),
    "The PID controller: desired heading/speed/depth to rudder/thrust/elevator.", "L1558-1569",
    aliases=("pMarinePIDV22",),
    constraints=(Constraint("missing", _depth_control_gains, anchor="DEPTH_CONTROL",
                            hint="add the depth and pitch gains and limits", severity="error",
                            doc="DEPTH_CONTROL = true needs the Z_TO_PITCH and PITCH gains."),),
)

NODE_REPORTER = _app(
    "pNodeReporter",
    (
        P("PLATFORM_TYPE", Text(), "KAYAK, UUV, GLIDER, ...", "", aliases=("VESSEL_TYPE",), default="unknown"),
        P("PLATFORM_LENGTH", nonneg("m"), "Vehicle length.", "", aliases=("VESSEL_LENGTH",), default="0"),
        P("NODE_REPORT_OUTPUT", VarName(), "Output variable.", "", default="NODE_REPORT_LOCAL"),
        P("ALT_NAV_PREFIX", VarName(), "Prefix of a second (ground-truth) navigation source.", ""),
        P("ALT_NAV_NAME", Text(), "Name of the second navigation source's reports (default `<community>_GT`).", ""),
        P("BLACKOUT_INTERVAL", nonneg("s"), "Seconds between reports when blacked out.", ""),
        P("BLACKOUT_VARIANCE", nonneg("s"), "Random variance of the blackout.", ""),
        P("NOHELM_THRESHOLD", nonneg("s"), "Seconds without helm mail before MODE becomes NOHELM.", "", default="5"),
        P("CROSSFILL_POLICY", Enum(("literal", "fill-empty", "use-latest")), "Local/global position fill policy.", "",
          aliases=("CROSS_FILL_POLICY",)),
        *(P(n, Text(), "Parameter of today's pNodeReporter.", "") for n in (
            "PLATFORM_COLOR", "ALLOW_COLOR_CHANGE", "ALT_NAV_GROUP", "COORD_POLICY_GLOBAL",
            "EXTRAP_ENABLED", "EXTRAP_HDG_THRESH", "EXTRAP_HDG_THRES", "EXTRAP_MAX_GAP", "EXTRAP_POS_THRESH",
            "GROUP", "HDG_ERROR", "JSON_REPORT", "NAV_GRACE_PERIOD", "PAUSED", "PLAT_REPORT_INPUT",
            "PLAT_REPORT_OUTPUT", "PLATFORM_ASPECT", "PLATFORM_BEAM", "PLATFORM_GROUP", "PLATFORM_VSOURCE",
            "REPORT_COG", "RIDER", "TERSE_REPORTS")),
    ),
    "Publishes NODE_REPORT_LOCAL from the navigation variables.", "L1615-1633",
)

TIMER_SCRIPT = _app(
    "uTimerScript",
    (
        P("EVENT", Custom(_parse_event, "`var=<VAR>, val=<value>, time=<t>|<lo:hi>`"), "One scripted post.",
          "L9608-9633", repeatable=True),
        P("CONDITION", ConditionText(), "All must hold for script time to advance.", "L9711-9722", repeatable=True),
        P("PAUSED", Bool(), "Start paused.", "L9689-9698", default="false"),
        P("PAUSE_VAR", VarName(), "Pause control variable.", "L9700-9709", aliases=("PAUSE_VARIABLE",),
          default="UTS_PAUSE"),
        P("FORWARD_VAR", VarName(), "Fast-forward variable.", "L9730-9743", aliases=("FORWARD_VARIABLE",),
          default="UTS_FORWARD"),
        P("RESET_VAR", VarName(), "Reset variable.", "L9637-9643", aliases=("RESET_VARIABLE",), default="UTS_RESET"),
        P("RESET_TIME", NumberOrToken(("none", "all-posted", "end"), positive("s"),
                                      otherwise="uTimerScript warns `Invalid reset_time parameter value` and keeps none"),
          "When the script resets itself.", "L9645-9654", default="none"),
        P("RESET_MAX", NumberOrToken(("nolimit", "unlimited", "any"), Integer(NumberRange(low=0.0)),
                                     otherwise="uTimerScript warns `Invalid reset_max parameter value` and runs with "
                                               "no limit"),
          "Maximum number of resets.", "L9656-9663", default="nolimit"),
        P("SHUFFLE", Bool(), "Re-draw random event times on each reset.", "L9422, L9668", default="true"),
        P("UPON_AWAKE", Enum(("n/a", "reset", "restart")), "Action when the conditions turn true.", "L9670-9679",
          default="n/a"),
        P("SCRIPT_ATOMIC", Bool(), "Do not re-check conditions mid-script.", "L9724-9729", default="false"),
        P("DELAY_START", _time_or_range(), "Delay added on the first pass.", "L9399-9404", aliases=("START_DELAY",),
          default="0"),
        P("DELAY_RESET", _time_or_range(), "Delay added after each reset.", "L10159", aliases=("DELAY_RESTART",),
          default="0"),
        P("TIME_WARP", _time_or_range(positive_only=True), "Script time multiplier, or a random range.",
          "L9828-9843", default="1"),
        P("RAND_VAR", Custom(_parse_randvar, "`varname=<M>, min=<lo>, max=<hi>, key=at_start|at_reset|at_post`"),
          "A random macro variable.", "L9782-9797", aliases=("RANDVAR",), repeatable=True),
        P("SCRIPT_NAME", Text(), "Name in the status.", "L9420", default="unnamed"),
        P("STATUS_VAR", VarName(), "Status variable.", "", default="UTS_STATUS"),
        P("VERBOSE", Bool(), "Console output.", "", default="true"),
        P("BLOCK_ON", Text(), "Apps to wait for (today's uTimerScript).", ""),
        P("TIME_ZERO", Text(), "Time reference (today's uTimerScript).", ""),
    ),
    "Posts a script of timed (optionally random) events.", "L9372-10162",
    winner="last",
)

CONTACT_MGR_ALERT = P("ALERT", Text("`id=<name>, var=<VAR>, val=<content>` (lines with one id make one alert)"),
                      "An alert posted when a contact comes close.", "L10213-10225", repeatable=True)

CONTACT_MGR = _app(
    "pBasicContactMgr",
    (
        CONTACT_MGR_ALERT,
        P("ALERT_RANGE", nonneg("m"), "Range inside which a contact is alerted.", "L10329-10371", default="1000"),
        P("ALERT_CPA_RANGE", nonneg("m"), "Range inside which the CPA test applies.", "L10329-10371", default="1000"),
        P("ALERT_CPA_TIME", nonneg("s"), "Look-ahead of the CPA test.", "L10329-10371", default="0"),
        P("CONTACT_MAX_AGE", positive("s"), "Seconds without a report before a contact is retired.", "L10329-10371",
          default="3600"),
        P("DISPLAY_RADII", Bool(), "Post the two ranges as circles.", "L7463-7467", default="false"),
        P("VERBOSE", Bool(), "Console output.", "", default="true"),
        P("DECAY", Pair(ordered=True, allowed=NumberRange(low=0.0), what="start,end"), "Extrapolation decay.", ""),
        P("ALERT_VERBOSE", Bool(), "Verbose alerts.", ""),
        P("MATCH_REGION", PolygonKind(), "Only contacts inside this region.", "", repeatable=True),
        P("IGNORE_REGION", PolygonKind(), "Ignore contacts inside this region.", "", repeatable=True),
        *(P(n, Text(), "Parameter of today's contact manager.", "") for n in (
            "MATCH_NAME", "IGNORE_NAME", "MATCH_GROUP", "IGNORE_GROUP", "MATCH_TYPE", "IGNORE_TYPE", "STRICT_IGNORE",
            "CONTACT_LOCAL_COORDS", "MAX_CONTACTS", "POST_ALL_RANGES", "POST_CLOSEST_RANGE", "REJECT_RANGE",
            "RECAP_INTERVAL", "HOLD_ALERTS_FOR_HELM", "OWNSHIP_GROUP", "OWNSHIP_TYPE")),
    ),
    "Keeps contact records from NODE_REPORTs and posts alerts that spawn contact behaviors.", "L10163-10573",
    winner="last", combine={"ALERT": _read_alerts},
    constraints=(Constraint("no-effect", _cpa_range, anchor="ALERT_CPA_RANGE",
                            hint="make ALERT_CPA_RANGE larger than ALERT_RANGE, or drop it",
                            doc="ALERT_CPA_RANGE <= ALERT_RANGE makes the CPA test useless (seed L10411-10464)."),),
)

# pContactMgrV20 (today's ContactMgrV20::OnStartUp, read last line first): a value it cannot use
# is an "unhandled config" warning and the app runs on. Its `alert` lines are merged by id in
# ivpc.runtime.apps.contact_mgr_v20 (and by the helm's BCM_ALERT_REQUEST at run time).
CONTACT_MGR_V20_ALERT = P("alert", Text("`id=<name>, var=<VAR>, val=<content>, alert_range=R, cpa_range=R2`"),
                          "An alert (lines with one id make one; on_flag/off_flag posts).", "", repeatable=True)

CONTACT_MGR_V20 = _app(
    "pContactMgrV20",
    (
        CONTACT_MGR_V20_ALERT,
        P("decay", Pair(ordered=True, allowed=NumberRange(low=0.0), what="start,end"),
          "Extrapolation decay of a contact's speed (s).", "", default="15,30"),
        P("contact_max_age", positive("s"), "Seconds without a report before a contact is retired.", "",
          default="60"),
        P("reject_range", Text("a range > 0 or `off`"), "Contacts beyond 1.05 x this are retired.", "", default="2000"),
        P("recap_interval", Text("seconds > 0 or `off`"), "CONTACTS_RECAP period.", "", default="1",
          aliases=("contacts_recap_interval",)),
        P("display_radii", Bool(), "Post the largest alert range as a circle.", "", default="false"),
        P("post_closest_range", Bool(), "Post CONTACT_CLOSEST_RANGE.", "", default="false"),
        P("alert_verbose", Bool(), "Post ALERT_VERBOSE on each alert transition.", "", default="false"),
        P("hold_alerts_for_helm", Bool(), "No alert before the helm is in DRIVE.", "", default="false"),
        *(P(n, Text(), "Parameter of today's pContactMgrV20 (accepted, not simulated).", "",
            repeatable=n.endswith(("_name", "_group", "_type", "_region", "_flag"))) for n in (
            "match_name", "ignore_name", "match_group", "ignore_group", "match_type", "ignore_type",
            "match_region", "ignore_region", "strict_ignore", "max_contacts", "range_report_timeout",
            "range_report_maxsize", "display_radii_id", "post_closest_relbng", "post_all_ranges",
            "max_retired_history", "contact_local_coords", "alert_range_color", "cpa_range_color", "ownship_group",
            "ownship_type", "disable_var", "enable_var", "expunge_var", "able_flag", "disable_flag", "enable_flag",
            "early_warning_flag", "cease_warning_flag", "retire_flag", "early_warning_time", "early_warning_radii",
            "ewarn_radii_color", "alert_range", "alert_cpa_range", "default_alert_range_color",
            "default_cpa_range_color")),
    ),
    "Today's contact manager: contact records from NODE_REPORTs, alerts by id (also asked for by the "
    "helm's behaviors with BCM_ALERT_REQUEST) that spawn contact behaviors.", "",
)

LOGGER = _app(
    "pLogger",
    (
        P("File", Text(), "Log file name.", ""),
        P("PATH", Text("directory"), "Log directory.", ""),
        P("FileTimeStamp", MoosBool("pLogger"), "Time-stamp the log name.", ""),
        P("SyncLog", Text("`true @ period`"), "Synchronous log.", ""),
        P("AsyncLog", MoosBool("pLogger"), "Asynchronous (alog) log.", ""),
        P("WildCardLogging", MoosBool("pLogger"), "Log every variable.", ""),
        P("WildCardOmitPattern", Text(), "Variables not to log.", "", repeatable=True),
        P("WildCardExclusionLog", MoosBool("pLogger"), "Log the omitted variables separately.", ""),
        P("Log", Text("`VAR @ period [NOSYNC]`"), "Log one variable.", "", repeatable=True),
        P("LogAuxSrc", MoosBool("pLogger"), "Log the auxiliary source.", ""),
        P("CompressAlogs", MoosBool("pLogger"), "Compress the logs.", ""),
        P("DoublePrecision", Integer(NumberRange(low=0.0)), "Digits of doubles.", ""),
        P("LoggingDirectorySummaryFile", Text(), "Summary file name.", ""),
        P("MarkDataType", MoosBool("pLogger"), "Mark the data type.", ""),
        P("MarkExternalCommunityMessages", MoosBool("pLogger"), "Mark messages from other communities.", ""),
        P("UTCLogDirectories", MoosBool("pLogger"), "Name log directories in UTC.", ""),
    ),
    "The MOOS logger.", "",
)

ANTLER = _app(
    "ANTLER",
    (
        P("Run", Custom(_parse_run, "`procname [@ NewConsole = bool] [~ MOOSName]`"), "Launch one process.",
          "L806-833", repeatable=True),
        P("MSBetweenLaunches", nonneg("ms"), "Milliseconds between launches.", "L806-833"),
        P("ExecutablePath", Text("directory"), "Where the executables are.", ""),
        P("GentleKill", Bool(), "Stop processes gently.", ""),
        P("NewConsole", Bool(), "Default console setting.", ""),
    ),
    "Launches the community's processes.", "L806-833",
    aliases=("pAntler",),
)

# ------------------------------------------------------------------------------------ test apps
# The apps self-grading missions use (issue 14): today's sources in moos-ivp `ivp/src/<app>/`.
# They skip a line they cannot read ("Unhandled config line") and run: a value problem is a
# warning (`_lenient`), except pEchoVar's `echo`, which stops the app.


def _lenient(kind: Kind) -> Kind:
    """`kind`, but a value it refuses is a warning: the app ignores the line and runs."""

    def parse(text: str) -> ParseResult[object]:
        result = kind.parse(text)
        if isinstance(result, Invalid) and not result.warning_only:
            return Invalid(f"{result.message}; the app ignores the line", result.reason, hint=result.hint,
                           warning_only=True)
        return result

    return Custom(parse, kind.describe())


def _parse_mailflag(text: str) -> ParseResult[object]:
    """pMissionEval `mailflag = @KEY # VAR=value` (MailFlagSet::addFlag; MOOS removes the blanks)."""
    key, _, rest = text.strip().partition("#")
    var, eq, value = rest.partition("=")
    if not key.startswith("@") or not key[1:] or not eq or not var.strip() or not value.strip():
        return Invalid(f"`{text.strip()}` is not `@KEY # VAR=value`", "flag",
                       hint="write e.g. `mailflag = @BHV_ERROR # BHV_ERROR_SEEN = true`")
    return Parsed((key[1:], var.strip(), value.strip()))


def _parse_echo(text: str) -> ParseResult[object]:
    """pEchoVar `echo = SRC -> DEST` (or `!->`): anything else stops the app at start-up."""
    pieces = text.replace("!->", ">").replace("->", ">").split(">")
    if len(pieces) != 2:
        return Invalid(f"`{text.strip()}` is not `SOURCE -> DEST`: pEchoVar exits at start-up", "list",
                       hint="write e.g. `echo = NAV_X -> X_POS` (`!->` also swaps true and false)")
    if not pieces[0].strip() or not pieces[1].strip():
        return Invalid(f"`{text.strip()}` has an empty side; the app ignores the line", "list",
                       hint="write e.g. `echo = NAV_X -> X_POS`", warning_only=True)
    return Parsed((pieces[0].strip(), pieces[1].strip()))


def _parse_flip(text: str) -> ParseResult[object]:
    """The value of a pEchoVar `flip:KEY` line (EchoVar::handleFlipEntry)."""
    raw = text.strip()
    for what in ("source_variable", "dest_variable", "source_separator", "dest_separator"):
        if raw.startswith(what):
            return Parsed((what, raw.partition("=")[2].strip()))
    if raw.startswith(("filter", "component")) or "==" in raw or "->" in raw:
        sep = "==" if (raw.startswith("filter") or "==" in raw) else "->"
        body = raw.partition("=")[2] if raw.startswith(("filter", "component")) else raw
        if len(body.split(sep)) == 2:
            return Parsed(("filter" if sep == "==" else "component", body))
    return Invalid(f"`{raw}` is not a flip rule: `source_variable = V`, `dest_variable = V`, "
                   "`source_separator = ,`, `dest_separator = ,`, `FIELD == VALUE` or `OLD -> NEW`; the app ignores it",
                   "list", hint="write e.g. `flip:1 = x -> xpos`", warning_only=True)


def _echo_conditions(_v: Values, configured: frozenset[str]) -> str | None:
    if "condition" not in configured:
        return None
    return ("today's pEchoVar parses its conditions but never evaluates them (the line that would is commented "
            "out): echoing never pauses")


def _may_finish_ignores(name: str) -> Callable[[Values, frozenset[str]], str | None]:
    def check(_v: Values, configured: frozenset[str]) -> str | None:
        if name not in configured:
            return None
        return (f"today's uMayFinish never reads its configuration block (the call is commented out): `{name}` has "
                "no effect; it exits once MISSION_EVALUATED = true")

    return check


MISSION_EVAL = _app(
    "pMissionEval",
    (
        P("lead_condition", ConditionText(), "When to evaluate: once all hold. After pass/fail lines it starts a new "
          "aspect (a chained test).", "", repeatable=True, mandatory="warning",
          missing_why="the app evaluates at its first iteration"),
        P("pass_condition", ConditionText(), "Must all hold when the lead conditions first hold, else the mission "
          "fails.", "", repeatable=True),
        P("fail_condition", ConditionText(), "If any holds when the lead conditions first hold, the mission fails.",
          "", repeatable=True),
        P("result_flag", _lenient(HelmFlag()), "`VAR=value` posted once at the evaluation, pass or fail (`clearall` "
          "empties the list).", "", repeatable=True),
        P("pass_flag", _lenient(HelmFlag()), "`VAR=value` posted when the mission passes.", "", repeatable=True),
        P("fail_flag", _lenient(HelmFlag()), "`VAR=value` posted when the mission fails.", "", repeatable=True),
        P("mailflag", _lenient(Custom(_parse_mailflag, "`@KEY # VAR=value`")), "Post VAR=value whenever KEY is "
          "received (`@ANY`: any mail); `$[CNT]`, `$[MCNT]`, `$[UTC]` expand.", "", repeatable=True),
        P("report_file", Text("file"), "File the report line is appended to (in the app's working folder).", ""),
        P("report_column", Text(), "One column of the report line; `$[GRADE]`, `$[MMOD]`, `$[MHASH_SHORT]`, "
          "`$[VAR]` ... expand.", "", repeatable=True),
        P("prereport_column", Text(), "One column written before the evaluation (when the mission hash arrives).",
          "", repeatable=True),
        P("report_line_format", _lenient(Enum(("white", "csp"))), "Columns joined by two blanks (white) or `, `.",
          "", default="white"),
        P("mission_form", Text(), "The `$[MISSION_FORM]` macro.", "", default="mission"),
        P("mission_mod", Text(), "The `$[MMOD]` macro (launch scripts pass `--mmod`).", ""),
    ),
    "Grades the mission: lead, pass and fail conditions, result flags, a report line.", "",
    winner="last",  # it walks its block from the end of MOOS's reversed list: file order
)

MISSION_HASH = _app(
    "pMissionHash",
    (
        P("mission_hash_var", _lenient(VarName()), "Variable of the full hash (`off`: none).", "",
          default="MISSION_HASH"),
        P("mhash_short_var", _lenient(VarName()), "Variable of the short hash (`off`: none).", "", default="MHASH"),
    ),
    "Posts MISSION_HASH (mhash=...,utc=...) and its short form every 30 s.", "",
)

AUTO_POKE = _app(
    "pAutoPoke",
    (
        P("flag", _lenient(HelmFlag()), "`VAR=value` posted once the node count is reached.", "", repeatable=True),
        P("required_nodes", _lenient(nonneg()), "UFSB_NODE_COUNT needed before poking (0: at once).", "", default="0"),
    ),
    "Pokes the mission once enough vehicles are connected (UFSB_NODE_COUNT).", "",
)

ECHO_VAR = _app(
    "pEchoVar",
    (
        P("echo", Custom(_parse_echo, "`SRC -> DEST` or `SRC !-> DEST`"), "Republish SRC as DEST (`!->`: swap "
          "true/false).", "", repeatable=True),
        P("flip:", Custom(_parse_flip, "a flip rule"), "`flip:KEY = ...`: pick and rename fields of a `k=v,...` post.",
          "", repeatable=True),
        P("condition", ConditionText(), "Parsed, but no effect in today's app.", "", repeatable=True),
        P("echo_latest_only", _lenient(Bool()), "Echo only the latest post between iterations.", "", default="false"),
        P("hold_messages", _lenient(Bool()), "Hold mail while the conditions do not hold.", "", default="true"),
    ),
    "Republishes variables under other names (echo) or fields of them (flip).", "",
    winner="last",  # it walks its block from the end of MOOS's reversed list: file order
    constraints=(Constraint("no-effect", _echo_conditions, anchor="condition", hint="delete the condition lines",
                            doc="pEchoVar's conditions are never evaluated by today's app."),),
)

COLLISION_DETECT = _app(
    "uFldCollisionDetect",
    (
        P("collision_range", _lenient(nonneg("m")), "CPA at or below which an encounter is a collision.", "",
          default="3"),
        P("near_miss_range", _lenient(nonneg("m")), "CPA at or below which an encounter is a near miss.", "",
          default="6"),
        P("encounter_range", _lenient(nonneg("m")), "CPA at or below which two vehicles had an encounter.", "",
          default="20"),
        P("collision_flag", _lenient(HelmFlag()), "Posted per collision ($V1, $V2, $CPA, $IDX expand).", "",
          repeatable=True),
        P("near_miss_flag", _lenient(HelmFlag()), "Posted per near miss.", "", repeatable=True),
        P("encounter_flag", _lenient(HelmFlag()), "Posted per encounter.", "", repeatable=True),
        P("condition", ConditionText(), "All must hold for events to be posted.", "", repeatable=True),
        P("pulse_render", _lenient(Bool()), "Post VIEW_RANGE_PULSE at near misses and collisions.", "",
          default="true"),
        P("pulse_range", _lenient(nonneg("m")), "Radius of the range pulse.", "", default="20"),
        P("pulse_duration", _lenient(nonneg("s")), "Duration of the range pulse.", "", default="10"),
        P("encounter_rings", _lenient(Bool()), "Post a VIEW_CIRCLE of the encounter range per vehicle.", "",
          default="true"),
        P("post_closest_range", _lenient(Bool()), "Post UCD_CLOSEST_RANGE.", "", default="false"),
        P("post_closest_range_ever", _lenient(Bool()), "Post UCD_CLOSEST_RANGE_EVER.", "", default="false"),
        P("report_all_encounters", _lenient(Bool()), "Post UCD_REPORT for every encounter.", "", default="false"),
        P("ignore_group", Text(), "No event between two vehicles of this group.", "", repeatable=True),
        P("reject_group", Text(), "Drop the node reports of this group.", "", repeatable=True),
        P("verbose", _lenient(Bool()), "Console output.", ""),
    ),
    "Detects encounters, near misses and collisions from the node reports.", "",
)

SPOOF_NODE = _app(
    "pSpoofNode",
    (
        P("spoof", Text("`x=.., y=..[, name=.., hdg=.., spd=.., dur=..]`"), "A spoofed contact.", "",
          repeatable=True),
        P("refresh_interval", _lenient(nonneg("s")), "Seconds between reports.", "", default="0.5"),
        P("default_hdg", _lenient(Number()), "Heading of a spoof without `hdg=`.", "", default="45"),
        P("default_spd", _lenient(positive("m/s")), "Speed of a spoof without `spd=`.", ""),
        P("default_length", _lenient(positive("m")), "Length in the reports.", "", default="5"),
        P("default_vtype", Text(), "Type of a spoof without `type=`.", "", default="kayak"),
        P("default_color", Text(), "Color of a spoof without `color=`.", "", default="purple"),
        P("default_group", Text(), "Group of a spoof.", ""),
        P("default_vsource", Text(), "Vsource of a spoof.", ""),
        P("default_duration", _lenient(nonneg("s")), "Lifetime of a spoof without `dur=` (0: forever).", "",
          default="0"),
    ),
    "Posts NODE_REPORTs of contacts that do not exist.", "",
)

MAY_FINISH = _app(
    "uMayFinish",
    (
        P("finish_var", Text(), "Ignored by today's app (its configuration is never read): it watches "
          "MISSION_EVALUATED.", ""),
        P("finish_val", Text(), "Ignored by today's app: it waits for `true`.", ""),
        P("max_db_uptime", Text(), "Ignored by today's app: give `--max_time=` on its command line.", ""),
    ),
    "Exits once MISSION_EVALUATED = true (a launch script's end of mission); not simulated: its rule is the "
    "run's default stop.", "",
    constraints=tuple(Constraint("no-effect", _may_finish_ignores(name), anchor=name,
                                 hint="delete the line; give `--max_time=SECONDS` on uMayFinish's command line",
                                 doc="Today's uMayFinish never reads its configuration block.")
                      for name in ("finish_var", "finish_val", "max_db_uptime")),
)

def _parse_general_alert(text: str) -> ParseResult[object]:
    """pObstacleMgr `general_alert = [name=N,] update_var=VAR, alert_range=R` (R > 0; no other key)."""
    fields: dict[str, str] = {}
    for part in values.split_list(text):
        key, _, value = (p.strip() for p in part.partition("="))
        if key.lower() not in ("name", "update_var", "alert_range"):
            return Invalid(f"`{part.strip()}` is not name=, update_var= or alert_range=", "list",
                           hint="write `general_alert = update_var=GEN_ALERT, alert_range=400`")
        fields[key.lower()] = value
    if not fields.get("update_var") or not values.helm_is_number(fields.get("alert_range", "")) \
            or float(fields["alert_range"]) <= 0:
        return Invalid(f"`{text.strip()}` needs update_var= and alert_range= > 0", "list",
                       hint="write `general_alert = update_var=GEN_ALERT, alert_range=400`")
    return Parsed(fields)


def _given_max_duration(text: str) -> ParseResult[object]:
    raw = values.strip_quotes(text)
    if raw.lower() == "off":
        return Parsed(-1.0)
    return positive("s").parse(raw)


OBSTACLE_MGR = _app(
    "pObstacleMgr",
    (
        P("point_var", VarName(), "Variable of the sensed obstacle points (`x=..,y=..,label=KEY`).", "",
          default="TRACKED_FEATURE"),
        P("given_obstacle", _lenient(PolygonKind()), "An obstacle known from the start (`label=` is its key).", "",
          aliases=("given_obstable",), repeatable=True),
        P("alert_range", positive("m"), "Obstacles within this range are sent to the helm; an OBM_ALERT_REQUEST "
          "replaces it.", "", default="20"),
        P("ignore_range", positive("m"), "Points farther than this from ownship are ignored; off by default.", ""),
        P("max_pts_per_cluster", Integer(NumberRange(low=0.0)), "Points kept per obstacle.", "", default="20"),
        P("max_age_per_point", positive("s"), "Points older than this are dropped.", "", default="20"),
        P("post_dist_to_polys", Enum(("true", "false", "close")), "Post OBM_DIST_TO_OBJ always, never, or within "
          "the alert range.", "", default="close"),
        P("post_view_polys", Bool(), "Post the obstacle hulls as VIEW_POLYGON.", "", default="true"),
        P("obstacles_color", Text("colour"), "Colour of the posted hulls.", "", default="blue"),
        *(P(f"poly_{what}_thresh", Integer(NumberRange(low=0.0)), f"Above this many obstacles the {shown} of the "
            f"posted hulls are hidden.", "", default=default)
          for what, shown, default in (("label", "labels", "25"), ("shade", "shades", "100"),
                                       ("vertex", "vertices", "150"))),
        P("given_max_duration", Custom(_given_max_duration, "seconds > 0, or `off`"), "A GIVEN_OBSTACLE post needs "
          "a `duration=` at most this; `off` accepts any.", "", default="60"),
        P("general_alert", _lenient(Custom(_parse_general_alert, "`update_var=VAR, alert_range=R`")),
          "A second alert, to another variable and range.", ""),
        P("new_obs_flag", Text("`VAR=value`"), "Posted for each new given obstacle.", "", repeatable=True),
        P("mailflag", Text("`MAILVAR:VAR=value`"), "Posted when a variable is received.", "", repeatable=True),
        *(P(f"{what}_var", VarName(), f"Variable whose posts {what} an obstacle (BHV_ABLE_FILTER).", "")
          for what in ("disable", "enable", "expunge")),
        P("lasso", Bool(), "Replace each point cluster's hull by a circle-like polygon round its centre.", "",
          default="false"),
        P("lasso_points", Integer(NumberRange(low=3.0)), "Vertices of a lasso polygon (at least 3).", "",
          default="6"),
        P("lasso_radius", positive("m"), "Radius of a lasso polygon.", "", default="5"),
    ),
    "Obstacle manager: turns given obstacles and sensed points into convex obstacles and alerts the helm, "
    "which spawns one obstacle-avoidance behavior per obstacle (today's source, ivp/src/pObstacleMgr).", "",
)

OBSTACLE_SIM = _app(
    "uFldObstacleSim",
    (
        P("obstacle_file", FileRef(), "File of `poly = ...` obstacles (and `region`, `min_range`, `min_size`, "
          "`max_size` for resets).", "", mandatory="warning", missing_why="the simulator has no obstacles"),
        *(P(f"poly_{what}_color", Text("colour"), f"Colour of the obstacles' {shown}.", "", default=default)
          for what, shown, default in (("vert", "vertices", "gray50"), ("fill", "fill", "white"),
                                       ("edge", "edges", "gray50"), ("label", "labels", "invisible"))),
        P("poly_vert_size", nonneg(), "Vertex size of the obstacles.", "", default="1"),
        P("poly_edge_size", nonneg(), "Edge size of the obstacles.", "", default="1"),
        P("poly_transparency", nonneg(), "Fill transparency of the obstacles.", "", default="0.15"),
        P("draw_region", Bool(), "Post the region as VIEW_POLYGON.", "", default="true"),
        P("region_edge_color", Text("colour"), "Edge colour of the region.", "", default="gray50"),
        P("region_vert_color", Text("colour"), "Vertex colour of the region.", "", default="white"),
        P("post_points", Bool(), "Post sensed points (TRACKED_FEATURE_<VNAME>) instead of GIVEN_OBSTACLE.", "",
          default="false"),
        P("rate_points", nonneg(), "Points per obstacle and vehicle each iteration.", "", default="5"),
        P("point_size", nonneg(), "Size of the posted points.", "", default="2"),
        P("sensor_range", nonneg("m"), "Obstacles within this range of a vehicle give it points.", "", default="50"),
        P("min_duration", Number(unit="s"), "Least random duration of the obstacles (with max_duration).", ""),
        P("max_duration", Number(unit="s"), "Greatest random duration; > 0 gives every obstacle a `duration=`.", ""),
        P("refresh_interval", nonneg("s"), "Seconds between re-posts of the obstacles.", ""),
        P("reset_interval", nonneg("s"), "Seconds between field regenerations (not simulated by ivpc).", ""),
        P("reset_range", nonneg("m"), "Range from the region that allows a reset.", "", default="10"),
        P("reuse_ids", Bool(), "Keep the obstacle labels across resets.", "", default="true"),
        P("post_visuals", Bool(), "Post VIEW_POLYGON / VIEW_POINT.", "", default="true"),
    ),
    "Obstacle simulator (shoreside): posts the obstacles of a file as GIVEN_OBSTACLE and KNOWN_OBSTACLE, or "
    "sensed points near each vehicle (today's source, ivp/src/uFldObstacleSim).", "",
)

APPS: tuple[Schema, ...] = (HELM, SIM, PID, NODE_REPORTER, TIMER_SCRIPT, CONTACT_MGR, CONTACT_MGR_V20, LOGGER, ANTLER, MISSION_EVAL,
                            MISSION_HASH, AUTO_POKE, ECHO_VAR, COLLISION_DETECT, SPOOF_NODE, MAY_FINISH, OBSTACLE_MGR,
                            OBSTACLE_SIM)
APP_SCHEMAS: dict[str, Schema] = {}
for _schema in APPS:
    for _name in (_schema.name, *_schema.aliases):
        APP_SCHEMAS[_name.lower()] = _schema

GLOBALS = Schema(
    "MOOS globals",
    (
        # Without them every app (today's CMOOSApp::Run) silently uses LOCALHOST and 9000, and the
        # MOOSDB listens on 9000: not a problem. A missing Community is checked per app launched
        # (ivpc.checker.params.check_mission_globals): pHelmIvP refuses to run without it.
        P("ServerHost", Text("host name or IP"), "Host of the MOOSDB.", "L800-805", default="localhost"),
        P("ServerPort", Integer(NumberRange(low=1.0, high=65535.0)), "Port of the MOOSDB.", "L800-805",
          default="9000"),
        P("Community", VarName(), "Community name; the helm's ownship name.", "L800-805, L1883-1887"),
        P("MOOSTimeWarp", positive(), "Simulated-time multiplier.", "L6136, L8377", default="1"),
        P("LatOrigin", between(-90, 90, "degrees"), "Latitude of the local datum.", "L9271-9274"),
        P("LongOrigin", between(-180, 180, "degrees"), "Longitude of the local datum.", "L9271-9274"),
        P("Simulator", Bool(), "The mission is simulated.", ""),
    ),
    "Global `NAME = value` lines of a .moos file.", "L778-833",
)

