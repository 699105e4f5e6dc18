"""BHV_AvdColregsV17, BHV_AvdColregsV19, BHV_AvdColregsV22: collision avoidance by the COLREGS.

Facts from today's source (`lib_behaviors-colregs/BHV_AvdColregsV17/V19/V22::setParam`, read,
not copied). The three share the contact parameters (IvPContactBehavior) and most of their own;
each later version adds some:

* all: `pwt_inner_dist` / `pwt_outer_dist` and `min_util_cpa_dist` / `max_util_cpa_dist` are pairs
  (plain numbers >= 0; setting one moves the other so that low <= high); `completed_dist` (>= 0)
  lowers `pwt_outer_dist` and `pwt_inner_dist` to itself; `turn_radius` (>= 0); `avoid_mode` one
  of headon, giveway, none, overtaking, standon, cpa (case-sensitive; the submode is reset to
  none); `avoid_submode` a submode valid for the current mode; `contact_type_required` any
  non-empty text; `pwt_grade` linear, quadratic or quasi (any case); `no_alert_request` a
  boolean. `time_on_leg` defaults to 120 s.
* V19, V22: `giveway_bow_dist` (>= 0, raised to `min_util_cpa_dist` and lowered to
  `max_util_cpa_dist`, V22: twice it), `use_refinery`, `check_plateaus`, `check_validity`,
  `verbose`, `can_disable` (booleans), `pcheck_thresh` (>= 0).
* V22: `headon_only`, `post_status_info_on_idle`, `pts_port_turns_ok` (booleans), `eval_tol` (a
  number in [5, 300], the CPA leg), `velocity_filter` (`min_spd=..,max_spd=..,pct=..`, refused
  unless 0 <= min_spd <= max_spd and pct <= 100).
"""

from __future__ import annotations

import dataclasses

from ivpc.ir import condition
from ivpc.ir.values import Invalid, Parsed, ParseResult
from ivpc.schemas import Constraint, ParamSpec, Schema, Values
from ivpc.schemas.constraints import contact_needed, num_value, pair_adjusts
from ivpc.schemas.contact import CONTACT
from ivpc.schemas.kinds import HelmCustom, HelmEnum, HelmText
from ivpc.schemas.readers import SETBOOL, nonneg, strict_range

P = ParamSpec

MODES = ("headon", "giveway", "none", "overtaking", "standon", "cpa")
# The submodes `avoid_submode` may name under each mode (resetAvoidModes); any under `none`.
SUBMODES: dict[str, tuple[str, ...]] = {
    "giveway": ("stern", "bow", "neither", "none"),
    "overtaking": ("port", "starboard", "none"),
    "standon": ("bow", "stern", "unsure", "neither", "none", "inextremis"),
}


def parse_velocity_filter(text: str) -> ParseResult[object]:
    """V22 `velocity_filter = min_spd=0.5, max_spd=2, pct=0`: unknown or non-numeric fields are
    skipped; refused unless min_spd and max_spd are set, 0 <= min_spd <= max_spd and pct <= 100
    (an unset pct is -1, which passes)."""
    raw = condition.helm_trim(text)
    fields = {"min_spd": -1.0, "max_spd": -1.0, "pct": -1.0}
    for part in raw.split(","):
        key, _, value = (p.strip() for p in part.partition("="))
        if key.lower() in fields and condition.is_number(value):
            fields[key.lower()] = condition.atof(value)
    low, high, pct = fields["min_spd"], fields["max_spd"], fields["pct"]
    hint = "write `velocity_filter = min_spd=0.5, max_spd=2, pct=0`"
    if low < 0 or high < 0:
        return Invalid(f"`{raw}` does not set both min_spd and max_spd (numbers >= 0)", "filter", hint=hint)
    if pct > 100:
        return Invalid(f"pct={pct:g} is above 100", "filter", hint=hint)
    if low > high:
        return Invalid(f"min_spd ({low:g}) is above max_spd ({high:g})", "filter", hint=hint)
    return Parsed((low, high, pct))


def _submode_valid(v: Values, configured: frozenset[str]) -> str | None:
    mode, submode = v.get("avoid_mode"), v.get("avoid_submode")
    if "avoid_submode" not in configured or not isinstance(mode, str) or not isinstance(submode, str):
        return None
    allowed = SUBMODES.get(mode)
    if allowed is None or submode in allowed:
        return None
    return (f"`avoid_submode = {submode}` is not a submode of `avoid_mode = {mode}`: today's helm takes "
            f"{', '.join(allowed)}")


def _unbuildable_start(v: Values, configured: frozenset[str]) -> str | None:
    mode, submode = v.get("avoid_mode"), v.get("avoid_submode")
    if "avoid_mode" not in configured:
        return None
    if mode == "giveway" and submode in ("none", "neither", None):
        side = "giveway needs a passing side (bow or stern)"
    elif mode == "overtaking" and submode in ("none", None):
        side = "overtaking needs a passing side (port or starboard)"
    else:
        return None
    return (f"`avoid_mode = {mode}` with submode {submode or 'none'}: {side}, so while the mode holds the "
            f"behavior posts BHV_ERROR and the helm all-stops")


def _completes_inside_weight(v: Values, configured: frozenset[str]) -> str | None:
    done, outer = num_value(v, "completed_dist"), num_value(v, "pwt_outer_dist")
    if done is None or outer is None or done >= outer or "completed_dist" not in configured:
        return None
    return (f"`completed_dist` ({done:g}) is below `pwt_outer_dist` ({outer:g}): today's helm lowers the weight "
            f"ranges to completed_dist when completed_dist is read last, else the behavior completes (at 1.1 x "
            f"completed_dist) while the contact is still inside its weight range")


def _bow_dist_clipped(high_factor: float) -> Constraint:
    def check(v: Values, configured: frozenset[str]) -> str | None:
        bow, low, high = (num_value(v, n) for n in ("giveway_bow_dist", "min_util_cpa_dist", "max_util_cpa_dist"))
        if "giveway_bow_dist" not in configured or bow is None or low is None or high is None:
            return None
        if bow < low:
            return f"`giveway_bow_dist` ({bow:g}) is below min_util_cpa_dist: today's helm raises it to {low:g}"
        if bow > high * high_factor:
            limit = "max_util_cpa_dist" if high_factor == 1 else f"{high_factor:g} x max_util_cpa_dist"
            return f"`giveway_bow_dist` ({bow:g}) is above {limit}: today's helm lowers it to {high * high_factor:g}"
        return None

    return Constraint("no-effect", check, anchor="giveway_bow_dist",
                      hint="use a distance between min_util_cpa_dist and max_util_cpa_dist",
                      doc="`giveway_bow_dist` is clipped into [min_util_cpa_dist, max_util_cpa_dist] (V22: twice it).")


def _contact_params() -> tuple[ParamSpec, ...]:
    """The contact parameters with today's colregs defaults (CPA leg 120 s, decay 15,30)."""
    defaults = {"time_on_leg": "120", "decay": "15,30"}
    return tuple(dataclasses.replace(p, default=defaults[p.name]) if p.name in defaults else p for p in CONTACT)


_GRADE = HelmEnum(("linear", "quadratic", "quasi"))

COMMON: tuple[ParamSpec, ...] = (
    P("pwt_outer_dist", nonneg("m"), "Beyond this range the weight is 0 (and giveway/standon/overtaking release).",
      "", default="100", helm="raises pwt_inner_dist to it when lower"),
    P("pwt_inner_dist", nonneg("m"), "Inside this range the weight is the full priority.", "", default="90",
      helm="lowers pwt_outer_dist to it when higher"),
    P("min_util_cpa_dist", nonneg("m"), "A CPA at or below this is a collision (utility 0).", "", default="10"),
    P("max_util_cpa_dist", nonneg("m"), "A CPA at or above this gets full utility.", "", default="75"),
    P("completed_dist", nonneg("m"), "At 1.1 x this range (V17: at it) the behavior completes.", "", default="100",
      helm="lowers pwt_outer_dist and pwt_inner_dist to it when they are higher"),
    P("turn_radius", nonneg("m"), "Ownship's turn radius, for the give-way bow test.", "", default="0"),
    P("avoid_mode", HelmEnum(MODES, case_sensitive=True), "Start in this mode (resets the submode to none).", "",
      default="none"),
    P("avoid_submode", HelmText(what="submode", empty="ok", white="ok"),
      "Start in this submode; must be one of the current mode's.", "", default="none",
      helm="refuses a submode the current `avoid_mode` does not have (giveway: stern, bow, neither, none; "
           "overtaking: port, starboard, none; standon: bow, stern, unsure, neither, none, inextremis)"),
    P("no_alert_request", SETBOOL, "Do not send the contact manager an alert request.", "", default="false"),
    P("contact_type_required", HelmText(what="vehicle type", empty="refuse", white="ok"),
      "Vehicle type the contact must have (read, not used by today's colregs behaviors).", ""),
    P("pwt_grade", _GRADE, "How the weight falls from inner to outer range.", "", default="linear"),
)

V19_ON: tuple[ParamSpec, ...] = (
    P("giveway_bow_dist", nonneg("m"), "Least bow-crossing distance for which give-way crosses the bow.", "",
      helm="raised to min_util_cpa_dist, lowered to max_util_cpa_dist (V22: twice it)"),
    P("use_refinery", SETBOOL, "Refine the CPA function's plateaus (not modelled by ivpc).", "", default="false"),
    P("check_plateaus", SETBOOL, "Check the refined plateaus (with use_refinery).", "", default="false"),
    P("check_validity", SETBOOL, "Option of today's helm.", "", default="false"),
    P("verbose", SETBOOL, "Verbose refinery output.", "", default="false"),
    P("pcheck_thresh", nonneg(), "Plateau check threshold.", "", default="0.001"),
    P("can_disable", SETBOOL, "The behavior obeys BHV_ABLE_FILTER disable requests.", "", default="false"),
)

V22_ON: tuple[ParamSpec, ...] = (
    P("headon_only", SETBOOL, "Only the head-on rule: the other COLREGS modes become plain CPA avoidance.", "",
      default="false"),
    P("eval_tol", strict_range(5, 300, "s"), "The CPA leg (sets time_on_leg).", ""),
    P("velocity_filter", HelmCustom(parse_velocity_filter, "`min_spd=V1,max_spd=V2,pct=P`",
                                    "refuses a filter without both speeds, with min_spd > max_spd or pct > 100"),
      "Scale the CPA distances by the faster vessel's speed.", ""),
    P("post_status_info_on_idle", SETBOOL, "Post the per-contact status while idle too.", "", default="false"),
    P("pts_port_turns_ok", SETBOOL, "Give-way to stern may turn to port if it still crosses the stern.", "",
      default="true"),
)


def _schema(version: str, own: tuple[ParamSpec, ...], bow_factor: float | None) -> Schema:
    constraints: list[Constraint] = [
        pair_adjusts("pwt_inner_dist", "pwt_outer_dist"),
        pair_adjusts("min_util_cpa_dist", "max_util_cpa_dist"),
        Constraint("order", _submode_valid, anchor="avoid_submode", hint="name a submode of the avoid_mode",
                   severity="error", doc="`avoid_submode` must be a submode of the current `avoid_mode`."),
        Constraint("no-effect", _unbuildable_start, anchor="avoid_mode",
                   hint="add `avoid_submode` (giveway: bow or stern; overtaking: port or starboard)",
                   doc="A start in giveway or overtaking mode needs a passing side, else the behavior errs."),
        Constraint("no-effect", _completes_inside_weight, anchor="completed_dist",
                   hint="make completed_dist at least pwt_outer_dist",
                   doc="`completed_dist` >= `pwt_outer_dist`, else the weight ranges are cut or the behavior "
                       "completes inside them."),
        contact_needed(),
    ]
    if bow_factor is not None:
        constraints.append(_bow_dist_clipped(bow_factor))
    return Schema(
        f"BHV_AvdColregs{version}",
        (*_contact_params(), *COMMON, *own),
        doc="Avoid a contact as the COLREGS say: head-on (rule 14), give-way (16), stand-on (17), overtaking (13), "
            "else plain CPA avoidance.",
        constraints=tuple(constraints),
    )


AVD_COLREGS_V17 = _schema("V17", (), None)
AVD_COLREGS_V19 = _schema("V19", V19_ON, 1.0)
AVD_COLREGS_V22 = _schema("V22", (*V19_ON, *V22_ON), 2.0)

SCHEMAS: tuple[Schema, ...] = (AVD_COLREGS_V17, AVD_COLREGS_V19, AVD_COLREGS_V22)
