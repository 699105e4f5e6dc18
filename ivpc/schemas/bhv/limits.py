"""BHV_MaxDepth, BHV_MaxSpeed and BHV_MinAltitudeX: one-variable limits, one schema each.

Facts from today's source (`lib_behaviors-marine/BHV_MaxDepth.cpp`, `BHV_MaxSpeed.cpp`,
`BHV_MinAltitudeX.cpp`; read, not copied), held against the real helm's verdicts in
shared/helm-accept: `max_depth` / `max_speed` and `basewidth` (or its other name `tolerance`) take
plain numbers and clip negatives to 0; the slack variables take any name without white space (an
empty one posts nothing); `min_altitude` refuses numbers below 0; `missing_altitude_critical` is a
`setBooleanOnString` boolean. A limit beyond the helm's domain makes the ZAIC warn "given summit value
out of domain range (suspicious)" at run time.
"""

from __future__ import annotations

from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.readers import SETBOOL, clip_min0, nonneg, var

P = ParamSpec


def _limit_needed(name: str, default: str, why: str) -> Constraint:
    def check(_v: Values, configured: frozenset[str]) -> str | None:
        if name in configured or "updates" in configured:
            return None
        return f"no `{name}` is set: the limit is the default {default} ({why})"

    return Constraint("missing", check, anchor="name", hint=f"set `{name}`", doc=f"`{name}` should be set ({why})")


def _limit(kind: str, var_name: str, unit: str, default: str, base: str, doc: str, why: str) -> Schema:
    return Schema(
        kind,
        (
            P(f"max_{var_name}", clip_min0(unit), f"The highest {var_name} with full utility.", "", default=default,
              domain_var=var_name, domain_rule="summit"),
            P("basewidth", clip_min0(unit), f"Above the limit the utility falls to 0 over this many {unit}.", "",
              aliases=("tolerance",), default=base),
            P(f"{var_name}_slack_var", var(empty="ok"), f"Variable that receives max_{var_name} minus the current "
              f"{var_name}; empty: none.", ""),
        ),
        doc=doc,
        constraints=(_limit_needed(f"max_{var_name}", default, why),),
    )


MAX_DEPTH = _limit("BHV_MaxDepth", "depth", "m", "0", "100",
                   "Prefer depths at or above a limit (a ZAIC_LEQ over depth).", "surface only")
MAX_SPEED = _limit("BHV_MaxSpeed", "speed", "m/s", "1", "0.5",
                   "Prefer speeds at or below a limit (a ZAIC_LEQ over speed).", "1 m/s")

MIN_ALTITUDE_X = Schema(
    "BHV_MinAltitudeX",
    (
        P("min_altitude", nonneg("m"), "The least altitude above the bottom; the depth limit is the water depth "
          "(depth + altitude) minus this.", "", default="0"),
        P("missing_altitude_critical", SETBOOL, "A missing NAV_ALTITUDE is an error (today both settings post "
          "one).", "", default="true"),
    ),
    doc="Keep a minimum altitude above the bottom (a ZAIC_LEQ over depth from NAV_DEPTH + NAV_ALTITUDE).",
    constraints=(_limit_needed("min_altitude", "0", "no margin above the bottom"),),
)

SCHEMAS = (MAX_DEPTH, MAX_SPEED, MIN_ALTITUDE_X)
