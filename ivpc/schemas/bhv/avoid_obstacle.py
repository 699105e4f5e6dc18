"""BHV_AvoidObstacleV24, and the three older obstacle behaviors today's helm refuses by default.

Facts from today's source (`lib_behaviors-marine/BHV_AvoidObstacleV24.cpp`, `lib_bhvutil/
ObShipModelV24.cpp`, `lib_dep_behaviors/BHV_AvoidObstacle{,V21,X}.cpp`, `lib_dep_behaviors/
ObShipModel.cpp`, `lib_helmivp/BehaviorSet.cpp`; read, not copied), held against the real helm's
verdicts in shared/helm-accept:

* the distances `pwt_inner_dist <= pwt_outer_dist <= completed_dist` and `min_util_cpa_dist <=
  max_util_cpa_dist` are kept in order by moving the value that was not set; when both of a pair
  were set and they are out of order, the helm refuses the line it reads last (`ordered`);
* `min_util_cpa_dist`, `max_util_cpa_dist` and the distances take plain numbers >= 0 (`isNumber`);
  `allowable_ttc` any text (read with atof), refused below 0;
* `rng_flag = [<range] VAR=value` refuses an empty value and a range that is not a number, and
  accepts (and ignores) a flag part that is not `VAR=value`;
* without `min_util_cpa_dist`, `max_util_cpa_dist` and `allowable_ttc` the helm cannot build the
  avoidance function once the obstacle is relevant: it posts "Unable to init
  AOF_AvoidObstacleV24: min_util_cpa is not set" and all-stops ("Allstop: Obstacle Breached");
  checked against the oracle;
* V24 has no `buffer_dist` (a parameter of the old BHV_AvoidObstacle), and `radius`, `spoke_degs`,
  `turn_model_degs`, `turn_radius` are commented out of its setParam: the helm refuses those lines
  (checked with the oracle).

BHV_AvoidObstacle, BHV_AvoidObstacleV21 and BHV_AvoidObstacleX are refused as a whole ("is no
longer supported", MALCONFIG) unless `i_understand_this_behavior_is_deprecated = true`
(`IvPBehavior::isDeprecated`, added to the helm's configuration warnings by BehaviorSet): their
schemas carry `DEPRECATED_KINDS` for the rule that says so, and their own parameters so that a
block that takes the way out is still checked.
"""

from __future__ import annotations

from ivpc.ir import condition
from ivpc.ir.colors import is_color
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.kinds import HelmCustom, HelmFlag, PolygonKind, parse_helm_flag, parse_hint_list
from ivpc.schemas.readers import NONNEG, SETBOOL, atof_num, nonneg, var

P = ParamSpec

DEPRECATION_FLAG = "i_understand_this_behavior_is_deprecated"


def deprecation_lines(kind: str) -> tuple[str, ...]:
    """The configuration warnings today's helm gives for a deprecated obstacle behavior."""
    return (f"{kind} is no longer supported.", "Use BHV_AvoidObstacleV24 or newer instead.",
            "Set i_understand_this_behavior_is_deprecated=true", "to suppress this warning and use at your own risk.")


DEPRECATED_KINDS = frozenset({"BHV_AvoidObstacle", "BHV_AvoidObstacleV21", "BHV_AvoidObstacleX"})


def parse_range_flag(text: str) -> ParseResult[object]:
    """`rng_flag = [<range] VAR=value`: (range or -1, flag or None). The helm refuses an empty value
    and a range that is not a plain number; a flag part that does not read is accepted and posts
    nothing."""
    raw = condition.helm_trim(text)
    if not raw:
        return Invalid("missing value: a range flag `<range VAR=value` is required", "flag",
                       hint="e.g. `rng_flag = <20 NEAR_OBSTACLE = true`")
    threshold = -1.0
    rest = raw
    if raw.startswith("<"):
        number, _, rest = raw[1:].partition(" ")
        if not condition.is_number(number.strip()):
            return Invalid(f"`{number.strip()}` after `<` is not a number", "flag",
                           hint="e.g. `rng_flag = <20 NEAR_OBSTACLE = true`")
        threshold = condition.atof(number.strip())
    flag = parse_helm_flag(rest)
    if isinstance(flag, Invalid):
        return Invalid(f"`{raw}`: {flag.message}; today's helm accepts the line and posts nothing", "flag",
                       hint=flag.hint, warning_only=True, value=(threshold, None))
    return Parsed((threshold, flag.value))


def ordered(low: str, high: str, low_default: float, high_default: float, *, strict: bool = False) -> Constraint:
    """Two distances the helm keeps in order: when both are set and out of order, it refuses the
    line read last (ObShipModel's setters); a default that is out of order is moved silently.
    `strict`: `low` must be below `high` (the old BHV_AvoidObstacle's completed_dist)."""

    def check(v: Values, configured: frozenset[str]) -> str | None:
        if low not in configured or high not in configured:
            return None
        a, b = v.get(low), v.get(high)
        if not isinstance(a, float | int) or not isinstance(b, float | int) or a < b or (a == b and not strict):
            return None
        relation = "not smaller than" if strict else "larger than"
        return (f"`{low}` ({a:g}) is {relation} `{high}` ({b:g}): today's helm refuses whichever of the two it "
                f"reads last")

    relation = "<" if strict else "<="
    return Constraint("order", check, anchor=high, hint=f"make {low} {relation} {high}", severity="error",
                      doc=f"`{low}` {relation} `{high}` when both are set (the defaults, {low_default:g} and "
                          f"{high_default:g}, move silently)", later_of=(low, high))


def needs_all(names: tuple[str, ...], why: str) -> Constraint:
    def check(_v: Values, configured: frozenset[str]) -> str | None:
        missing = [n for n in names if n not in configured]
        if not missing:
            return None
        return f"no {', '.join(f'`{n}`' for n in missing)}: {why}"

    return Constraint("missing", check, anchor="name", hint=f"set {', '.join(names)}",
                      doc=f"{', '.join(names)} should all be set: {why}")


_DISTANCES = (
    P("pwt_inner_dist", nonneg("m"), "Inside this range to the obstacle the weight is the full priority.", "",
      default="10"),
    P("pwt_outer_dist", nonneg("m"), "Beyond this range the behavior produces no function; also the range the "
      "obstacle manager is asked to alert at.", "", default="50"),
    P("completed_dist", nonneg("m"), "Beyond this range the behavior completes (and a spawned one dies).", "",
      default="50"),
    P("min_util_cpa_dist", nonneg("m"), "A heading whose closest approach to the obstacle is at or below this has "
      "utility 0.", "", default="8"),
    P("max_util_cpa_dist", nonneg("m"), "A heading whose closest approach is at or beyond this has utility 100.", "",
      default="16"),
    P("allowable_ttc", atof_num(NONNEG, "s"), "Allowable time to collision (must be set; V24's holonomic model does "
      "not otherwise use it).", "", default="20"),
)

_ORDER = (
    ordered("pwt_inner_dist", "pwt_outer_dist", 10, 50),
    ordered("pwt_outer_dist", "completed_dist", 50, 50),
    ordered("pwt_inner_dist", "completed_dist", 10, 50),
    ordered("min_util_cpa_dist", "max_util_cpa_dist", 8, 16),
)

_AOF_NEEDS = needs_all(
    ("min_util_cpa_dist", "max_util_cpa_dist", "allowable_ttc"),
    "once the obstacle is within pwt_outer_dist today's helm cannot build the avoidance function (\"Unable to "
    "init AOF_AvoidObstacleV24: min_util_cpa is not set\") and all-stops (\"Allstop: Obstacle Breached\")")

_POLYGON = P("poly", PolygonKind(), "The obstacle (convex); its `label` is the obstacle's name ($[OID]). "
             "Usually given by the obstacle manager's alert.", "", aliases=("polygon",))

AVOID_OBSTACLE_V24 = Schema(
    "BHV_AvoidObstacleV24",
    (
        _POLYGON,
        *_DISTANCES,
        P("holonomic_ok", SETBOOL, "Silence the warning that the helm's platform model is holonomic.", "",
          default="false"),
        P("draw_buff_min_poly", SETBOOL, "Draw the inner buffer polygon.", "", default="true"),
        P("draw_buff_max_poly", SETBOOL, "Draw the outer buffer polygon.", "", default="true"),
        P("can_disable", SETBOOL, "Let BHV_ABLE_FILTER disable the behavior.", ""),
        P("use_refinery", SETBOOL, "Mark plateaus and basins for the Reflector (not modelled by ivpc).", ""),
        P("allstop_on_breach", SETBOOL, "All-stop (BHV_ERROR) when ownship is inside the obstacle; false: only a "
          "warning.", "", default="true"),
        P("rng_flag", HelmCustom(parse_range_flag, "`[<range] VAR=value`",
                                 "refuses an empty value and a range that is not a number; accepts a flag part that "
                                 "is not `VAR=value` and posts nothing (a warning)"),
          "Posted every iteration the obstacle is closer than the range (always without one); $[RNG] is the range.",
          "", repeatable=True),
        P("cpa_flag", HelmFlag(), "Posted when ownship passes its closest point to the obstacle ($[CPA]).", "",
          repeatable=True),
        P("visual_hints", HelmCustom(parse_hint_list, "`key=value, ...`",
                                     "refuses a hint whose key contains `color` and whose value is not a colour, or "
                                     "whose value is not a number >= 0"),
          "Rendering hints of the obstacle and its buffer polygons.", "", repeatable=True),
        P("id", var(), "The obstacle's id, matched against OBM_RESOLVED; once set it cannot change.", "",
          aliases=("obid",), helm="refuses a second, different id"),
    ),
    doc="Steer clear of one convex obstacle: every heading rated by how close the ray along it passes the "
        "obstacle; spawned per obstacle by pObstacleMgr's alerts.",
    constraints=(*_ORDER, _AOF_NEEDS),
    retired=(("buffer_dist", "a parameter of the deprecated BHV_AvoidObstacle; V24 has no buffer: the margin is "
              "min_util_cpa_dist (utility 0) to max_util_cpa_dist (utility 100)"),
             *((name, "commented out of today's setParam: the turn model is the helm's platform model (`pmgen` "
                      "in the pHelmIvP block)") for name in ("radius", "spoke_degs", "turn_model_degs", "turn_radius"))),
    retired_from="older obstacle behaviors",
)


# ---------------------------------------------------------------------------------------------
# The deprecated obstacle behaviors: refused unless the way out is set, then checked as today's
# helm reads them.

_WAY_OUT = P(DEPRECATION_FLAG, SETBOOL, "`true` accepts the deprecated behavior (at your own risk); otherwise "
             "today's helm refuses it (MALCONFIG).", "", default="false")


def _hint_keys(known: dict[str, str], *, first_decides: bool = False) -> HelmCustom:
    """`visual_hints` read key by key (the old obstacle behaviors): an unknown key, or a value of
    the wrong kind ("color", "nonneg" or "transparency", a number clipped to [0, 1]), is refused.
    `first_decides`: the reader returns on the first colour or size hint (V21, X), so later hints
    are never looked at."""

    def parse(text: str) -> ParseResult[object]:
        pairs: list[tuple[str, str]] = []
        for part in condition.helm_trim(text).split(","):
            key, _, value = (p.strip() for p in part.partition("="))
            wanted = known.get(key.lower())
            good = (wanted == "color" and is_color(value)) or (
                wanted == "nonneg" and condition.is_number(value) and condition.atof(value) >= 0) or (
                wanted == "transparency" and condition.is_number(value))
            if not good and not (first_decides and wanted in ("color", "nonneg")):
                what = "a hint this behavior knows" if wanted is None else f"a good {wanted} value"
                return Invalid(f"`{part.strip()}` is not {what}", "list",
                               hint=f"known hints: {', '.join(sorted(known))}")
            if not good:
                return Invalid(f"`{part.strip()}` is not a good {wanted} value", "list", hint="fix the value")
            pairs.append((key.lower(), value))
            if first_decides and wanted in ("color", "nonneg"):
                break
        return Parsed(tuple(pairs))

    rule = "refuses a hint it does not know or a value of the wrong kind"
    if first_decides:
        rule += "; stops at the first colour or size hint (later ones are not read)"
    return HelmCustom(parse, "`key=value, ...`", rule)


def _colours(prefix: str, sizes: bool) -> dict[str, str]:
    out = {f"{prefix}_{what}_color": "color" for what in ("edge", "vertex", "fill")}
    out[f"{prefix}_fill_transparency"] = "transparency"
    if sizes:
        out[f"{prefix}_vertex_size"] = "nonneg"
    return out


AVOID_OBSTACLE = Schema(
    "BHV_AvoidObstacle",
    (
        P("poly", PolygonKind(), "The obstacle (convex).", "", aliases=("polygon", "points")),
        P("allowable_ttc", nonneg("s"), "Headings that reach the buffer sooner than this are refused.", "",
          default="20"),
        P("buffer_dist", nonneg("m"), "The obstacle is grown by this much; 0 gives no function.", "", default="0"),
        P("obstacle_key", var(), "Key of the obstacle.", ""),
        P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0.", "", default="30"),
        P("pwt_inner_dist", nonneg("m"), "Inside this range the weight is the full priority.", "", default="20"),
        P("completed_dist", nonneg("m"), "Beyond this range the behavior completes.", "", default="75"),
        P("no_alert_request", SETBOOL, "Do not post OBM_ALERT_REQUEST.", ""),
        P("resolved", SETBOOL, "Complete at the next iteration.", ""),
        P("visual_hints", _hint_keys({**_colours("obstacle", False), **_colours("buffer", False)}),
          "Rendering hints.", "", repeatable=True),
        _WAY_OUT,
    ),
    constraints=(ordered("pwt_inner_dist", "pwt_outer_dist", 20, 30),
                 ordered("pwt_outer_dist", "completed_dist", 30, 75, strict=True)),
    doc="Deprecated: avoid one obstacle grown by `buffer_dist`. Refused by today's helm unless "
        "`i_understand_this_behavior_is_deprecated = true`.",
)

_V21_HINTS = {**_colours("obstacle", True), **_colours("buffer_min", True), **_colours("buffer_max", True)}

AVOID_OBSTACLE_V21 = Schema(
    "BHV_AvoidObstacleV21",
    (
        _POLYGON,
        *_DISTANCES,
        P("rng_flag", HelmCustom(parse_range_flag, "`[<range] VAR=value`",
                                 "refuses an empty value and a range that is not a number"),
          "Posted while the obstacle is closer than the range.", "", repeatable=True),
        P("cpa_flag", HelmFlag(), "Posted when ownship passes its closest point to the obstacle.", "",
          repeatable=True),
        P("visual_hints", _hint_keys(_V21_HINTS, first_decides=True), "Rendering hints.", "", repeatable=True),
        P("use_refinery", SETBOOL, "Mark plateaus and basins for the Reflector.", ""),
        P("id", var(), "The obstacle's id, matched against OBM_RESOLVED.", ""),
        _WAY_OUT,
    ),
    doc="Deprecated predecessor of BHV_AvoidObstacleV24. Refused by today's helm unless "
        "`i_understand_this_behavior_is_deprecated = true`.",
    constraints=_ORDER,
)

AVOID_OBSTACLE_X = Schema(
    "BHV_AvoidObstacleX",
    (
        _POLYGON,
        *_DISTANCES,
        P("resolved", SETBOOL, "Complete at the next iteration.", ""),
        P("visual_hints", _hint_keys(_V21_HINTS, first_decides=True), "Rendering hints.", "", repeatable=True),
        P("use_refinery", SETBOOL, "Mark plateaus and basins for the Reflector.", ""),
        P("id", var(), "The obstacle's id, matched against OBM_RESOLVED.", ""),
        _WAY_OUT,
    ),
    doc="Deprecated experimental obstacle behavior. Refused by today's helm unless "
        "`i_understand_this_behavior_is_deprecated = true`.",
    constraints=_ORDER,
)

SCHEMAS = (AVOID_OBSTACLE_V24, AVOID_OBSTACLE, AVOID_OBSTACLE_V21, AVOID_OBSTACLE_X)
